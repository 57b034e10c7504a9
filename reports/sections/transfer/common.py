"""What the transfer-alignment report sections share: factors, labels, slices, times to a
fixed accuracy, per-seed tables and the estimate-with-interval plots of the findings.

A transfer campaign's index holds one row per run; the *factors* (:data:`FACTORS`) are the
run parameters a campaign may vary. Errors and sigmas of the mounting misalignment μ are per
master-body axis x, y, z (:data:`testbed.campaigns.storage.MU_AXES`) in arcmin (conventions:
docs/conventions.md). Convergence is the time after which every axis's error stays within a
fixed accuracy (:data:`TIME_METRICS`) to the end of the record; a run that never gets there
is "not within the record" (NaN in the index), never fast.
"""

from __future__ import annotations

import matplotlib.ticker
import numpy as np
import pandas as pd

from reports.figures import COLORS
from reports.stats import NOT_WITHIN
from testbed.campaigns.storage import MU_AXES
from testbed.campaigns.kinds import TransferParams
from testbed.campaigns.kinds.transfer import OWN

__all__ = ["FACTORS", "at_value", "TIME_METRICS", "RATIO_RANGE", "value_text",
           "varying",
           "reference", "label_runs", "reference_slice", "inf_nan", "within3", "run_info",
           "list_text", "history", "common_time", "stack",
           "time_text", "record_length", "by_seed", "geomean_others", "categorical_axis",
           "ci_points", "log_y", "time_axis", "grouped_ci", "forest"]

#: The factors a transfer campaign may vary, in display order, with their reference values:
#: the defaults of :class:`~testbed.campaigns.kinds.TransferParams`.
FACTORS = {name: TransferParams.model_fields[name].default for name in (
    "scheme", "scenario", "vibration", "flexure", "flexure_handling", "filter_period_s",
    "measurement", "slave_grade", "master_grade", "wing_rock_hz", "wing_rock_deg",
    "s_turn_bank_deg", "s_turn_half_period_s", "master_error", "flexure_sigma_scale",
    "flexure_tau_s")}
#: Times to reach and keep a fixed accuracy on every μ axis (error-based; index metric per
#: accuracy, per axis with ``_{x,y,z}`` before ``_s``): what the reports call convergence.
TIME_METRICS = {"1′": "t_1arcmin_err_s", "1 mrad": "t_1mrad_err_s"}


def value_text(factor, value):
    """A factor's value as the reports print it (``T = 0.1 s``, ``light flexure``, ...)."""
    if factor == "filter_period_s":
        return f"T = {value:g} s"
    if factor in ("vibration", "flexure") and value == OWN:
        return f"the scenario's own {factor}"
    if factor == "vibration":
        return "no vibration" if value == "none" else f"{value} vibration"
    if factor == "flexure":
        return "rigid wing" if value == "rigid" else f"{value} flexure"
    if factor == "flexure_handling":
        return f"flexure as {value}" if value != "none" else "flexure ignored"
    if factor == "measurement":
        return f"{value}d" if value == "average" else "sampled"
    if factor in ("wing_rock_hz", "wing_rock_deg", "s_turn_bank_deg", "s_turn_half_period_s"):
        if value is None or (isinstance(value, float) and np.isnan(value)):
            return "the scenario's own " + {"wing_rock_hz": "rock frequency",
                                            "wing_rock_deg": "rock amplitude",
                                            "s_turn_bank_deg": "S-turn bank",
                                            "s_turn_half_period_s": "S-turn period"}[factor]
        return {"wing_rock_hz": f"rock {value:g} Hz", "wing_rock_deg": f"rock {value:g}°",
                "s_turn_bank_deg": f"bank {value:g}°",
                "s_turn_half_period_s": f"half period {value:g} s"}[factor]
    if factor == "master_error":
        return f"{value} master-error model"
    if factor == "master_grade":
        return f"{value}-grade master"
    if factor in ("flexure_sigma_scale", "flexure_tau_s"):
        if value is None or (isinstance(value, float) and np.isnan(value)):
            return f"the preset's flexure {'σ' if factor == 'flexure_sigma_scale' else 'τ'}"
        return (f"flexure σ × {value:g}" if factor == "flexure_sigma_scale"
                else f"flexure τ = {value:g} s")
    return str(value)


def varying(ok):
    """The factors of :data:`FACTORS` that take more than one value in ``ok``."""
    return [f for f in FACTORS if f in ok and ok[f].astype(str).nunique() > 1]


def reference(ok, factor):
    """The reference value of a factor: its default when present, else the scenario's own
    (:data:`~testbed.campaigns.kinds.transfer.OWN`), else its first value."""
    values = list(pd.unique(ok[factor]))
    if FACTORS[factor] is None and ok[factor].isna().any():
        return None        # an optional override left unset: the scenario's own value
    return next((v for v in (FACTORS[factor], OWN) if v in values), values[0])


def at_value(column, value):
    """Rows of a factor's column equal to ``value`` (None: the unset ones, stored as NaN)."""
    return column.isna() if value is None else column == value


def label_runs(ok, factors):
    """A readable configuration label per row from the given factors."""
    if not factors:
        return pd.Series(["all runs"] * len(ok), index=ok.index)
    return ok[factors].apply(lambda r: ", ".join(value_text(f, r[f]) for f in factors), axis=1)


def reference_slice(ok, keep):
    """Rows where every varying factor not in ``keep`` is at its reference value (each
    factor's reference among the rows the earlier factors left: a sweep's own factors are
    unset on the other flights)."""
    sel = ok
    for f in varying(ok):
        if f not in keep and len(sel):
            sel = sel[at_value(sel[f], reference(sel, f))]
    return sel


def inf_nan(x):
    """Times with 'never' (NaN) as +inf, so medians and ranks count them as slowest."""
    x = np.asarray(x, dtype=float)
    return np.where(np.isnan(x), np.inf, x)


def within3(g):
    """Share of the final axis errors within ±3 filter sigma [-]."""
    n = np.concatenate([g[f"nerr_{a}"].to_numpy(dtype=float) for a in MU_AXES])
    return float(np.mean(np.abs(n) <= 3.0))


def run_info(data, ok):
    """The ``info`` of the first run of ``ok`` (what every run of the slice shares)."""
    return data.result(ok["run_id"].iloc[0])["info"]


def list_text(values, unit=""):
    """``1, 2.5, x`` plus a unit."""
    return ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values) + unit


def history(data, run_id):
    """A run's history table, read once per report."""
    cache = data.__dict__.setdefault("_histories", {})
    if run_id not in cache:
        cache[run_id] = data.table(run_id, "history")
    return cache[run_id]


def common_time(data, runs):
    """A time grid [s] inside every run's history, as fine as the finest one."""
    hist = [history(data, r)["t_s"].to_numpy() for r in runs["run_id"]]
    t0, t1 = max(h[0] for h in hist), min(h[-1] for h in hist)
    step = min(np.median(np.diff(h)) for h in hist)
    return np.arange(t0, t1 + 1e-9, step)


def stack(data, runs, column, t):
    """A history column of every run, interpolated onto ``t``: shape (n_runs, len(t))."""
    return np.vstack([np.interp(t, h["t_s"], h[column]) for h in
                      (history(data, r) for r in runs["run_id"])])


def time_text(t):
    """A time as text: ``12.3 s`` or ``not within the record`` (NaN or inf)."""
    return NOT_WITHIN if not np.isfinite(t) else f"{t:.3g} s"


def record_length(ok):
    """The record length [s] of the runs: where a time "not within the record" is censored."""
    return float(ok["duration_s"].max())


def by_seed(frame, factor, metric):
    """``metric`` per seed (rows, by ``seed_index``) and value of ``factor`` (columns).

    Every other factor must already be fixed; seeds missing for a value give NaN.

    Returns
    -------
    DataFrame, shape (n_seeds, n_values)
    """
    return frame.set_index(["seed_index", factor])[metric].unstack(factor).sort_index()


def geomean_others(table, column, censor=None):
    """Per seed, the geometric mean of every column of ``table`` but ``column``.

    Parameters
    ----------
    table : DataFrame, shape (n_seeds, n_values)
        Positive values (:func:`by_seed`); NaN: not within the record.
    column : object
        The column left out.
    censor : float, optional
        Value a NaN counts as (the record length for times); a seed where every other value
        is NaN gives NaN, so :func:`reports.stats.ratio_ci` knows it as censored. Without it,
        NaN values are left out of the mean.

    Returns
    -------
    ndarray, shape (n_seeds,)
    """
    x = table.drop(columns=column).to_numpy(dtype=float)
    missing = ~np.isfinite(x)
    if censor is not None:
        x = np.where(missing, censor, x)
    logs = np.log(np.where(missing & (censor is None), 1.0, x))  # a left-out value adds 0
    counts = (~missing).sum(axis=1) if censor is None else np.full(len(x), x.shape[1])
    out = np.exp(logs.sum(axis=1) / np.maximum(counts, 1))
    out[missing.all(axis=1)] = np.nan
    return out


def categorical_axis(ax, labels, xlabel=None):
    """Category names as x ticks (rotated when long)."""
    long = max(len(str(v)) for v in labels) > 8
    ax.set_xticks(range(len(labels)), labels, rotation=30 if long else 0,
                  ha="right" if long else "center", fontsize=7)
    ax.set_xlim(-0.6, len(labels) - 0.4)
    if xlabel:
        ax.set_xlabel(xlabel)


def ci_points(ax, x, estimates, color, label, top=None, marker="o"):
    """Estimates with their 95 % intervals as points with error bars.

    Parameters
    ----------
    ax : matplotlib Axes
    x : array_like, shape (n,)
        Positions.
    estimates : list of reports.stats.Estimate, length n
        NaN values are skipped. With ``top`` (the record length of times), an infinite value
        (not within the record) is drawn as a hollow triangle at ``top`` and an infinite
        upper bound as a bar to ``top``; without it, infinite bounds run to the axis edge.
    """
    if not len(estimates):
        return
    x = np.asarray(x, dtype=float)
    v = np.array([e.value for e in estimates], dtype=float)
    lo = np.array([e.lo for e in estimates], dtype=float)
    hi = np.array([e.hi for e in estimates], dtype=float)
    edge = top if top is not None else np.nanmax(np.where(np.isfinite(hi), hi, v)) * 10
    hi = np.where(np.isinf(hi), edge, hi)
    # unbounded intervals run to the axis; a lower bound beyond the record sits on its line
    lo = np.where(np.isneginf(lo), 0.0, np.where(np.isposinf(lo), edge, lo))
    never = np.isinf(v)
    shown = np.where(never, np.nan, v)
    ok = np.isfinite(shown)
    if ok.any():
        ax.errorbar(x[ok], shown[ok], yerr=[shown[ok] - lo[ok], hi[ok] - shown[ok]],
                    fmt=marker, ms=4, color=color, capsize=2, lw=1, label=label)
    if never.any() and top is not None:
        ax.vlines(x[never], lo[never], top, color=color, lw=0.8, alpha=0.35)
        ax.plot(x[never], np.full(never.sum(), top), "^", ms=5, mfc="none", color=color,
                ls="none", label=None if ok.any() else label)


def log_y(ax, ylabel):
    """A log y axis labelled with plain numbers (1, 2, 5, 10, ...)."""
    ax.set_yscale("log")
    ax.yaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
    ax.yaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_ylabel(ylabel, fontsize=8)


def time_axis(ax, top, accuracy):
    """A time-to-accuracy axis from 0 to a little above the record length ``top`` [s]."""
    ax.axhline(top, color="0.4", lw=0.8, ls=":")
    ax.annotate(f"record length (△: median {NOT_WITHIN})", (1.0, 1.06 * top), fontsize=6.5,
                xycoords=("axes fraction", "data"), ha="right", va="bottom", color="0.3")
    ax.set_ylim(0.0, 1.16 * top)
    ax.set_ylabel(f"time to {accuracy} [s]", fontsize=8)


def grouped_ci(ax, frame, x_factor, series_factor, estimate, top=None):
    """Estimates per value of ``x_factor`` (categories on x) and of ``series_factor`` (one
    colour each, side by side), with their intervals (:func:`ci_points`).

    Parameters
    ----------
    frame : DataFrame
        Index rows with every other factor fixed.
    estimate : callable
        ``estimate(rows) -> reports.stats.Estimate`` of one configuration's runs.
    top : float, optional
        The record length, for times (see :func:`ci_points`).
    """
    xs = list(pd.unique(frame[x_factor]))
    series = list(pd.unique(frame[series_factor])) if series_factor else [None]
    width = 0.7 / len(series)
    for i, level in enumerate(series):
        rows = frame if level is None else frame[frame[series_factor] == level]
        groups = dict(list(rows.groupby(x_factor, sort=False)))
        pos = [j for j, x in enumerate(xs) if x in groups]
        ci_points(ax, np.array(pos) + (i - (len(series) - 1) / 2) * width,
                  [estimate(groups[xs[j]]) for j in pos], COLORS[i % len(COLORS)],
                  value_text(series_factor, level) if series_factor else None, top=top)
    categorical_axis(ax, [value_text(x_factor, x) for x in xs])
    ax.grid(True, axis="y", which="both", alpha=0.25)


#: The ratios a forest plot shows [-] (wider intervals run to its edges).
RATIO_RANGE = (0.02, 50.0)


def forest(ax, y, estimates, color, filled, label=None, marker="o"):
    """Ratios with their intervals as horizontal bars at rows ``y`` (log x axis).

    Parameters
    ----------
    y : array_like, shape (n,)
    estimates : list of reports.stats.Estimate, length n
    filled : array_like of bool, shape (n,)
        Filled marker (a verdict) or hollow (inconclusive).
    """
    v = np.array([e.value for e in estimates], dtype=float)
    lo, hi = (np.clip([getattr(e, k) for e in estimates], *RATIO_RANGE) for k in ("lo", "hi"))
    y, filled = np.asarray(y, dtype=float), np.asarray(filled, dtype=bool)
    ax.errorbar(v, y, xerr=[v - lo, hi - v], fmt="none", color=color, lw=1, capsize=2)
    for sel, face in ((filled, color), (~filled, "none")):
        if sel.any():
            ax.plot(v[sel], y[sel], marker, ms=5, color=color, mfc=face, ls="none",
                    label=label)
            label = None
    ax.axvline(1.0, color="0.3", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlim(*RATIO_RANGE)
    ax.grid(True, axis="x", which="both", alpha=0.25)
