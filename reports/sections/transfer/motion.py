"""The motion study (course notes 7.4.3): which manoeuvre makes μ observable, and how fast.

The study sweeps the manoeuvre's parameters -- wing-rock amplitude and frequency, S-turn bank
and half period -- with one scheme, flies level flight and taxi as references, and the key
schemes on the reference flights (:func:`testbed.campaigns.studies.motion_campaigns`). This
module finds those sweeps in a campaign's index, whatever its size, and turns them into the
study's findings: accuracy (RMS over seeds of the final |μ error| [arcmin], chi-square 95 %
interval) and time to 1′ (median over seeds, order-statistic interval; "not within the
record" stays infinite) per flown configuration, and paired-by-seed verdicts on the claims
(:mod:`reports.stats`). The figures are drawn by :mod:`.motion_figures`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import pandas as pd

from reports.document import Section
from reports.stats import median_ci, paired, ratio_ci, rms_ci, verdict
from testbed.campaigns.kinds.transfer import MANOEUVRE_OVERRIDES
from testbed.campaigns.storage import MU_AXES

__all__ = ["SWEEPS", "Sweep", "fixed_text", "resolve", "sweeps", "reference_flights",
           "flight_stats", "motion_claims", "observability", "motion_findings",
           "motion_sentences"]

#: The accuracy and speed metrics of the findings (index columns).
ERR, TIME = "mu_err_norm_arcmin", "t_1arcmin_err_s"
#: The manoeuvre parameters (index columns), in display order.
PARAMS = tuple(name for _, _, fields in MANOEUVRE_OVERRIDES.values() for name, _ in fields)


@dataclass(frozen=True)
class Sweep:
    """A manoeuvre parameter the study sweeps, and the notes' claim about it.

    Attributes
    ----------
    param : str
        Index column (a :class:`~testbed.campaigns.kinds.TransferParams` field).
    manoeuvre : str
        The manoeuvre it belongs to.
    label, unit : str
        Axis label and unit.
    name : str
        Short name ("amplitude").
    more : str
        The claim's subject ("a larger rock amplitude"): its value is the largest swept
        (``larger``) or the smallest.
    larger : bool
    """

    param: str
    manoeuvre: str
    label: str
    unit: str
    name: str
    more: str
    larger: bool = True

    def ends(self, values):
        """(claimed better, other) end of the swept values."""
        lo, hi = min(values), max(values)
        return (hi, lo) if self.larger else (lo, hi)

    @property
    def others(self):
        """The manoeuvre's other parameters (held fixed along the sweep)."""
        return [name for name, _ in MANOEUVRE_OVERRIDES[self.manoeuvre][2] if name != self.param]


SWEEPS = (
    Sweep("wing_rock_deg", "wing-rock", "wing-rock amplitude", "deg", "amplitude",
          "a larger rock amplitude"),
    Sweep("wing_rock_hz", "wing-rock", "wing-rock frequency", "Hz", "frequency",
          "a faster rock"),
    Sweep("s_turn_bank_deg", "s-turn", "S-turn bank", "deg", "bank", "a steeper bank"),
    Sweep("s_turn_half_period_s", "s-turn", "S-turn half period", "s", "half period",
          "more frequent reversals (a shorter half period)", larger=False),
)


def fixed_text(sw, g):
    """The parameters a sweep holds, as text: ``frequency 0.2 Hz``."""
    by = {s.param: s for s in SWEEPS}
    return ", ".join(f"{by[p].name} {g[p].iloc[0]:g} {by[p].unit}" for p in sw.others)
#: Reference flights in display order (others follow).
ORDER = ("level", "taxi", "wing-rock", "s-turn")


@lru_cache(maxsize=None)
def _builtin(scenario):
    """(manoeuvre, {parameter: the built-in's own value}) of a built-in scenario."""
    from aircraft_scenarios import load_scenario

    spec = load_scenario(scenario)
    own = {}
    for manoeuvre, (table, _, fields) in MANOEUVRE_OVERRIDES.items():
        if spec.manoeuvre == manoeuvre:
            own.update({name: getattr(getattr(spec, table), key) for name, key in fields})
    return spec.manoeuvre, own


def _flight_label(manoeuvre, row):
    if manoeuvre == "wing-rock":
        return f"wing rock {row['wing_rock_deg']:g}° at {row['wing_rock_hz']:g} Hz"
    if manoeuvre == "s-turn":
        return f"S-turns ±{row['s_turn_bank_deg']:g}° every {row['s_turn_half_period_s']:g} s"
    return {"level": "level flight"}.get(manoeuvre, manoeuvre)


def resolve(ok):
    """The index rows with the manoeuvre parameters as flown.

    Returns
    -------
    DataFrame
        ``ok`` with every column of :data:`PARAMS` (None filled by the scenario's own
        value, NaN where the manoeuvre has no such parameter), ``manoeuvre`` and ``flight``
        (a label of the flight: its scenario's manoeuvre and parameters; runs with the same
        ``flight`` fly the same JSBSim flight).
    """
    out = ok.copy()
    for name in PARAMS:
        out[name] = pd.to_numeric(out[name], errors="coerce") if name in out else np.nan
    man = out["scenario"].map(lambda s: _builtin(s)[0])
    for name in PARAMS:
        own = out["scenario"].map(lambda s: _builtin(s)[1].get(name, np.nan))
        out[name] = out[name].fillna(own)
    labels = [_flight_label(m, r) for m, (_, r) in zip(man, out.iterrows())]
    scen = out["scenario"].to_numpy()
    # the same manoeuvre on two aircraft: name the scenario too
    clash = pd.Series(scen).groupby(pd.Series(labels)).transform("nunique").to_numpy() > 1
    out["manoeuvre"] = man.to_numpy()
    out["flight"] = [f"{s}: {lab}" if c else lab for s, lab, c in zip(scen, labels, clash)]
    return out


def _sweep_scheme(ok):
    """The scheme that flies the most distinct flights (the sweeps' scheme)."""
    return ok.groupby("scheme", sort=False)["flight"].nunique().idxmax()


def sweeps(ok):
    """The parameter sweeps in ``ok`` (:func:`resolve` d rows).

    Returns
    -------
    list of (Sweep, DataFrame)
        Per :data:`SWEEPS` entry with at least two values: the rows of the sweep's scheme
        on the scenario and value of the manoeuvre's other parameter with the most values
        of the swept one.
    """
    scheme = _sweep_scheme(ok)
    out = []
    for sw in SWEEPS:
        rows = ok[(ok["manoeuvre"] == sw.manoeuvre) & (ok["scheme"] == scheme)]
        best = None
        for _, g in rows.groupby(["scenario", *sw.others], sort=False):
            if g[sw.param].nunique() >= 2 and (best is None or
                                                g[sw.param].nunique() > best[sw.param].nunique()):
                best = g
        if best is not None:
            out.append((sw, best.sort_values(sw.param, kind="stable")))
    return out


def reference_flights(ok):
    """The flights the key schemes fly (more than one scheme), level and taxi first."""
    n = ok.groupby("flight", sort=False)["scheme"].nunique()
    flights = list(n[n > 1].index)
    rank = {f: (ORDER.index(m) if m in ORDER else len(ORDER))
            for f, m in ok.groupby("flight", sort=False)["manoeuvre"].first().items()}
    return sorted(flights, key=lambda f: rank[f])


def flight_stats(rows, by):
    """Accuracy and time to 1′ per value of ``by``.

    Returns
    -------
    DataFrame
        Indexed by the values of ``by`` (in order of appearance): ``err`` and
        ``err_{x,y,z}`` (:func:`~reports.stats.rms_ci` of the final |μ error| and per-axis
        errors [arcmin]) and ``t1`` (:func:`~reports.stats.median_ci` of the time to 1′ on
        every axis [s]).
    """
    table = {}
    for key, g in rows.groupby(by, sort=False):
        table[key] = {"err": rms_ci(g[ERR]),
                      **{f"err_{a}": rms_ci(g[f"mu_err_{a}_arcmin"]) for a in MU_AXES},
                      "t1": median_ci(g[TIME])}
    return pd.DataFrame.from_dict(table, orient="index")


#: The claims' metrics: index column, verb, whether "not within the record" is censored at
#: the record length.
METRICS = {ERR: ("more accurately", False), TIME: ("faster", True)}


def _claim(frame, factor, a, b, subject, metrics=tuple(METRICS)):
    """Verdicts on "a aligns more accurately / faster than b", paired by seed."""
    out = []
    for metric in metrics:
        what, censored = METRICS[metric]
        censor = float(frame["duration_s"].max()) if censored else None
        est = ratio_ci(*paired(frame, factor, a, b, metric), censor=censor)
        out.append({"subject": subject, "claim": f"aligns {what}", "metric": metric, "a": a,
                    "b": b, "ratio": est, "verdict": verdict(est, "below")})
    return out


def _level_claims(ok, flights):
    """Per scheme, each reference flight against level flight (accuracy)."""
    level = next((f for f in flights if f.endswith("level flight")), None)
    rows = []
    for scheme, g in ok[ok["flight"].isin(flights)].groupby("scheme", sort=False):
        for f in pd.unique(g["flight"]):
            if level is not None and f != level and level in set(g["flight"]):
                rows += _claim(g, "flight", f, level, scheme, (ERR,))
    return rows


def motion_claims(ok):
    """The notes' claims on the swept parameters and the reference flights, judged.

    Parameters
    ----------
    ok : DataFrame
        :func:`resolve` d index rows.

    Returns
    -------
    DataFrame
        One row per claim and metric: ``subject`` (a sweep's :attr:`Sweep.more`, or the
        scheme of a reference flight), ``claim`` ("aligns more accurately" / "aligns
        faster"), ``metric`` (index column), ``a`` and ``b`` (the compared parameter values
        or flights), ``ratio`` (:class:`~reports.stats.Estimate` of the paired ratio a / b of
        the metric; times censored at the record length) and ``verdict``. Per sweep: its
        claimed better end against the other end, accuracy and time to 1′; per key scheme:
        each reference flight against level flight, accuracy.
    """
    rows = []
    for sw, g in sweeps(ok):
        a, b = sw.ends(g[sw.param].unique())
        rows += _claim(g, sw.param, a, b, sw.more)
    rows += _level_claims(ok, reference_flights(ok))
    return pd.DataFrame(rows, columns=["subject", "claim", "metric", "a", "b", "ratio",
                                       "verdict"])


def observability(ok, flights):
    """Final filter σ of each μ axis as a share of the prior, per scheme and flight.

    Returns
    -------
    DataFrame
        ``scheme``, ``flight``, ``axis``, ``pct`` (mean over seeds of the final σ over the
        prior σ [%]: about 100 where the motion leaves the axis unobserved). The σ is the
        filter's, set by the flight and the filter model; it differs between seeds only
        through the drawn instruments.
    """
    out = []
    for f in flights:
        for scheme, g in ok[ok["flight"] == f].groupby("scheme", sort=False):
            for a in MU_AXES:
                out.append({"scheme": scheme, "flight": f, "axis": a, "pct": float(
                    100 * np.mean(g[f"sigma_mu_{a}_arcmin"] / g["sigma_mu0_arcmin"]))})
    return pd.DataFrame(out, columns=["scheme", "flight", "axis", "pct"])


#: An axis whose final σ stays above this share of the prior [%] is "not observed".
UNOBSERVED_PCT = 10.0


def pct_text(value):
    """A share in % with two digits, ``100`` rather than ``1e+02``."""
    return f"{value:.2g}" if value < 10 else f"{value:.0f}"


def _ratio_text(est):
    """``0.33 (95 % CI 0.13 to 0.8)`` with two digits."""
    return est.text(digits=2)


def _observability_paragraph(obs):
    parts = []
    for f, g in obs.groupby("flight", sort=False):
        left = [f"{scheme} μ" + "".join(h["axis"]) + f" ({pct_text(h['pct'].max())} %)"
                for scheme, h in g[g["pct"] > UNOBSERVED_PCT].groupby("scheme", sort=False)]
        parts.append(f"{f}: " + (", ".join(left) if left else "none"))
    return (f"Which motion observes which axis (the filter's final σ above {UNOBSERVED_PCT:g} "
            "% of the prior σ: not observed within the record; the largest share in "
            "brackets): " + "; ".join(parts) + ".")


def _reference_paragraph(ok, scheme, flights, claims):
    stats = flight_stats(ok[ok["scheme"] == scheme], "flight")
    cells = [f"{f} {stats.loc[f, 'err'].text('′', 2)}" for f in flights if f in stats.index]
    text = f"RMS final |μ error| with {scheme}: " + "; ".join(cells) + "."
    level = claims[claims["metric"].eq(ERR) & claims["b"].eq(next(
        (f for f in flights if f.endswith("level flight")), None))]
    if len(level):
        text += (" “More accurate than level flight”, per scheme (paired |μ error| ratio "
                 "flight / level): " + "; ".join(
                     f"{scheme}: " + ", ".join(f"{r['a']} {r['verdict']}, "
                                               f"{_ratio_text(r['ratio'])}"
                                               for _, r in g.iterrows())
                     for scheme, g in level.groupby("subject", sort=False)) + ".")
    return text


def _sweep_paragraph(sw, g, claims):
    stats = flight_stats(g, sw.param)
    first, last = stats.index[0], stats.index[-1]
    fast = stats["t1"].map(lambda e: e.value)
    quickest = fast.idxmin()
    speed = (f"shortest median time to 1′ {stats.loc[quickest, 't1'].text('s', 2)} at "
             f"{quickest:g} {sw.unit}" if np.isfinite(fast[quickest])
             else "the median seed gets within 1′ at no value")
    mine = claims[claims["subject"] == sw.more]
    verdicts = "; ".join(f"{r['claim']}: {r['verdict']}, ratio {_ratio_text(r['ratio'])}"
                         for _, r in mine.iterrows())
    a, b = sw.ends(g[sw.param].unique())
    return (f"{sw.label.capitalize()} ({fixed_text(sw, g)}): RMS |μ error| "
            f"{stats.loc[first, 'err'].text('′', 2)} at {first:g} {sw.unit}, "
            f"{stats.loc[last, 'err'].text('′', 2)} at {last:g} {sw.unit}; {speed}. "
            f"“{sw.more.capitalize()}” ({a:g} vs {b:g} {sw.unit}) {verdicts}.")


def motion_findings(campaigns):
    """The motion study's findings page.

    Parameters
    ----------
    campaigns : list of CampaignData
        The study's campaigns; the first ``transfer`` campaign that flies more than one
        scenario is used (seeds pair only within a campaign).

    Returns
    -------
    Section or None
        ``kind="findings"``: the question, the answer with 95 % intervals and verdicts, and
        the figures (:mod:`.motion_figures`); None when no campaign varies the motion.
    """
    from reports.sections.transfer import motion_figures as figs

    ok = next((resolve(d.ok) for d in campaigns
               if len(d.ok) and "scenario" in d.ok and d.ok["scenario"].nunique() > 1), None)
    if ok is None:
        return None
    scheme, flights, found = _sweep_scheme(ok), reference_flights(ok), sweeps(ok)
    claims, obs = motion_claims(ok), observability(ok, flights)
    seeds = int(ok.groupby(["flight", "scheme"])["seed_index"].nunique().min())
    paragraphs = [
        "Question (course notes 7.4.3): which motion makes the mounting misalignment μ "
        "observable, and how fast does transfer alignment get within 1′ under it?",
        f"Answer, from {seeds} seeds per configuration on {ok['duration_s'].max():g} s "
        "records (RMS over seeds of the final error; median over seeds of the time after "
        "which every axis stays within 1′ of the true μ; 95 % intervals; claims judged on "
        "ratios paired by seed, which share instruments and noise: supported or refuted only "
        f"when the whole interval says so). The sweeps fly {scheme}.",
        _observability_paragraph(obs) if len(obs) else "",
        _reference_paragraph(ok, scheme, flights, claims),
        *[_sweep_paragraph(sw, g, claims) for sw, g in found],
    ]
    items = [fig for fig in (figs.accuracy_figure(ok, found, scheme),
                             figs.time_figure(ok, found, scheme),
                             figs.reference_figure(ok, flights),
                             figs.observability_figure(obs)) if fig is not None]
    return Section("Findings: motion", [p for p in paragraphs if p], items, kind="findings")


def motion_sentences(ok):
    """Per scheme, its most and least accurate reference flight (RMS final |μ error|)."""
    if "scenario" not in ok or ok["scenario"].nunique() < 2:
        return []
    ok = resolve(ok)
    flights = reference_flights(ok) or list(pd.unique(ok["flight"]))
    out = []
    for scheme, g in ok[ok["flight"].isin(flights)].groupby("scheme", sort=False):
        err = {f: h[ERR] for f, h in g.groupby("flight", sort=False)}
        err = {f: rms_ci(e).value for f, e in err.items()}
        best, worst = min(err, key=err.get), max(err, key=err.get)
        out.append(f"{scheme}: best on {best} ({err[best]:.3g} arcmin RMS |μ error|), worst "
                   f"on {worst} ({err[worst]:.3g} arcmin).")
    return out
