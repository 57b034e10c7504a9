"""Error histories: μ error against time per configuration, with the filter's own sigma."""

from __future__ import annotations

import numpy as np
import pandas as pd

from reports import figures
from reports.document import Figure, Section
from reports.sections.transfer.common import (common_time, reference_slice, stack,
                                              value_text, varying)
from sinsalign.units import ARCMIN, MRAD
from testbed.campaigns.storage import MU_AXES

__all__ = ["envelope_figure", "history_section"]

#: Preferred schemes when a figure can show only a few.
KEY_SCHEMES = ("velocity+attitude", "velocity", "attitude", "angular-rate", "attitude-matrix",
               "position")
MAX_CURVES = 4
MAX_ENVELOPE_FIGURES = 6
#: One milliradian in arcmin (the grey line of the convergence figure).
MRAD_ARCMIN = MRAD / ARCMIN


def _primary(ok):
    """The factor whose values become curves: flexure handling or scheme, if varying."""
    vary = varying(ok)
    for f in ("flexure_handling", "scheme"):
        if f in vary:
            return f
    return vary[0] if vary else None


def _curve_values(ok, factor):
    values = list(pd.unique(ok[factor]))
    if factor == "scheme":
        values = sorted(values, key=lambda s: KEY_SCHEMES.index(s) if s in KEY_SCHEMES else 99)
    return values[:MAX_CURVES]


def envelope_figure(data, runs, primary, title):
    """μ error per axis against time: seeds, their ±3σ band and the filter's ±3σ, one curve
    per value of ``primary`` (at most :data:`MAX_CURVES`)."""
    panels = []
    values = _curve_values(runs, primary) if primary else [None]
    t = common_time(data, runs)
    for a in MU_AXES:
        curves = []
        for v in values:
            sel = runs if v is None else runs[runs[primary] == v]
            Y = stack(data, sel, f"mu_err_{a}_arcmin", t)
            S = stack(data, sel, f"sigma_mu_{a}_arcmin", t)
            curves.append(("all" if v is None else value_text(primary, v), Y, S))
        panels.append({"ylabel": f"μ{a} error [arcmin]", "curves": curves})
    return Figure(f"Mounting-misalignment error vs time: {title}",
                  figures.envelopes(t, panels),
                  "Light band: the range of the seeds; darker band: mean ± 3σ of the error "
                  "across seeds; line: the mean; dashed: the filter's own ± 3σ (mean over "
                  "seeds). The y axis is scaled to the part after the first 5 % of the record.")


def _groups(ok, primary):
    """(title, runs) per combination of the other varying factors; with too many
    combinations, the reference slice split by one two-valued factor at most."""
    others = [f for f in varying(ok) if f != primary]
    sel = ok
    if others and ok.groupby(others, dropna=False).ngroups > MAX_ENVELOPE_FIGURES:
        keep = [f for f in others if ok[f].nunique() <= 2][:1]
        sel, others = reference_slice(ok, [primary, *keep]), keep
    if not others:
        return [("reference conditions" if sel is not ok else "all runs", sel)]
    out = []
    for key, runs in sel.groupby(others, sort=False, dropna=False):
        key = key if isinstance(key, tuple) else (key,)
        out.append((", ".join(value_text(f, v) for f, v in zip(others, key)), runs))
    return out


def _norm_figure(data, ok, primary):
    """RMS |μ error| and mean sigma norm vs time, every primary value, per secondary."""
    others = [f for f in varying(ok) if f != primary]
    second = min(others, key=lambda f: ok[f].nunique()) if others else None
    base = reference_slice(ok, [primary, second])
    panels = []
    for sv, runs in (base.groupby(second, sort=False, dropna=False) if second else [(None, base)]):
        curves = []
        for v in (pd.unique(runs[primary]) if primary else [None]):
            sel = runs if v is None else runs[runs[primary] == v]
            t = common_time(data, sel)
            E2 = sum(stack(data, sel, f"mu_err_{a}_arcmin", t) ** 2 for a in MU_AXES)
            S2 = sum(stack(data, sel, f"sigma_mu_{a}_arcmin", t) ** 2 for a in MU_AXES)
            curves.append(("all" if v is None else value_text(primary, v), t,
                           np.sqrt(E2.mean(axis=0)), np.sqrt(S2).mean(axis=0)))
        panels.append({"title": value_text(second, sv) if second else "all runs",
                       "ylabel": "|μ error| [arcmin]", "curves": curves,
                       "lines": {"1 mrad": MRAD_ARCMIN, "1 arcmin": 1.0}})
    return Figure("Convergence of every configuration", figures.log_norms(panels),
                  "RMS over seeds of the mounting misalignment's |μ error| (solid) and mean "
                  "filter |σ| (dashed), log scale; grey lines: 1 mrad and 1 arcmin. Other "
                  "factors at their reference values.")


def history_section(data, ok):
    """Error histories: one envelope figure per group of runs and the convergence figure,
    with a paragraph saying what they show; None when there are no runs to draw."""
    if not len(ok):
        return None
    primary = _primary(ok)
    groups = _groups(ok, primary)
    items = [envelope_figure(data, runs, primary, title) for title, runs in groups]
    items.append(_norm_figure(data, ok, primary))
    curves = (f"one curve per {primary.replace('_', ' ')} (at most {MAX_CURVES})" if primary
              else "all runs together")
    text = (f"The μ error of {sum(len(r) for _, r in groups)} runs against time over the "
            f"{ok['duration_s'].max():g} s record, per axis, in {len(groups)} figure"
            f"{'s' if len(groups) > 1 else ''} ({', '.join(t for t, _ in groups)}), {curves}, "
            "with the filter's own ± 3σ; then the RMS over seeds of |μ error| of every "
            "configuration against the fixed accuracies 1′ and 1 mrad.")
    return Section("Error histories", [text], items)
