"""The static study's findings page (course notes 7.2): the question, the answer with its
95 % confidence intervals, and the figures that show it.

Every number is computed from the stored runs (:mod:`reports.stats`): RMS over seeds with
chi-square intervals, medians of times with order-statistic intervals, ratios between
methods paired by ``seed_index`` (the same seed draws the same instrument and noise for
every method). The answer is given for the navigation grade; the tactical grade gets one
sentence, since its east gyro bias leaves no heading to find.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from reports import figures
from reports.document import Figure, Section
from reports.sections.static.common import TO_UNIT, require_metrics, select
from reports.stats import NEAR, Estimate, mean_ci, median_ci, paired, ratio_ci, rms_ci, verdict
from reports.tables import rms
from testbed.campaigns.kinds.static import LIMIT_MULTIPLE
from testbed.campaigns.storage import PHI_AXES

QUESTION = (
    "Question (course notes 7.2): on a static base, how close do the coarse "
    "(inertial-frame, i0), parameter-identification (PI) and Kalman-filter alignments come to "
    "the physical limit that the instrument's biases set -- level φE = −∇N/g, φN = ∇E/g, "
    "heading φU = −εE/(Ωie cos L) (+ tan L ∇E/g) --, how long does the Kalman filter take to "
    "reach and stay within fixed accuracies, what do a two-position alignment and "
    "forward-backward reprocessing add, and which states does the static velocity "
    "measurement leave unobservable?")

#: "Reaches the limit": the RMS deviation from the limit is at most this share of the
#: limit's own RMS, so that the error's RMS, sqrt(limit^2 + deviation^2), stays within the
#: equivalence margin NEAR of the floor.
REACH = float(np.sqrt(NEAR**2 - 1.0))
#: Symbols of the shown units (level arcsec, heading arcmin).
SYMBOL = {"E": "″", "N": "″", "U": "′"}
#: The methods of the findings figure: (name, configuration of :func:`select`).
METHODS = (("coarse", {"method": "coarse"}), ("PI", {"method": "pi"}),
           ("Kalman", {"method": "kf"}), ("Kalman, 3 passes", {"method": "kf", "passes": 3}),
           ("two-position", {"method": "kf", "two_position": True}),
           ("two-position, 3 passes", {"method": "kf", "two_position": True, "passes": 3}))
#: Accuracies of the time-to-accuracy metrics: (column tag, text).
ACCURACIES = (("1arcmin", "1′"), ("1mrad", "1 mrad"),
              ("2limit", f"{LIMIT_MULTIPLE:g}× the run's own limit"))
REACH_WORDS = {"supported": "reaches the limit", "refuted": "does not reach the limit",
               "inconclusive": "inconclusive whether it reaches the limit"}


def scaled(est, k):
    """``est / k``: a change of unit, the interval scales with it."""
    return Estimate(est.value / k, est.lo / k, est.hi / k, est.n)


def rms_ratio(a, b):
    """Ratio of the RMS over seeds of ``a`` to that of ``b`` with a conservative interval.

    The bounds divide the bounds of the two chi-square intervals (:func:`rms_ci`) crosswise,
    so the interval misses the true ratio only when one of the two intervals misses its RMS:
    coverage at least 1 - 2 (1 - LEVEL) / 2 = LEVEL, whether or not ``a`` and ``b`` are
    independent. Unlike a ratio of per-seed values it does not blow up on a seed whose ``b``
    happens to be near zero (a physical limit near zero).

    Parameters
    ----------
    a, b : array_like, shape (n,)
        Zero-mean errors over seeds (NaN entries dropped), one unit.

    Returns
    -------
    Estimate
    """
    ra, rb = rms_ci(a), rms_ci(b)
    if not (ra.n and rb.n and rb.lo > 0):
        return Estimate(np.nan, np.nan, np.nan, 0)
    return Estimate(ra.value / rb.value, ra.lo / rb.hi, ra.hi / rb.lo, min(ra.n, rb.n))


def reach_verdict(dev, limit):
    """Whether a method reaches the physical limit on one axis.

    Parameters
    ----------
    dev, limit : array_like, shape (n,)
        Per seed, the final error minus the physical limit, and the limit [one unit].

    Returns
    -------
    (Estimate, Estimate, str)
        The RMS deviation, the ratio of its RMS to the limit's (:func:`rms_ratio`), and the
        verdict on "the ratio is at most :data:`REACH`" (supported / refuted / inconclusive).
    """
    ratio = rms_ratio(dev, limit)
    return rms_ci(dev), ratio, verdict(scaled(ratio, REACH), "below")


def _runs(ok, grade="navigation"):
    """name -> runs (seed order) of each method of :data:`METHODS` the campaign ran."""
    out = {name: select(ok, grade=grade, **kw) for name, kw in METHODS}
    return {k: v for k, v in out.items() if v is not None}


def _pair(a_rows, b_rows, column):
    """``column`` of two configurations, paired by seed."""
    both = pd.concat([a_rows.assign(side="a"), b_rows.assign(side="b")])
    return paired(both, "side", "a", "b", column)


def compare(a_rows, b_rows, column):
    """Paired ratio of the absolute values of ``column``: ``a`` over ``b``."""
    a, b = _pair(a_rows, b_rows, column)
    return ratio_ci(np.abs(a), np.abs(b))


def _show(est, axis, digits=2):
    return scaled(est, 1.0 / TO_UNIT[axis]).text(SYMBOL[axis], digits)


def _ratio(est):
    return est.text(digits=2)


def _limit_paragraph(runs, size):
    """Each method's RMS deviation from the limit over the limit's RMS, per axis."""
    ref = runs["Kalman"]
    parts = []
    for a in PHI_AXES:
        methods = []
        for name in ("Kalman", "PI", "coarse"):
            if name in runs:
                _, ratio, word = reach_verdict(runs[name][f"dev_{a}_arcmin"],
                                               runs[name][f"limit_{a}_arcmin"])
                methods.append(f"{name} {_ratio(ratio)}, {word}")
        parts.append(f"φ{a} (limit {_show(rms_ci(ref[f'limit_{a}_arcmin']), a)} RMS): "
                     + "; ".join(methods))
    return (f"{size}. The claim 'the method reaches the physical limit' -- its RMS deviation "
            f"from the limit is at most {REACH:.2f} times the limit's RMS, so that its error "
            f"stays within {NEAR:g}× the floor -- judged on that ratio (95 % CI) per axis: "
            + ". ".join(parts) + ".")


def _z2_text(err, sigma):
    """Mean normalised squared error (1 for an honest σ) with its interval and a word."""
    est = mean_ci((np.asarray(err, dtype=float) / np.asarray(sigma, dtype=float)) ** 2)
    word = ("cannot be told from an honest σ" if est.contains(1.0) else
            "σ too small" if est.lo > 1.0 else "σ too large")
    return f"{est.text(digits=2)}, {word}"


def _sigma_paragraph(runs):
    """Whether the methods' σ cover their errors: the Kalman filter's σ of the deviation
    from the limit per axis, the two-position σ of the error, PI's fit covariance."""
    kf = runs["Kalman"]
    axes = "; ".join(f"φ{a} {_z2_text(kf[f'dev_{a}_arcmin'], kf[f'dev_sigma_{a}_arcmin'])}"
                     for a in PHI_AXES)
    out = ("Mean over seeds of (error / σ)², 1 for an honest σ: the Kalman filter's deviation "
           f"from the limit, {axes} (the limit holds the constant biases, not their "
           "instability)")
    if "two-position" in runs:
        two = runs["two-position"]
        out += ("; two-position heading error "
                f"{_z2_text(two['phi_U_arcmin'], two['sigma_U_arcmin'])}")
    if "PI" in runs:
        pi = runs["PI"]
        out += (f". PI's σ, its least-squares fit covariance, ignores the bias floor: "
                f"{rms(pi['sigma_U_arcmin']):.2g}′ RMS against a heading error of "
                f"{rms(pi['phi_U_arcmin']):.2g}′ RMS")
    return out + "."


def _claim(text, est, claim):
    """"<claim> R (95 % CI ...), <verdict>", noting an equivalence the verdict hides."""
    out = f"{text} {_ratio(est)}, {verdict(est, claim)}"
    if claim != "near" and verdict(est, claim) != "supported" and verdict(est, "near") == \
            "supported":
        out += f" (the same within {NEAR:g}×)"
    return out


def _comparison_paragraph(ok, runs):
    kf = runs["Kalman"]
    claims = []
    for name in ("PI", "coarse"):
        if name in runs:
            claims.append(_claim(f"Kalman more accurate than {name}:",
                                 compare(kf, runs[name], "phi_U_arcmin"), "below"))
    if "Kalman, 3 passes" in runs:
        claims.append(_claim("3 forward-backward passes more accurate than 1:",
                             compare(runs["Kalman, 3 passes"], kf, "phi_U_arcmin"), "below"))
    if "two-position" in runs:
        two = runs["two-position"]
        claims.append(_claim("two-position more accurate than single-position:",
                             compare(two, kf, "phi_U_arcmin"), "below"))
        a, limit = _pair(two, kf, "phi_U_arcmin")[0], _pair(two, kf, "limit_U_arcmin")[1]
        claims.append(_claim("two-position below the static floor (RMS error over the same "
                             "instruments' limit RMS):", rms_ratio(a, limit), "below"))
    sway = select(ok, "kf", sway=True)
    if sway is not None:
        claims.append(_claim(f"sway leaves the Kalman filter as accurate (within {NEAR:g}×):",
                             compare(sway, kf, "phi_U_arcmin"), "near"))
    if not claims:
        return None
    return ("Heading error |φU|, paired by seed (geometric-mean ratio, 95 % CI, verdict): "
            + "; ".join(claims) + ".")


def level_times(rows, tag):
    """Per seed, the time [s] both level axes are within an accuracy (the later one)."""
    # NaN (not within the record) on either axis propagates.
    return rows[[f"t_{tag}_E_s", f"t_{tag}_N_s"]].to_numpy(dtype=float).max(axis=1)


def _time_text(times):
    t = np.asarray(times, dtype=float)
    return f"{median_ci(t).text('s', 3)} ({int(np.isfinite(t).sum())}/{len(t)} within)"


def _times_paragraph(runs):
    kf = runs["Kalman"]
    record = float(kf["duration_s"].max())
    parts = [f"{text}: level {_time_text(level_times(kf, tag))}, heading "
             f"{_time_text(kf[f't_{tag}_U_s'])}" for tag, text in ACCURACIES]
    out = ("Time until the Kalman filter's error (first pass) reaches and stays within a fixed "
           "accuracy, median over seeds (95 % CI; a seed that never gets there is not within "
           f"the record of {record:g} s and ranks last; a seed whose limit is near zero cannot "
           f"get within {LIMIT_MULTIPLE:g}× it) -- " + "; ".join(parts) + ".")
    two = runs.get("two-position")
    if two is not None:
        est = ratio_ci(*_pair(two, kf, "t_1mrad_U_s"), censor=record)
        out += (f" Two-position heading within 1 mrad: {_time_text(two['t_1mrad_U_s'])}; "
                + _claim("sooner than single-position (censored at the record length):",
                         est, "below") + ".")
    return out


def _tactical_sentence(ok):
    runs = _runs(ok, "tactical")
    if "Kalman" not in runs:
        return None
    kf = runs["Kalman"]
    lev = [reach_verdict(kf[f"dev_{a}_arcmin"], kf[f"limit_{a}_arcmin"]) for a in "EN"]
    return (f"Tactical grade ({len(kf)} seeds): the east gyro bias sets a heading limit of "
            f"{rms(kf['limit_U_arcmin']) / 60:.2g} deg RMS, far outside the small-angle error "
            f"model -- no heading can be self-aligned (Kalman heading error "
            f"{rms(kf['phi_U_arcmin']) / 60:.2g} deg RMS); the Kalman filter reaching the level "
            f"limit: φE {_ratio(lev[0][1])}, {lev[0][2]}; φN {_ratio(lev[1][1])}, {lev[1][2]}.")


def _observability_sentence(obs):
    ok = obs.ok
    if not len(ok):
        return None
    parts = []
    for _, row in ok.iterrows():
        states = obs.table(row["run_id"], "states")
        hidden = list(states.loc[~states["observable"], "state"])
        parts.append(f"{row['case']}: rank {row['rank']} of {row['n_states']}"
                     + (f", unobservable {', '.join(hidden)}" if hidden else ", all observable")
                     + f", heading σ0/σend {row['eta_phi_U']:.3g}")
    return ("Observability of the real filter's model (deterministic, "
            f"{ok['duration_s'].iloc[0]:g} s): " + "; ".join(parts) + ".")


# --- the figures --------------------------------------------------------------------

def _rms_values(x, k):
    est = rms_ci(x)
    return [est.value * k, est.lo * k, est.hi * k] if est.n else [np.nan] * 3


def limit_figure(runs):
    """Final error, deviation from the limit and σ per axis and method (RMS over seeds)."""
    names = list(runs)
    ref = runs["Kalman"]
    panels = []
    for a in PHI_AXES:
        k = TO_UNIT[a]
        single = [not r["two_position"].iloc[0] for r in runs.values()]
        series = [
            ("error", "s", [_rms_values(r[f"phi_{a}_arcmin"], k) for r in runs.values()]),
            ("error − limit", "o", [_rms_values(r[f"dev_{a}_arcmin"], k) if s else [np.nan] * 3
                                    for r, s in zip(runs.values(), single)]),
            ("filter σ", "_", [[rms(r[f"sigma_{a}_arcmin"]) * k] * 3 for r in runs.values()]),
            ("filter σ of error − limit", "x",
             [[rms(r[f"dev_sigma_{a}_arcmin"]) * k] * 3 for r in runs.values()]),
        ]
        panels.append({"ylabel": f"φ{a} RMS over seeds [{SYMBOL[a]}]", "series": series,
                       "lines": [("physical limit (RMS)", rms(ref[f"limit_{a}_arcmin"]) * k)]})
    fig = figures.intervals(names, panels)
    return Figure(f"Final error against the physical limit, navigation grade, {len(ref)} seeds",
                  fig,
                  "RMS over seeds with 95 % chi-square intervals of the final attitude error "
                  "against the truth and of its deviation from the seed's physical limit "
                  "(single position only: a two-position record has no static floor); "
                  "the methods' own σ (RMS over seeds; the Kalman filter's σ of the deviation "
                  "too); dashed: the physical limit's RMS over the same instruments. Level in "
                  "arcsec, heading in arcmin.")


def times_figure(ok, runs):
    """Share of seeds within 1', 1 mrad and 2x their limit against time."""
    kf = runs["Kalman"]
    sets = [("heading, static", kf, "U")]
    if "two-position" in runs:
        sets.append(("heading, two-position", runs["two-position"], "U"))
    sway = select(ok, "kf", sway=True)
    if sway is not None:
        sets.append(("heading, sway", sway, "U"))
    panels = []
    for tag, text in ACCURACIES:
        curves = [("level, static", level_times(kf, tag))]
        curves += [(name, rows[f"t_{tag}_{a}_s"]) for name, rows, a in sets
                   if not (tag == "2limit" and rows["two_position"].iloc[0])]
        panels.append({"title": f"within {text}", "curves": curves})
    fig = figures.reached_share(panels, float(kf["duration_s"].max()))
    return Figure("Kalman filter: time to reach and stay within a fixed accuracy", fig,
                  "Share of seeds whose error (first forward pass) has reached the accuracy and "
                  "stays within it to the end of the record; a curve ending below 1 counts the "
                  "seeds not within the record. Level: the later of φE and φN. "
                  f"{LIMIT_MULTIPLE:g}× the limit: |φ| ≤ {LIMIT_MULTIPLE:g} |limit| of the seed's "
                  "own instrument (none for two-position).")


def observability_figure(obs):
    """SVD and covariance degrees of observability, static vs two-position."""
    ok = obs.ok
    states = {r["case"]: obs.table(r["run_id"], "states") for _, r in ok.iterrows()}
    names = list(next(iter(states.values()))["state"])
    # The analysis's own rank threshold decides what is unobservable (numerical zeros).
    svd = {c: s["sv_degree"].where(s["observable"]) for c, s in states.items()}
    fig = figures.degree_bars(
        names,
        [{"ylabel": "SVD degree [-]", "series": svd},
         {"ylabel": "σ0 / σend [-]", "series": {c: s["eta_cov"] for c, s in states.items()}}])
    return Figure("Degrees of observability of the real filter's model", fig,
                  "Top: normalised singular value of the total observability matrix (x: "
                  "below the rank threshold, unobservable); bottom: prior over final σ of the covariance run (1: the "
                  "measurements taught the filter nothing about the state).")


def static_findings(campaigns):
    """The findings page of the ``static`` study, or None without navigation-grade Kalman runs.

    Parameters
    ----------
    campaigns : list of CampaignData
        The study's campaigns: one of run kind ``static`` (coarse, PI, Kalman, two-position,
        passes, sway), optionally one of kind ``observability``.
    """
    static = next((c for c in campaigns if c.kind == "static" and len(c.ok)), None)
    obs = next((c for c in campaigns if c.kind == "observability" and len(c.ok)), None)
    if static is None:
        return None
    ok = require_metrics(static)
    runs = _runs(ok)
    if "Kalman" not in runs:
        return None
    kf = runs["Kalman"]
    size = f"Navigation grade, {len(kf)} seeds, {kf['duration_s'].max():g} s records"
    paragraphs = [QUESTION, _limit_paragraph(runs, size), _sigma_paragraph(runs),
                  _comparison_paragraph(ok, runs), _times_paragraph(runs),
                  _tactical_sentence(ok), _observability_sentence(obs) if obs else None]
    items = [limit_figure(runs), times_figure(ok, runs)]
    if obs is not None:
        items.append(observability_figure(obs))
    return Section("Findings: static-base alignment", [p for p in paragraphs if p], items,
                   kind="findings")
