"""The filter-period study (course notes 7.4.5): accuracy and time to 1′ / 1 mrad against the
filter period, per scheme, averaged against sampled measurements, and the beat between the
period and the wing rock.

Every number carries its 95 % interval (:mod:`reports.stats`); comparisons between periods or
measurement windows are paired by ``seed_index`` (the runs share instruments and noise). The
beat periods are a quarter and half of the rocking period: a sampled measurement taken every
half period sees the rock at the same phase each time.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np
import pandas as pd

from reports.document import Figure, Section, Table
from reports.figures import COLORS
from reports.sections.transfer.common import run_info, value_text, varying
from reports.sections.transfer.histories import envelope_figure
from reports.stats import NEAR, median_ci, paired, ratio_ci, rms_ci, verdict
from reports.tables import formatted

__all__ = ["TIMES", "beat_periods", "ci_curve", "log_x_axis", "panel_row", "period_findings",
           "period_section", "period_table", "time_panel", "transfer_campaign"]

#: The times to a fixed accuracy the figures show: index column -> label.
TIMES = {"t_1arcmin_err_s": "1′", "t_1mrad_err_s": "1 mrad"}
#: Scheme of the answer's first sentence (the transfer default).
REFERENCE_SCHEME = "velocity+attitude"
#: Width [inch] of a findings figure (the A4 text width) and the height of one row of panels.
WIDTH_IN, ROW_IN = 6.5, 3.0


def transfer_campaign(campaigns, factor):
    """The first ``transfer`` campaign whose successful runs vary ``factor``, and its runs."""
    for data in campaigns:
        if data.kind == "transfer" and len(data.ok) and factor in data.ok and \
                data.ok[factor].astype(str).nunique() > 1:
            return data, data.ok
    return None, None


def beat_periods(frequency_hz):
    """The beat periods of a wing rock [s] -> label: a quarter and half its rocking period."""
    return {0.25 / frequency_hz: "¼ rock period", 0.5 / frequency_hz: "½ rock period"}


def period_table(ok):
    """Per scheme, measurement window and period: seeds, RMS final |μ error| and the median
    times to 1′ and 1 mrad, each an :class:`~reports.stats.Estimate`.

    Returns
    -------
    DataFrame
        Columns ``scheme, measurement, filter_period_s, seeds, err, t_1arcmin_err_s,
        t_1mrad_err_s`` (the last three hold Estimates).
    """
    rows = []
    for (scheme, meas, period), g in ok.groupby(["scheme", "measurement", "filter_period_s"],
                                                sort=True):
        rows.append({"scheme": scheme, "measurement": meas, "filter_period_s": period,
                     "seeds": len(g), "err": rms_ci(g["mu_err_norm_arcmin"]),
                     **{c: median_ci(g[c]) for c in TIMES}})
    return pd.DataFrame(rows)


def ci_curve(ax, x, estimates, color, label, ls="-", shift=1.0, top=None):
    """Estimates with their 95 % intervals against ``x``: a line through the values, the
    intervals as error bars; with ``top`` (a time axis) infinite values and bounds ("not within
    the record") are drawn into the band above ``top`` (:func:`time_panel`)."""
    x = np.asarray(x, dtype=float) * shift   # shift: side by side on a log x axis
    value, lo, hi = (np.array([getattr(e, k) for e in estimates], dtype=float)
                     for k in ("value", "lo", "hi"))
    if top is not None:
        never = np.isinf(value)
        value, hi = np.where(never, 1.06 * top, value), np.where(np.isinf(hi), 1.12 * top, hi)
        lo = np.where(np.isinf(lo), 1.06 * top, lo)
        ax.plot(x[never], value[never], "^", mfc="none", color=color, ms=5)
        value = np.where(never, np.nan, value)
    ax.errorbar(x, value, yerr=[np.clip(value - lo, 0, None), np.clip(hi - value, 0, None)],
                fmt="o", ls=ls, ms=3, lw=1.1, elinewidth=0.7, capsize=1.5, color=color,
                label=label)


def time_panel(ax, record_s, title):
    """A time-to-accuracy axis from 0 to the record length, with the band above it that
    stands for "not within the record"."""
    ax.axhspan(record_s, 1.12 * record_s, color="0.85", zorder=0)
    ax.annotate("not within the record", (0.01, 1.09 * record_s),
                xycoords=("axes fraction", "data"), fontsize=6.5, va="center", color="0.3")
    ax.set_ylim(0.0, 1.12 * record_s)
    ax.set_title(title, fontsize=9)


def panel_row(n):
    """A findings figure of ``n`` panels side by side sharing their y axis: (figure, axes)."""
    fig, axes = plt.subplots(1, n, figsize=(WIDTH_IN, ROW_IN + 0.6), sharey=True,
                             squeeze=False)
    return fig, list(axes[0])


def log_x_axis(ax, ticks, xlabel, title=None):
    """A log x axis labelled at ``ticks`` in plain numbers, a grid and a small title."""
    ax.set_xscale("log")
    ax.set_xticks(ticks, [f"{t:.3g}" for t in ticks], fontsize=7)
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel(xlabel)
    if title is not None:
        ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.25)


def _ticks(periods):
    """Round periods [s] inside the range of ``periods``, for the x axis."""
    lo, hi = min(periods), max(periods)
    return [p for p in (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0) if lo <= p <= hi]


def _beat_lines(ax, beats):
    for x, label in beats.items():
        ax.axvline(x, color="0.3", ls=":", lw=1.0)
        ax.annotate(label, (x, 0.02), xycoords=("data", "axes fraction"), fontsize=6.5,
                    rotation=90, ha="right", va="bottom", color="0.3")


def _schemes(table):
    order = [REFERENCE_SCHEME, "velocity", "attitude"]
    return sorted(pd.unique(table["scheme"]), key=lambda s: order.index(s) if s in order else 9)


def _accuracy_figure(table, beats):
    meas = list(pd.unique(table["measurement"]))
    fig, axes = panel_row(len(meas))
    for ax, m in zip(axes, meas):
        for i, s in enumerate(_schemes(table)):
            g = table[(table["scheme"] == s) & (table["measurement"] == m)]
            ci_curve(ax, g["filter_period_s"], g["err"], COLORS[i], s, shift=1.04 ** i)
        _beat_lines(ax, beats)
        ax.set_yscale("log")
        log_x_axis(ax, _ticks(table["filter_period_s"]), "filter period [s]",
                   value_text("measurement", m))
    axes[0].set_ylabel("RMS final |μ error| [arcmin]")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return Figure("Accuracy against the filter period", fig,
                  "RMS over the seeds of the final |μ error| with its 95 % interval (chi-square), "
                  "per scheme; left averaged, right sampled measurements. Dotted: the beat "
                  "periods, a quarter and half of the rocking period.")


def _time_figure(table, beats, record_s):
    fig, axes = panel_row(len(TIMES))
    for ax, (col, label) in zip(axes, TIMES.items()):
        time_panel(ax, record_s, f"time to {label}")
        k = 0
        for i, s in enumerate(_schemes(table)):
            for m, ls in (("average", "-"), ("sample", "--")):
                g = table[(table["scheme"] == s) & (table["measurement"] == m)]
                if len(g):
                    ci_curve(ax, g["filter_period_s"], g[col], COLORS[i],
                             f"{s}, {value_text('measurement', m)}", ls, 1.03 ** k, record_s)
                    k += 1
        _beat_lines(ax, beats)
        log_x_axis(ax, _ticks(table["filter_period_s"]), "filter period [s]")
    axes[0].set_ylabel("median time [s]")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=6.5, loc="lower center", ncol=3)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    return Figure("Time to 1′ and to 1 mrad against the filter period", fig,
                  "Median over the seeds of the time after which every μ axis's error stays "
                  "within 1′ (left) or 1 mrad (right), with its distribution-free 95 % interval; "
                  "solid averaged, dashed sampled. Grey band: not within the record (open "
                  "triangles: the median run never got there; bars into the band: the interval "
                  "is open upwards).")


def _sample_ratios(ok, schemes, periods):
    """Per scheme and period: the paired ratio sampled / averaged of the final |μ error|."""
    out = {}
    for s in schemes:
        for p in periods:
            g = ok[(ok["scheme"] == s) & np.isclose(ok["filter_period_s"], p)]
            out[s, p] = ratio_ci(*paired(g, "measurement", "sample", "average",
                                         "mu_err_norm_arcmin"))
    return out


def _ratio_figure(ratios, schemes, periods, beats):
    fig, ax = plt.subplots(figsize=(WIDTH_IN, ROW_IN))
    for i, s in enumerate(schemes):
        ci_curve(ax, periods, [ratios[s, p] for p in periods], COLORS[i], s, shift=1.04 ** i)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhspan(1 / NEAR, NEAR, color="0.9", zorder=0, label=f"within {NEAR:g}x either way")
    _beat_lines(ax, beats)
    ax.set(yscale="log", ylabel="sampled / averaged |μ error|")
    log_x_axis(ax, _ticks(periods), "filter period [s]")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return Figure("Sampled against averaged measurements, paired by seed", fig,
                  "Geometric mean over the seeds of the ratio of the final |μ error| sampled / "
                  "averaged (same instruments and noise), with its 95 % t interval; above 1 "
                  "sampling is worse.")


def _neighbour_ratio(g, beat, periods):
    """Paired ratio of the final |μ error| at the beat period to that at its two neighbouring
    periods (per seed their geometric mean)."""
    i = int(np.argmin(np.abs(np.asarray(periods) - beat)))
    if not 0 < i < len(periods) - 1:
        return None, ()
    sides = [g[np.isclose(g["filter_period_s"], p)].set_index("seed_index")["mu_err_norm_arcmin"]
             for p in (periods[i], periods[i - 1], periods[i + 1])]
    j = pd.concat(sides, axis=1, join="inner")
    return ratio_ci(j.iloc[:, 0], np.sqrt(j.iloc[:, 1] * j.iloc[:, 2])), (periods[i - 1],
                                                                          periods[i + 1])


def _answer(ok, table, ratios, beats, periods, record_s):
    ref = REFERENCE_SCHEME if REFERENCE_SCHEME in set(ok["scheme"]) else _schemes(table)[0]
    out = []
    avg = table[(table["scheme"] == ref) & (table["measurement"] == "average")]
    if len(avg):
        first, last = avg.iloc[0], avg.iloc[-1]
        g = ok[(ok["scheme"] == ref) & (ok["measurement"] == "average")]
        longer = ratio_ci(*paired(g, "filter_period_s", last["filter_period_s"],
                                  first["filter_period_s"], "mu_err_norm_arcmin"))
        t_ratio = ratio_ci(*paired(g, "filter_period_s", last["filter_period_s"],
                                   first["filter_period_s"], "t_1mrad_err_s"), censor=record_s)
        out.append(
            f"{ref}, averaged: RMS final |μ error| {first['err'].text('arcmin')} at "
            f"T = {first['filter_period_s']:g} s and {last['err'].text('arcmin')} at "
            f"T = {last['filter_period_s']:g} s; paired ratio {longer.text()}: a long period "
            f"is less accurate -- {verdict(longer, 'above')}. Median time to 1 mrad "
            f"{first['t_1mrad_err_s'].text('s')} and {last['t_1mrad_err_s'].text('s')}; paired "
            f"ratio {t_ratio.text()} (times not within the {record_s:g} s record counted as "
            f"{record_s:g} s): slower -- {verdict(t_ratio, 'above')}.")
    for beat, name in beats.items():
        near = [p for p in periods if np.isclose(p, beat)]
        if not near:
            continue
        parts = [f"{s} {ratios[s, near[0]].text()} ({verdict(ratios[s, near[0]], 'above')})"
                 for s in _schemes(table) if (s, near[0]) in ratios]
        if parts:
            out.append(f"At the {name} (T = {beat:g} s) sampling against averaging, paired "
                       f"ratio of the final |μ error| per scheme, claim 'sampling is worse': "
                       f"{'; '.join(parts)}.")
        sampled = ok[ok["measurement"] == "sample"]
        parts = []
        for s in _schemes(table):
            est, nb = _neighbour_ratio(sampled[sampled["scheme"] == s], beat, periods)
            if est is not None:
                parts.append(f"{s} {est.text()} ({verdict(est, 'above')})")
        if parts:
            out.append(f"Sampled at the {name} against the periods either side ({nb[0]:g} s "
                       f"and {nb[1]:g} s, per seed their geometric mean), claim 'the beat "
                       f"period is worse': {'; '.join(parts)}.")
    return out


def period_findings(campaigns):
    """Findings of the filter-period study: a ``Section(kind="findings")``, or None when no
    campaign varies the filter period."""
    data, ok = transfer_campaign(campaigns, "filter_period_s")
    if data is None:
        return None
    info = run_info(data, ok)
    record_s = float(ok["duration_s"].max())
    beats = beat_periods(info["wing_rock"]["frequency_hz"]) if (
        info["scenario"]["manoeuvre"] == "wing-rock") else {}
    table = period_table(ok)
    periods = sorted(pd.unique(ok["filter_period_s"]))
    schemes = _schemes(table)
    ratios = (_sample_ratios(ok, schemes, periods) if ok["measurement"].nunique() > 1 else {})
    n = ok["seed_index"].nunique()
    question = ("Question (course notes 7.4.5): how long may the filter period be before the "
                "mounting misalignment μ is estimated less accurately or more slowly, and does "
                "a period that beats with the manoeuvre (a quarter or half of the rocking "
                "period) hurt sampled measurements more than averaged ones?")
    rock = info["wing_rock"]
    flight = (f"a {rock['amplitude_deg']:g}° {rock['frequency_hz']:g} Hz wing rock (rocking "
              f"period {1 / rock['frequency_hz']:g} s)" if beats else info["scenario"]["name"])
    setup = (f"Setup: {n} seeds per configuration, {record_s:g} s records of {flight}, filter "
             f"periods {periods[0]:g} to {periods[-1]:g} s, schemes {', '.join(schemes)}. "
             "Verdicts are 'supported' or 'refuted' only when the whole 95 % interval says so.")
    items = [_accuracy_figure(table, beats), _time_figure(table, beats, record_s)]
    if ratios:
        items.append(_ratio_figure(ratios, schemes, periods, beats))
    return Section("Findings: filter-period",
                   [question, setup, *_answer(ok, table, ratios, beats, periods, record_s)],
                   items, kind="findings")


def _table_text(table):
    shown = table.assign(**{c: table[c].map(lambda e, u=u: e.text(u)) for c, u in
                            (("err", "arcmin"), *((c, "s") for c in TIMES))})
    return formatted(shown.rename(columns={
        "filter_period_s": "T [s]", "err": "RMS final |μ error|",
        **{c: f"median time to {label}" for c, label in TIMES.items()}}))


def period_section(data, ok):
    """Appendix of the filter-period study: the per-configuration table (the whole index
    beside it) and the error histories around the beat period; None unless the period
    varies."""
    if "filter_period_s" not in varying(ok):
        return None
    items = [Table("Filter period: accuracy and times per configuration",
                   _table_text(period_table(ok)),
                   "95 % intervals: chi-square for the RMS, order statistics for the medians.",
                   data=ok)]
    items += _beat_figure(data, ok)
    return Section("Appendix: filter period per configuration", [], items, kind="appendix")


def _beat_figure(data, ok):
    """Error histories at the half-rock beat period against the periods either side, sampled
    measurements of the reference scheme."""
    info = run_info(data, ok)
    if info["scenario"]["manoeuvre"] != "wing-rock" or "sample" not in set(ok["measurement"]):
        return []
    beat = 0.5 / info["wing_rock"]["frequency_hz"]
    scheme = REFERENCE_SCHEME if REFERENCE_SCHEME in set(ok["scheme"]) else ok["scheme"].iloc[0]
    runs = ok[(ok["scheme"] == scheme) & (ok["measurement"] == "sample")]
    periods = sorted(pd.unique(runs["filter_period_s"]))
    i = int(np.argmin(np.abs(np.array(periods) - beat)))
    chosen = periods[max(i - 1, 0): i + 2]
    return [envelope_figure(data, runs[runs["filter_period_s"].isin(chosen)], "filter_period_s",
                            f"{scheme}, sampled, periods around the beat period {beat:g} s")]
