"""Statistics tables: mean, std, RMS and percentiles across Monte-Carlo seeds."""

from __future__ import annotations

import numpy as np
import pandas as pd

STAT_COLUMNS = ("n", "mean", "std", "RMS", "p5", "p50", "p95")


def fmt(value):
    """A number for a table: 3 significant digits, '-' for missing."""
    if isinstance(value, str):
        return value
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "-"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{value:.3g}"


def rms(values):
    """Root mean square of the finite values (NaN when none), in their unit."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    return float(np.sqrt(np.mean(x**2))) if len(x) else np.nan


def stats(values):
    """n, mean, std, RMS, 5/50/95th percentiles of the finite values (NaN when none)."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if len(x) == 0:
        return dict(zip(STAT_COLUMNS, [0] + [np.nan] * 6))
    p5, p50, p95 = np.percentile(x, [5, 50, 95])
    return {"n": len(x), "mean": x.mean(), "std": x.std(ddof=1) if len(x) > 1 else np.nan,
            "RMS": rms(x), "p5": p5, "p50": p50, "p95": p95}


def formatted(df):
    """Every cell of ``df`` as a string (see :func:`fmt`)."""
    return df.apply(lambda col: col.map(fmt)) if len(df) else df.astype(str)


def stats_table(frame, group, columns, scale=None):
    """Rows (group, quantity) with the statistics of each column over the group's rows.

    Parameters
    ----------
    frame : DataFrame
    group : str
        Column holding the configuration label.
    columns : dict of str -> str
        Column name -> displayed quantity (with its unit).
    scale : dict of str -> float, optional
        Column name -> factor applied before the statistics (unit changes).
    """
    scale = scale or {}
    rows = []
    for label, sub in frame.groupby(group, sort=False):
        for col, shown in columns.items():
            rows.append({"configuration": label, "quantity": shown,
                         **stats(sub[col].to_numpy(dtype=float) * scale.get(col, 1.0))})
    return formatted(pd.DataFrame(rows, columns=["configuration", "quantity", *STAT_COLUMNS]))


def spread_table(frame, group, columns):
    """One row per group: for each column, the count, ``mean ± std`` and ``p5 / p50 / p95``
    of its finite values (:func:`stats`) as text, three cells per column ('-' when none;
    the mean alone for one value). ``frame``, ``group``, ``columns``: as for
    :func:`stats_table`.
    """
    rows = []
    for label, sub in frame.groupby(group, sort=False):
        row = {"configuration": label}
        for col, shown in columns.items():
            s = stats(sub[col].to_numpy(dtype=float))
            row[f"{shown}: n"] = str(s["n"])
            row[f"{shown}: mean ± std"] = (f"{fmt(s['mean'])} ± {fmt(s['std'])}" if s["n"] > 1
                                           else fmt(s["mean"]))
            row[f"{shown}: p5 / p50 / p95"] = " / ".join(fmt(s[k]) for k in ("p5", "p50", "p95"))
        rows.append(row)
    return pd.DataFrame(rows)
