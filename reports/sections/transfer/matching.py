"""The matching study (course notes 7.4.2): which scheme aligns accurately and fast, and the
notes' claims judged on it as paired comparisons.

Accuracy is the final |μ error| (RMS over seeds with its chi-square interval); speed the time
after which every μ axis's error stays within 1′ (:data:`~.common.TIME_METRICS`; median over
seeds with its order-statistic interval, "not within the record" when the median seed never
gets there). Configurations of a campaign with the same ``seed_index`` share instruments and
noise, so each claim is a per-seed ratio (:func:`reports.stats.ratio_ci`) judged by
:func:`reports.stats.verdict`. Each campaign is one platform (the 737's wing, the fighter's
pylon), named in its sentences and tables.
"""

from __future__ import annotations

from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from reports.document import Figure, Section, Table
from reports.figures import COLORS
from reports.sections.transfer.common import (TIME_METRICS, by_seed, forest, geomean_others,
                                              grouped_ci, list_text, log_y, record_length,
                                              reference, reference_slice, run_info, time_axis,
                                              value_text, varying)
from reports.sections.transfer.setup import lever_arm
from reports.sections.transfer.vibration import vibration_effects, vibration_sentences
from reports.stats import NEAR, median_ci, ratio_ci, rms_ci, verdict

__all__ = ["QUESTION", "Claim", "CLAIMS", "MIN_CLAIM_SCHEMES", "claim_verdicts",
           "claims_section", "matching_findings", "platform_text", "scheme_sentences"]

QUESTION = ("Question (course notes 7.4.2): which matching scheme aligns the slave INS most "
            "accurately and fastest, and how does wing vibration change that? The notes claim: "
            "angular-rate matching is fast but hurt by vibration; velocity matching accurate "
            "but slow; position matching the slowest and least accurate; attitude matching "
            "fast with medium accuracy; attitude-matrix matching accurate but sensitive to "
            "vibration; velocity+attitude matching the best overall.")
#: Ranks among fewer schemes say nothing about the notes' claims.
MIN_CLAIM_SCHEMES = 3
#: The accuracy whose time the speed claims and the findings use.
ACCURACY = "1′"
ERROR, TIME = "mu_err_norm_arcmin", TIME_METRICS[ACCURACY]


@dataclass(frozen=True)
class Claim:
    """A claim of the notes as a ratio and the side of 1 it puts the ratio on.

    Attributes
    ----------
    scheme, words : str
        The scheme and what the notes say of it.
    metric : {"error", "time", "overall", "vibration"}
        Per seed: final |μ error|; time to :data:`ACCURACY`; their geometric mean
        (time censored at the record length); the error with strong over no vibration.
    against : {"others", "worst", "best", "none"}
        The ratio's denominator per seed: the geometric mean of the other schemes; the other
        scheme with the largest / smallest geometric mean over seeds; for ``vibration`` the
        same scheme without vibration.
    side : {"below", "above", "near"}
        What the claim says of the ratio (:func:`reports.stats.verdict`).
    """

    scheme: str
    words: str
    metric: str
    against: str
    side: str


#: The notes' claims (7.4.2).
CLAIMS = (
    Claim("angular-rate", "fast", "time", "others", "below"),
    Claim("angular-rate", "hurt by vibration", "vibration", "none", "above"),
    Claim("velocity", "accurate", "error", "others", "below"),
    Claim("velocity", "slow", "time", "others", "above"),
    Claim("position", "slowest", "time", "worst", "above"),
    Claim("position", "least accurate", "error", "worst", "above"),
    Claim("attitude", "fast", "time", "others", "below"),
    Claim("attitude", "medium accuracy", "error", "others", "near"),
    Claim("attitude-matrix", "accurate", "error", "others", "below"),
    Claim("attitude-matrix", "vibration-sensitive", "vibration", "none", "above"),
    Claim("velocity+attitude", "best overall", "overall", "best", "below"),
)
_MEASURE = {"error": "final |μ error|", "time": f"time to {ACCURACY}",
            "overall": f"√(|μ error| × time to {ACCURACY})"}
_SIDE = {"below": "< 1", "above": "> 1", "near": "within 1/1.5 to 1.5"}


def platform_text(data, ok):
    """The platform of the reference runs: aircraft and slave station, as text."""
    base = reference_slice(ok, ["scheme"])
    return (f"the {run_info(data, base)['scenario']['aircraft']} (slave lever arm "
            f"{list_text(lever_arm(data, base), ' m')})")


def _per_seed(base, metric, censor):
    """Seeds x schemes of a claim metric (times NaN when not within the record), on the
    seeds every scheme ran (a failed run must not count as 'not within the record')."""
    err = by_seed(base, "scheme", ERROR)
    complete = err.notna().all(axis=1)
    if metric == "error":
        return err[complete]
    t = by_seed(base, "scheme", TIME)[complete]
    return np.sqrt(err[complete] * t.fillna(censor)) if metric == "overall" else t


def _reached(table, schemes):
    """'S within 1′ in k of n seeds' for the schemes a speed claim compares: when most seeds
    never get there, the ratio mostly measures the record length (:data:`CENSORING`)."""
    return ", ".join(f"{s} within {ACCURACY} in {int(table[s].notna().sum())} of "
                     f"{len(table)} seeds" for s in schemes)


def _judge(claim, ok, base, censor):
    """(ratio Estimate, what the ratio compares, how many seeds of the compared schemes reach
    the accuracy: '' but for speed claims) of one claim; None when it cannot be judged
    (scheme absent, or no strong and no vibration for a vibration claim)."""
    if claim.metric == "vibration":
        effect = vibration_effects(ok, [claim.scheme]).get(claim.scheme)
        return None if effect is None else (effect, "|μ error| strong / no vibration", "")
    table = _per_seed(base, claim.metric, censor)
    if claim.scheme not in table:
        return None
    cens = censor if claim.metric == "time" else None
    if claim.against == "others":
        b = geomean_others(table, claim.scheme, cens)
        what = f"geometric mean of the other {table.shape[1] - 1} schemes"
        compared = [claim.scheme]
    else:
        # the other scheme's geometric mean over seeds (times censored) picks it
        mean = np.exp(np.log(table if cens is None else table.fillna(cens)).mean())
        mean = mean.drop(claim.scheme)
        other = mean.idxmax() if claim.against == "worst" else mean.idxmin()
        b = table[other].to_numpy(dtype=float)
        what = f"{other} ({'largest' if claim.against == 'worst' else 'smallest'} other)"
        compared = [claim.scheme, other]
    est = ratio_ci(table[claim.scheme].to_numpy(dtype=float), b, censor=cens)
    return est, f"{_MEASURE[claim.metric]} / {what}", _reached(table, compared) if cens else ""


def claim_verdicts(ok):
    """The notes' claims judged on a campaign's index (reference conditions, paired by seed;
    none with fewer than :data:`MIN_CLAIM_SCHEMES` schemes).

    Returns
    -------
    DataFrame
        One row per claim it can judge: ``scheme``, ``claim``, ``ratio`` (what it compares),
        ``side`` (what the claim says of it), ``estimate`` (:class:`reports.stats.Estimate`),
        ``value``, ``lo``, ``hi``, ``seeds``, ``verdict``, ``reached`` (speed claims: how
        many seeds of the compared schemes get within the accuracy, as text; otherwise '').
    """
    if "scheme" not in varying(ok) or ok["scheme"].nunique() < MIN_CLAIM_SCHEMES:
        return pd.DataFrame()
    base, censor = reference_slice(ok, ["scheme"]), record_length(ok)
    rows = []
    for claim in CLAIMS:
        judged = _judge(claim, ok, base, censor)
        if judged is None:
            continue
        est, what, reached = judged
        rows.append({"scheme": claim.scheme, "claim": claim.words, "ratio": what,
                     "side": claim.side, "estimate": est, "value": est.value, "lo": est.lo,
                     "hi": est.hi, "seeds": est.n, "verdict": verdict(est, claim.side),
                     "reached": reached})
    return pd.DataFrame(rows)


def _scheme_estimates(base):
    """Per scheme: RMS final |μ error| with its interval."""
    return {s: rms_ci(g[ERROR]) for s, g in base.groupby("scheme", sort=False)}


def _conditions(ok):
    """The reference conditions as text; the vibration level also when the campaign fixes it
    (the study's other factor)."""
    factors = [f for f in varying(ok) if f != "scheme"]
    if "vibration" not in factors and "vibration" in ok:
        factors.insert(0, "vibration")
    return ", ".join(value_text(f, reference(ok, f)) for f in factors)


def _accuracy_sentence(platform, ok, base, est):
    by_err = sorted(est, key=lambda s: est[s].value)
    best, second, worst = by_err[0], by_err[1], by_err[-1]
    table = by_seed(base, "scheme", ERROR)
    r = ratio_ci(table[best], table[second])
    versus = ("smaller than" if verdict(r, "below") == "supported" else
              "not distinguishable from")
    conditions = _conditions(ok)
    return (f"On {platform}{', ' + conditions if conditions else ''}: {best} is the most "
            f"accurate, RMS final |μ error| {est[best].text('arcmin')}, {versus} {second}'s "
            f"(paired ratio {r.text()}); {worst} the least accurate, "
            f"{est[worst].text('arcmin')}.")


def _time_sentence(ok, base, accuracy):
    """The fastest scheme's median time to ``accuracy`` and how many never get there."""
    metric = TIME_METRICS[accuracy]
    est = {s: median_ci(g[metric]) for s, g in base.groupby("scheme", sort=False)}
    reached = sorted((s for s in est if np.isfinite(est[s].value)), key=lambda s: est[s].value)
    never = sum(g[metric].isna().all() for _, g in base.groupby("scheme", sort=False))
    text = (f"Time to reach and keep {accuracy} on every axis: "
            + (f"fastest {reached[0]}, median {est[reached[0]].text('s')}" if reached else
               f"no scheme's median seed gets there within the {record_length(ok):g} s "
               "record"))
    if never:
        text += f"; {never} of {len(est)} schemes never get there in any seed"
    return text + "."


def scheme_sentences(data, ok):
    """Accuracy and times to 1′ and 1 mrad of the schemes (with intervals), and
    vibration's effect: a few sentences."""
    if "scheme" not in varying(ok):
        return []
    base = reference_slice(ok, ["scheme"])
    est = _scheme_estimates(base)
    if len(est) < 2:
        return []
    return ([_accuracy_sentence(platform_text(data, ok), ok, base, est)]
            + [_time_sentence(ok, base, a) for a in TIME_METRICS] + vibration_sentences(ok))


#: What the claims table and the findings say about how the ratios are made.
CLAIM_RULES = (
    "Each claim is a ratio over the seeds, paired by seed (seed i of every configuration "
    "shares instruments and noise): the scheme's value against the geometric mean of the "
    "other schemes', or against the largest / smallest other scheme (the one with the "
    "largest / smallest geometric mean over seeds) for 'slowest', 'least accurate' and "
    "'best overall', all under the reference conditions; vibration claims compare the "
    "scheme's error with strong vibration against none. 'Supported' / 'refuted': the whole "
    "95 % interval lies on the claimed / the other side of 1 ('medium': inside / outside "
    "1/1.5 to 1.5); otherwise 'inconclusive'. Speed is the time after which every μ axis "
    f"stays within {ACCURACY}; a seed that never gets there counts as the record length "
    "(pairs where neither gets there are left out): this censoring pulls the ratio toward 1, "
    "i.e. toward 'inconclusive', never toward a verdict.")


def _claims_table(table, platform):
    shown = pd.DataFrame({
        "scheme": table["scheme"], "claim (notes 7.4.2)": table["claim"],
        "ratio": table["ratio"], "claim says": table["side"].map(_SIDE),
        "effect": [f"{v:.3g}" if n else "-" for v, n in zip(table["value"], table["seeds"])],
        "95 % CI": [f"{lo:.3g} to {hi:.3g}" if n else "no seed where either gets there"
                    for lo, hi, n in zip(table["lo"], table["hi"], table["seeds"])],
        "seeds": table["seeds"].astype(str), "verdict": table["verdict"],
        "seeds within the accuracy": table["reached"].replace("", "-")})
    return Table(f"Claims and verdicts: {platform}", shown, CLAIM_RULES,
                 data=table.drop(columns="estimate"))


#: How times that are not within the record enter the ratios and medians.
CENSORING = (
    "A run that never reaches and keeps an accuracy is 'not within the record': never "
    "ranked fast, drawn as such, and in the speed ratios counted as the record length, which "
    "pulls those ratios toward 1, i.e. toward 'inconclusive'. Medians of times have "
    "distribution-free intervals, unbounded with 5 seeds or fewer.")


def _claims_text(platform, table):
    judged = table[table["verdict"] != "inconclusive"]
    return f"{platform}: {_counts(table)}" + "".join(
        f"; {r.scheme} {r.claim} {r.verdict} (ratio {r.estimate.text()}"
        + (f"; {r.reached})" if r.reached else ")") for r in judged.itertuples())


def _counts(table):
    c = table["verdict"].value_counts()
    return (f"{c.get('supported', 0)} supported, {c.get('refuted', 0)} refuted, "
            f"{c.get('inconclusive', 0)} inconclusive of {len(table)}")


def claims_section(data, ok):
    """The notes' claims with effect size, interval and verdict; None when the campaign
    cannot judge them."""
    table = claim_verdicts(ok)
    if not len(table):
        return None
    platform = platform_text(data, ok)
    return Section(f"The notes' claims on matching schemes: {platform}", [
        f"On {platform}: {_counts(table)} claims."], [_claims_table(table, platform)])


def _scheme_vibration_figure(parts, title, estimate, ylabel, caption, accuracy=None):
    """One panel per platform: an estimate per scheme (x) and vibration level (colour); a
    time axis to the record length for the time to ``accuracy``."""
    fig, axes = plt.subplots(len(parts), 1, figsize=(6.5, min(4.5, 0.6 + 1.95 * len(parts))),
                             sharex=True, squeeze=False)
    for ax, (data, ok, platform) in zip(axes[:, 0], parts):
        rows = reference_slice(ok, ["scheme", "vibration"])
        grouped_ci(ax, rows, "scheme", "vibration" if "vibration" in varying(ok) else None,
                   estimate, top=record_length(ok) if accuracy else None)
        if accuracy:
            time_axis(ax, record_length(ok), accuracy)
        else:
            log_y(ax, ylabel)
        ax.set_title(platform, fontsize=8)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6.5, ncol=3, loc="lower left" if accuracy else "upper right")
    fig.tight_layout()
    return Figure(title, fig, caption)


def error_figure(parts):
    """RMS final |μ error| with its interval per scheme and vibration level, per platform."""
    return _scheme_vibration_figure(
        parts, "Final |μ error| per scheme and vibration level",
        lambda g: rms_ci(g[ERROR]), "RMS |μ error| [arcmin]",
        "RMS over seeds of the final |μ error| (log scale) with its 95 % chi-square interval, "
        "other factors at their reference values.")


def time_figure(parts, accuracy=ACCURACY):
    """Median time to ``accuracy`` (a key of :data:`~.common.TIME_METRICS`) with its interval
    per scheme and vibration level, per platform."""
    metric = TIME_METRICS[accuracy]
    return _scheme_vibration_figure(
        parts, f"Time to {accuracy} per scheme and vibration level",
        lambda g: median_ci(g[metric]), "", f"Median over seeds of the time after which every "
        f"μ axis's error stays within {accuracy} to the end of the record, with its 95 % "
        "order-statistic interval (with 5 seeds or fewer: 0 to unbounded); a hollow "
        "triangle on the dotted record-length line: the median seed does not get there "
        "within the record.", accuracy=accuracy)


def claims_figure(claims):
    """The claims' ratios with their intervals, one row per claim, one colour per platform."""
    names = list(dict.fromkeys(f"{c.scheme}: {c.words}" for c in CLAIMS))
    fig, ax = plt.subplots(figsize=(6.5, min(4.5, 1.0 + 0.27 * len(names))))
    ax.axvspan(1 / NEAR, NEAR, color="0.85", alpha=0.6, lw=0)
    for i, (platform, table) in enumerate(claims):
        y = np.array([names.index(f"{r.scheme}: {r.claim}") for r in table.itertuples()])
        verdicts = table["verdict"].to_numpy()
        forest(ax, y + (i - (len(claims) - 1) / 2) * 0.3, list(table["estimate"]), COLORS[i],
               verdicts == "supported", label=platform.split(" (")[0])
        refuted = verdicts == "refuted"
        ax.plot(table["value"][refuted], (y + (i - (len(claims) - 1) / 2) * 0.3)[refuted],
                "X", ms=6, color=COLORS[i], ls="none")
    ax.set_yticks(range(len(names)), names, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("paired ratio (scheme / comparison; < 1: smaller error or faster)")
    ax.legend(fontsize=6.5, loc="lower right")
    fig.tight_layout()
    return Figure("The notes' claims: effect sizes and intervals", fig,
                  "Geometric-mean paired ratio of each claim with its 95 % t interval (log "
                  "scale; wider intervals run to the edges); filled: supported, hollow: "
                  "inconclusive, cross: refuted; grey band: the margin 1/1.5 to 1.5 of "
                  "'medium accuracy'.")


def matching_findings(campaigns):
    """The findings page of the matching study: both platforms, scheme x vibration.

    Parameters
    ----------
    campaigns : list of reports.data.CampaignData
        The study's campaigns; those that do not vary the scheme are left out.

    Returns
    -------
    Section or None
        ``kind="findings"``; None when no campaign varies the scheme.
    """
    parts = [(d, ok, platform_text(d, ok)) for d in campaigns
             if len(ok := d.ok) and "scheme" in varying(ok)]
    if not parts:
        return None
    paragraphs, claims = [QUESTION], []
    for data, ok, platform in parts:
        paragraphs.append(" ".join(scheme_sentences(data, ok)))
        table = claim_verdicts(ok)
        if len(table):
            claims.append((platform.split(" (")[0], table))
    if claims:
        paragraphs.append("The notes' claims, as paired ratios (last figure; the claims "
                          "sections give the rules): " + "; ".join(
                              _claims_text(p, t) for p, t in claims) + ".")
    paragraphs.append(CENSORING)
    items = [error_figure(parts), time_figure(parts), time_figure(parts, "1 mrad")]
    if claims:
        items.append(claims_figure(claims))
    return Section("Findings: matching", paragraphs, items, kind="findings")
