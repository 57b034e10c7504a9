"""The appendix of a transfer campaign: final errors and filter honesty, then times to a
fixed accuracy, one row per configuration, and their spread across seeds; each table with its
raw frame (written beside the report as CSV and Parquet: the per-run index too)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from reports.document import Section, Table
from reports.sections.transfer.common import (TIME_METRICS, inf_nan, label_runs, value_text,
                                              varying, within3)
from reports.stats import proportion_ci
from reports.tables import fmt, formatted, rms, spread_table
from testbed.campaigns.storage import MU_AXES

__all__ = ["summary", "summary_tables", "results_section", "honesty_sentence"]

#: Summary key of each accuracy of :data:`~.common.TIME_METRICS`.
_KEYS = {"1′": "1arcmin", "1 mrad": "1mrad"}


def _axis_metric(metric, axis):
    """``t_1arcmin_err_s`` -> ``t_1arcmin_err_x_s``: the index column of one axis."""
    return f"{metric[:-2]}_{axis}_s"


def summary(ok, group="configuration"):
    """One row per configuration: RMS errors, mean sigmas, coverage, times, NIS.

    Returns
    -------
    DataFrame
        ``seeds``, ``err_{x,y,z}``, ``sigma_{x,y,z}``, ``err_norm`` [arcmin], ``within3``
        [%], ``nees``, ``t_1arcmin`` and ``t_1mrad`` [s]: median over seeds of the time to
        reach and keep that accuracy on every axis (inf: the median seed never gets there),
        ``reached_1arcmin``, ``reached_1mrad`` (seeds that get there), ``t_1arcmin_{x,y,z}``,
        ``t_1mrad_{x,y,z}`` [s] (the same per axis), ``nis``.
    """
    rows = []
    for name, g in ok.groupby(group, sort=False):
        row = {group: name, "seeds": len(g)}
        for a in MU_AXES:
            row[f"err_{a}"] = rms(g[f"mu_err_{a}_arcmin"])
        for a in MU_AXES:
            row[f"sigma_{a}"] = g[f"sigma_mu_{a}_arcmin"].mean()
        row["err_norm"] = rms(g["mu_err_norm_arcmin"])
        row["within3"] = 100 * within3(g)
        row["nees"] = g["nees_mu"].mean()
        for accuracy, metric in TIME_METRICS.items():
            key = _KEYS[accuracy]
            row[f"t_{key}"] = np.median(inf_nan(g[metric]))
            row[f"reached_{key}"] = int(g[metric].notna().sum())
            for a in MU_AXES:
                row[f"t_{key}_{a}"] = np.median(inf_nan(g[_axis_metric(metric, a)]))
        row["nis"] = g["nis_mean"].mean()
        rows.append(row)
    return pd.DataFrame(rows)


def _time(value):
    return "never" if np.isinf(value) else fmt(value)


def _per_axis(frame, pattern, shown=fmt):
    """Cells ``x / y / z`` of the summary columns ``pattern.format(axis)``."""
    return [" / ".join(shown(v) for v in row) for row in
            frame[[pattern.format(a) for a in MU_AXES]].itertuples(index=False)]


def summary_tables(frame):
    """The :func:`summary` of every configuration as two tables, one row per configuration
    and per-axis values in one cell (``x / y / z``): the final errors and the filter's
    honesty, then the times to 1′ and 1 mrad; each with its columns of the frame as data."""
    accuracy = {"configuration": list(frame["configuration"]),
                "seeds": [str(n) for n in frame["seeds"]],
                "RMS error μx / μy / μz [arcmin]": _per_axis(frame, "err_{}"),
                "mean σ μx / μy / μz [arcmin]": _per_axis(frame, "sigma_{}"),
                "RMS |error| [arcmin]": [fmt(v) for v in frame["err_norm"]],
                "|error| ≤ 3σ [%]": [fmt(v) for v in frame["within3"]],
                "mean NEES μ (3: honest)": [fmt(v) for v in frame["nees"]],
                "mean NIS": [fmt(v) for v in frame["nis"]]}
    times = {"configuration": accuracy["configuration"]}
    for name, key in _KEYS.items():
        times[f"median t to {name} [s] (reached)"] = [
            f"{_time(t)} ({r}/{n})" for t, r, n in
            zip(frame[f"t_{key}"], frame[f"reached_{key}"], frame["seeds"])]
        times[f"μx / μy / μz to {name} [s]"] = _per_axis(frame, f"t_{key}_{{}}", _time)
    time_cols = [c for c in frame.columns if c.startswith(("t_", "reached_"))]
    return [Table("Final error and filter honesty per configuration", pd.DataFrame(accuracy),
                  "RMS over seeds of the final error per axis and of its norm; mean over "
                  "seeds of the final filter sigma; |error| ≤ 3σ: share of axis errors inside "
                  "the filter's ± 3σ; NEES: (err/σ)² summed over the axes, mean over seeds; "
                  "NIS: normalised innovation squared, mean over the record and the seeds.",
                  data=frame.drop(columns=time_cols)),
            Table("Time to 1′ and 1 mrad per configuration", pd.DataFrame(times),
                  "Median over seeds of the time after which every axis's error (per axis: "
                  "that axis's) stays within the accuracy to the end of the record [s]; "
                  "never: the median seed does not get there; reached: the seeds that get "
                  "there.", data=frame[["configuration", "seeds", *time_cols]])]


def _pivots(ok):
    """Configuration x secondary-factor tables of RMS error and median time."""
    vary = varying(ok)
    if len(vary) < 2:
        return []
    col = "scenario" if "scenario" in vary else min(vary[1:], key=lambda f: ok[f].nunique())
    rows = [f for f in vary if f != col]
    ok = ok.assign(row=label_runs(ok, rows))
    out = []
    for title, fn in (("RMS final |μ error| [arcmin]", lambda g: rms(g["mu_err_norm_arcmin"])),
                      ("median time to 1′, error [s] (inf: never)",
                       lambda g: np.median(inf_nan(g[TIME_METRICS["1′"]]))),
                      ("mean final σ of μz (heading axis) [arcmin]",
                       lambda g: g["sigma_mu_z_arcmin"].mean())):
        table = ok.groupby(["row", col], sort=False, dropna=False).apply(fn, include_groups=False).unstack(col)
        table = table.reindex(index=pd.unique(ok["row"]), columns=pd.unique(ok[col]))
        table.columns = [value_text(col, c) for c in table.columns]
        table = table.reset_index().rename(columns={"row": "configuration"})
        out.append(Table(f"{title}: {' x '.join(rows)} against {col}", formatted(table),
                         data=table))
    return out


def results_section(data, ok):
    """Appendix: the per-configuration tables and the statistics across seeds, with the
    whole per-run index behind the latter."""
    items = summary_tables(summary(ok))
    cols = {"mu_err_norm_arcmin": "|μ error| [arcmin]", TIME_METRICS["1′"]: "t to 1′ [s]"}
    items.append(Table("Final |μ error| and time to 1′ (error-based) across seeds; seeds "
                       "that never get there are left out of the time statistics (n counts "
                       "the rest)", spread_table(ok, "configuration", cols),
                       "Its data file holds every run of the campaign.",
                       data=ok.reset_index(drop=True)))
    return Section(f"Appendix: {data.spec['name']}, every configuration", [], items + _pivots(ok),
                   kind="appendix")


def honesty_sentence(ok):
    """How many final axis errors lie inside the filter's ±3σ, and which configurations fail."""
    share = {name: within3(g) for name, g in ok.groupby("configuration", sort=False)}
    bad = [k for k, v in share.items() if v < 0.9]
    inside = np.concatenate([np.abs(ok[f"nerr_{a}"].to_numpy(dtype=float)) <= 3.0
                             for a in MU_AXES])
    est = proportion_ci(inside)
    text = (f"Filter honesty: {100 * est.value:.3g} % (95 % CI {100 * est.lo:.3g} to "
            f"{100 * est.hi:.3g} %) of the {est.n} final axis errors lie inside the filter's "
            "± 3σ (99.7 % for an honest Gaussian filter).")
    if bad:
        text += (f" {len(bad)} of {len(share)} configurations have less than 90 % inside: "
                 + "; ".join(f"{k} ({100 * share[k]:.3g} %)" for k in bad[:6])
                 + ("; ..." if len(bad) > 6 else "") + ".")
    return text
