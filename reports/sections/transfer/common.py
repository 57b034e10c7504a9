"""What the transfer-alignment report sections share: factors, labels, slices, settling time.

A transfer campaign's index holds one row per run; the *factors* (:data:`FACTORS`) are the
run parameters a campaign may vary. Errors and sigmas of the mounting misalignment μ are per
master-body axis x, y, z (:data:`testbed.campaigns.storage.MU_AXES`) in arcmin (conventions:
docs/conventions.md).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from sinsalign.convergence import time_within
from testbed.campaigns.storage import MU_AXES
from testbed.campaigns.kinds import TransferParams
from testbed.campaigns.kinds.transfer import OWN

__all__ = ["FACTORS", "SETTLE_FACTOR", "value_text", "varying", "reference",
           "label_runs", "reference_slice", "inf_nan", "within3", "run_info", "list_text",
           "history", "common_time", "stack", "settling_time", "settle_text"]

#: The factors a transfer campaign may vary, in display order, with their reference values:
#: the defaults of :class:`~testbed.campaigns.kinds.TransferParams`.
FACTORS = {name: TransferParams.model_fields[name].default for name in (
    "scheme", "scenario", "vibration", "flexure", "flexure_handling", "filter_period_s",
    "measurement", "slave_grade", "master_grade", "wing_rock_hz", "master_error")}
#: The settling time: the RMS |μ error| stays below this times its final level.
SETTLE_FACTOR = 1.5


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
    if factor == "wing_rock_hz":
        return f"rock {value:g} Hz"
    if factor == "master_error":
        return f"{value} master-error model"
    if factor == "master_grade":
        return f"{value}-grade master"
    return str(value)


def varying(ok):
    """The factors of :data:`FACTORS` that take more than one value in ``ok``."""
    return [f for f in FACTORS if f in ok and ok[f].astype(str).nunique() > 1]


def reference(ok, factor):
    """The reference value of a factor: its default when present, else the scenario's own
    (:data:`~testbed.campaigns.kinds.transfer.OWN`), else its first value."""
    values = list(pd.unique(ok[factor]))
    return next((v for v in (FACTORS[factor], OWN) if v in values), values[0])


def label_runs(ok, factors):
    """A readable configuration label per row from the given factors."""
    if not factors:
        return pd.Series(["all runs"] * len(ok), index=ok.index)
    return ok[factors].apply(lambda r: ", ".join(value_text(f, r[f]) for f in factors), axis=1)


def reference_slice(ok, keep):
    """Rows where every varying factor not in ``keep`` is at its reference value."""
    sel = ok
    for f in varying(ok):
        if f not in keep:
            sel = sel[sel[f] == reference(ok, f)]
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


def settling_time(data, runs, factor=SETTLE_FACTOR):
    """When the RMS over seeds of |μ error| settles [s].

    The first time after which the RMS stays at or below ``factor`` times its mean over the
    last tenth of the record (:func:`sinsalign.convergence.time_within`).

    Returns
    -------
    float
        The settling time [s]; NaN when the RMS is above the bound at the last sample: it has
        not settled within the record (shown as such by :func:`settle_text`).
    """
    t = common_time(data, runs)
    rms = np.sqrt(sum(stack(data, runs, f"mu_err_{a}_arcmin", t) ** 2
                      for a in MU_AXES).mean(axis=0))
    final = rms[t >= t[0] + 0.9 * (t[-1] - t[0])].mean()
    return time_within(t, ~(rms > factor * final))


def settle_text(t):
    """A settling time as text: ``12.3 s`` or ``not within the record``."""
    return "not within the record" if np.isnan(t) else f"{t:.3g} s"
