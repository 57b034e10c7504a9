"""The filter-period study: convergence and final error against the filter period, and the
beat between the period and the wing rock."""

from __future__ import annotations

import numpy as np
import pandas as pd

from reports import figures
from reports.document import Figure, Section
from reports.sections.transfer.common import (SETTLE_FACTOR, inf_nan, reference_slice,
                                              run_info, settling_time, value_text, varying)
from reports.sections.transfer.histories import envelope_figure
from reports.tables import rms

__all__ = ["period_sentences", "period_section"]


def period_sentences(ok):
    """Per scheme and measurement window, the range of RMS |μ error| over the periods."""
    if "filter_period_s" not in varying(ok):
        return []
    out = []
    base = reference_slice(ok, ["filter_period_s", "scheme", "measurement"])
    for (scheme, meas), g in base.groupby(["scheme", "measurement"], sort=False):
        err = g.groupby("filter_period_s")["mu_err_norm_arcmin"].apply(rms)
        out.append(f"{scheme}, {value_text('measurement', meas)}: RMS |μ error| from "
                   f"{err.min():.3g} arcmin (T = {err.idxmin():g} s) to {err.max():.3g} arcmin "
                   f"(T = {err.idxmax():g} s).")
    return out


def _beat_lines(data, ok):
    """Filter periods [s] that are multiples of half the wing-rock period, as vlines."""
    info = run_info(data, ok)
    if info["scenario"]["manoeuvre"] != "wing-rock":
        return []
    f = info["wing_rock"]["frequency_hz"]
    periods = sorted(pd.unique(ok["filter_period_s"]))
    return [(k / (2 * f), f"{k}/(2f), f = {f:g} Hz") for k in (1, 2, 3, 4)
            if periods[0] <= k / (2 * f) <= periods[-1]]


def period_section(data, ok):
    """Filter period: times and error against the period; None unless the period varies."""
    if "filter_period_s" not in varying(ok):
        return None
    base = reference_slice(ok, ["filter_period_s", "scheme", "measurement"])
    key = [f for f in ("scheme", "measurement") if f in varying(base)]
    s_curves, t_curves, e_curves = [], [], []
    for name, g in (base.groupby(key, sort=False) if key else [("all", base)]):
        per = g.groupby("filter_period_s")
        name = name if isinstance(name, tuple) else (name,)
        label = ", ".join(value_text(f, v) for f, v in zip(key, name)) or "all runs"
        x = np.array(list(per.groups))
        s_curves.append((label, x, [settling_time(data, h) for _, h in per]))
        t_curves.append((label, x, per["t_1mrad_err_s"].apply(
            lambda v: np.median(inf_nan(v))).to_numpy()))
        e_curves.append((label, x, per["mu_err_norm_arcmin"].apply(rms).to_numpy()))
    vlines = _beat_lines(data, base)
    fig = figures.versus("Convergence time and final error vs filter period", [
        {"ylabel": "settling time [s]", "curves": s_curves, "vlines": vlines},
        {"ylabel": "median time to 1 mrad [s]", "curves": t_curves, "vlines": vlines},
        {"ylabel": "RMS final |μ error| [arcmin]", "curves": e_curves, "vlines": vlines,
         "log": True}], "filter period [s]", xlog=True)
    items = [Figure("Convergence time vs filter period", fig,
                    f"Settling time: after which the RMS |μ error| over seeds stays below "
                    f"{SETTLE_FACTOR:g} times its final level (a gap: not within the record). "
                    "Time to 1 mrad: median over seeds "
                    "of the time after which every μ axis's error stays within 1 mrad (x along "
                    "the top edge, one row per curve: the median seed never gets there). "
                    "Dotted: periods that are multiples of half the wing-rock period, where the "
                    "sampled attitude repeats its phase.")]
    items += _beat_figure(data, base, vlines)
    return Section("Filter period", period_sentences(ok), items)


def _beat_figure(data, base, vlines):
    """Error histories at the worst beat period against neighbouring periods."""
    if not vlines:
        return []
    beat = vlines[0][0]
    near = base[np.isclose(base["filter_period_s"], beat)]
    worst = near.groupby(["scheme", "measurement"])["mu_err_norm_arcmin"].apply(rms).idxmax()
    runs = base[(base["scheme"] == worst[0]) & (base["measurement"] == worst[1])]
    periods = sorted(pd.unique(runs["filter_period_s"]))
    i = int(np.argmin(np.abs(np.array(periods) - beat)))
    chosen = sorted({periods[0], periods[max(i - 1, 0)], periods[i],
                     periods[min(i + 1, len(periods) - 1)]})
    runs = runs[runs["filter_period_s"].isin(chosen)]
    return [envelope_figure(data, runs, "filter_period_s",
                            f"{worst[0]}, {value_text('measurement', worst[1])}, periods "
                            f"around the beat period {beat:g} s")]
