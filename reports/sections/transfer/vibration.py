"""The vibration study (course notes 7.4.4): how wing vibration degrades each scheme's μ
estimate, and whether averaging the measurements over the filter period protects it.

Every comparison is a per-seed ratio (:func:`reports.stats.ratio_ci`; seed i of every
configuration shares instruments and noise) of the final |μ error|: strong against no
vibration per scheme and measurement window, sampled against averaged per scheme and level.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd

from reports.document import Figure, Section
from reports.figures import COLORS
from reports.sections.transfer.common import (TIME_METRICS, forest, grouped_ci, log_y,
                                              record_length,
                                              reference_slice, time_axis, value_text, varying)
from reports.stats import median_ci, paired, ratio_ci, rms_ci, verdict

__all__ = ["QUESTION", "vibration_effects", "window_effects", "vibration_sentences",
           "vibration_findings"]

QUESTION = ("Question (course notes 7.4.4): how much does wing vibration degrade each "
            "scheme's estimate of the mounting misalignment μ, and does averaging the "
            "measurements over the filter period (against sampling them) protect it?")
ERROR = "mu_err_norm_arcmin"
#: Undecided schemes are named in a sentence up to this many.
MAX_NAMED = 4
#: The accuracy whose time the findings show.
ACCURACY = "1′"


def vibration_effects(ok, schemes=None, measurement=None):
    """Final |μ error| with strong over no vibration per scheme, paired by seed.

    Parameters
    ----------
    ok : DataFrame
        A campaign's index rows.
    schemes : list of str, optional
        Default: every scheme of ``ok``.
    measurement : str, optional
        The measurement window (default: its reference value).

    Returns
    -------
    dict of str -> reports.stats.Estimate
        Empty unless the campaign holds both 'none' and 'strong' vibration.
    """
    if "vibration" not in varying(ok) or not {"none", "strong"} <= set(ok["vibration"]):
        return {}
    keep = ["scheme", "vibration"] + (["measurement"] if measurement else [])
    vib = reference_slice(ok, keep)
    if measurement:
        vib = vib[vib["measurement"] == measurement]
    out = {}
    for s in schemes or list(pd.unique(vib["scheme"])):
        rows = vib[vib["scheme"] == s]
        if len(rows):
            out[s] = ratio_ci(*paired(rows, "vibration", "strong", "none", ERROR))
    return out


def window_effects(ok, level):
    """Final |μ error| sampled over averaged per scheme at one vibration level, paired by
    seed: dict scheme -> Estimate (empty unless the window varies)."""
    if "measurement" not in varying(ok):
        return {}
    rows = reference_slice(ok, ["scheme", "vibration", "measurement"])
    rows = rows[rows["vibration"] == level]
    return {s: ratio_ci(*paired(g, "measurement", "sample", "average", ERROR))
            for s, g in rows.groupby("scheme", sort=False)}


def _split(effects):
    """Schemes whose ratio is surely above 1, surely below, and the rest."""
    out = {"supported": [], "refuted": [], "inconclusive": []}
    for s, e in effects.items():
        out[verdict(e, "above")].append(s)
    return out["supported"], out["refuted"], out["inconclusive"]


def _list(effects, names):
    return ", ".join(f"{s} by a factor {effects[s].text()}" for s in names)


def _effect_sentence(effects, what, grows, shrinks):
    """``what`` grows / shrinks (paired ratios with intervals) for the schemes whose interval
    says so; the others are named only (their intervals include 1; the figures show them)."""
    up, down, unsure = _split(effects)
    parts = [f"{grows} for {_list(effects, up)}"] if up else []
    if down:
        parts.append(f"{shrinks} for {_list(effects, down)}")
    if unsure:  # named when few; the figure shows every one
        names = f" ({', '.join(unsure)})" if len(unsure) <= MAX_NAMED else ""
        parts.append(f"the seeds cannot tell for {'the other ' if parts else ''}"
                     f"{len(unsure)} scheme{'s' if len(unsure) > 1 else ''}{names}")
    return f"{what}, paired by seed: " + "; ".join(parts) + "."


def vibration_sentences(ok, measurement=None):
    """Which schemes strong vibration (against none) surely hurts or helps."""
    effects = vibration_effects(ok, measurement=measurement)
    if not effects:
        return []
    window = f" ({value_text('measurement', measurement)})" if measurement else ""
    return [_effect_sentence(effects, f"Strong against no vibration{window}, the final "
                             "|μ error|", "it grows", "it shrinks")]


def _window_sentences(ok):
    out = []
    for level in ("strong", "none"):
        effects = window_effects(ok, level) if level in set(ok["vibration"]) else {}
        if effects:
            out.append(_effect_sentence(
                effects, f"Sampled against averaged measurements with {value_text('vibration', level)}, the final |μ error|",
                "sampling makes it larger (averaging helps)",
                "sampling makes it smaller (averaging hurts)"))
    return out


def _level_sentence(ok):
    """RMS error without and with strong vibration per scheme (reference window)."""
    rows = reference_slice(ok, ["scheme", "vibration"])
    parts = []
    for s, g in rows.groupby("scheme", sort=False):
        e = {v: rms_ci(h[ERROR]) for v, h in g.groupby("vibration")}
        if {"none", "strong"} <= set(e):
            parts.append(f"{s} {e['none'].text('arcmin')} without, {e['strong'].text('arcmin')} "
                         "with strong vibration")
    return [f"RMS final |μ error|: {'; '.join(parts)}."] if parts else []


def _accuracy_figure(ok):
    """RMS final |μ error| against vibration level, per scheme, one panel per window."""
    windows = list(pd.unique(ok["measurement"])) if "measurement" in varying(ok) else [None]
    fig, axes = plt.subplots(1, len(windows), figsize=(6.5, 3.6), sharey=True, squeeze=False)
    for ax, w in zip(axes[0], windows):
        rows = reference_slice(ok, ["scheme", "vibration", "measurement"])
        rows = rows if w is None else rows[rows["measurement"] == w]
        grouped_ci(ax, rows, "vibration", "scheme", lambda g: rms_ci(g[ERROR]))
        log_y(ax, "RMS final |μ error| [arcmin]" if w == windows[0] else "")
        ax.set_title(value_text("measurement", w) if w else "all runs", fontsize=8)
    axes[0, 0].legend(fontsize=6.5, loc="best")
    fig.tight_layout()
    return Figure("Final |μ error| against vibration level per scheme and window", fig,
                  "RMS over seeds of the final |μ error| (log scale) with its 95 % chi-square "
                  "interval; left and right: measurements averaged over the filter period or "
                  "sampled at its end.")


def _time_figure(ok):
    """Median time to 1′ against vibration level per scheme (reference window)."""
    rows = reference_slice(ok, ["scheme", "vibration"])
    fig, ax = plt.subplots(figsize=(6.5, 2.8))
    grouped_ci(ax, rows, "vibration", "scheme", lambda g: median_ci(g[TIME_METRICS[ACCURACY]]),
               top=record_length(ok))
    time_axis(ax, record_length(ok), ACCURACY)
    ax.legend(fontsize=6.5, ncol=4, loc="lower left")
    fig.tight_layout()
    return Figure(f"Time to {ACCURACY} against vibration level per scheme", fig,
                  f"Median over seeds of the time after which every μ axis stays within "
                  f"{ACCURACY}, with its 95 % order-statistic interval (unbounded above with 5 "
                  "seeds or fewer); hollow triangle on the record-length line: the median seed "
                  "does not get there within the record. Reference window.")


def _effects_figure(ok):
    """Forest plots of the paired ratios: strong / no vibration per scheme and window (left),
    sampled / averaged per scheme and vibration level (right)."""
    windows = list(pd.unique(ok["measurement"])) if "measurement" in varying(ok) else [None]
    panels = [("strong / no vibration", {
        (s + (f", {value_text('measurement', w)}" if w else "")): e
        for w in windows for s, e in vibration_effects(ok, measurement=w).items()})]
    if windows != [None]:
        panels.append(("sampled / averaged", {
            f"{s}, {level}": e for level in pd.unique(ok["vibration"])
            for s, e in window_effects(ok, level).items()}))
    n = max(len(p[1]) for p in panels)
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5, min(4.5, 1.0 + 0.19 * n)),
                             squeeze=False)
    for i, (ax, (title, effects)) in enumerate(zip(axes[0], panels)):
        est = list(effects.values())
        forest(ax, range(len(est)), est, COLORS[i],
               [verdict(e, "above") != "inconclusive" for e in est])
        ax.set_yticks(range(len(est)), list(effects), fontsize=6.5)
        ax.invert_yaxis()
        ax.set_title(title, fontsize=8)
        ax.set_xlabel("paired ratio of the final |μ error| [-]", fontsize=8)
    fig.tight_layout()
    return Figure("Effect of vibration and of the measurement window", fig,
                  "Geometric-mean paired ratio over seeds with its 95 % t interval (log scale; "
                  "wider intervals run to the edges); filled: the interval excludes 1, "
                  "hollow: inconclusive.")


def vibration_findings(campaigns):
    """The findings page of the vibration study.

    Parameters
    ----------
    campaigns : list of reports.data.CampaignData

    Returns
    -------
    Section or None
        ``kind="findings"``; None when no campaign varies the vibration.
    """
    parts = [ok for d in campaigns if len(ok := d.ok) and "vibration" in varying(ok)]
    if not parts:
        return None
    paragraphs, items = [QUESTION], []
    for ok in parts:
        windows = (list(pd.unique(ok["measurement"])) if "measurement" in varying(ok)
                   else [None])
        paragraphs += _level_sentence(ok)
        for w in windows:
            paragraphs += vibration_sentences(ok, measurement=w)
        paragraphs += _window_sentences(ok)
        items += [_accuracy_figure(ok), _effects_figure(ok), _time_figure(ok)]
    return Section("Findings: vibration", paragraphs, items[:4], kind="findings")
