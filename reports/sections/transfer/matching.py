"""The matching study: which scheme is accurate and fast, and the notes' claims judged on it.

Speed is the settling time (:func:`~reports.sections.transfer.common.settling_time`),
accuracy the RMS over seeds of the final |μ error|, both under the reference conditions
(course notes 7.4.2). Each campaign is one platform (the 737's wing, the fighter's pylon),
named in its sentences and tables.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from reports.document import Section, Table
from reports.sections.transfer.common import (SETTLE_FACTOR, inf_nan, list_text, reference,
                                              reference_slice, run_info, settle_text,
                                              settling_time, value_text, varying)
from reports.sections.transfer.setup import lever_arm
from reports.sections.transfer.vibration import (vibration_hurts, vibration_ratios,
                                                 vibration_sentences)
from reports.tables import rms

__all__ = ["CLAIMS", "MIN_CLAIM_SCHEMES", "claim_verdicts", "claims_section",
           "platform_text", "scheme_sentences"]

#: Ranks among fewer schemes say nothing about the notes' claims.
MIN_CLAIM_SCHEMES = 3


def platform_text(data, ok):
    """The platform of the reference runs: aircraft and slave station, as text."""
    base = reference_slice(ok, ["scheme"])
    return (f"the {run_info(data, base)['scenario']['aircraft']} (slave lever arm "
            f"{list_text(lever_arm(data, base), ' m')})")


def _scheme_stats(data, ok):
    """Per scheme (reference slice): RMS |error| [arcmin], settling time [s] (NaN: not within
    the record), error ratio strong/none vibration."""
    base = reference_slice(ok, ["scheme"])
    out = {s: {"err": rms(g["mu_err_norm_arcmin"]), "t": settling_time(data, g)}
           for s, g in base.groupby("scheme", sort=False)}
    for s, ratio in vibration_ratios(ok, list(out)).items():
        out[s]["vib"] = ratio
    return out


def _rank(stats, key, scheme):
    """Rank of a scheme (1 = smallest; ties share their mean rank; NaN, a time not within the
    record, ranks last) and the number of schemes."""
    ranks = pd.Series({k: v[key] for k, v in stats.items()}).fillna(np.inf).rank(
        method="average")
    return float(ranks[scheme]), len(ranks)


def _rank_text(st, key, s):
    r, n = _rank(st, key, s)
    value = (f"settling time {settle_text(st[s]['t'])}" if key == "t"
             else f"RMS |error| {st[s]['err']:.3g} arcmin")
    return f"{value}, rank {r:g} of {n}"


def _fast(st, s):
    r, n = _rank(st, "t", s)
    return r <= (n + 1) / 2, _rank_text(st, "t", s)


def _slow(st, s):
    r, n = _rank(st, "t", s)
    return r > (n + 1) / 2, _rank_text(st, "t", s)


def _accurate(st, s):
    r, n = _rank(st, "err", s)
    return r <= (n + 1) / 2, _rank_text(st, "err", s)


def _medium(st, s):
    r, n = _rank(st, "err", s)
    return n / 3 < r <= 2 * n / 3, _rank_text(st, "err", s)


def _slowest(st, s):
    times = {k: float(inf_nan(v["t"])) for k, v in st.items()}
    return times[s] == max(times.values()), _rank_text(st, "t", s)


def _least_accurate(st, s):
    return st[s]["err"] == max(v["err"] for v in st.values()), _rank_text(st, "err", s)


def _best_overall(st, s):
    score = {k: _rank(st, "err", k)[0] + _rank(st, "t", k)[0] for k in st}
    best = min(score.values())
    return score[s] == best, (f"error rank + time rank = {score[s]:g} (best {best:g}: "
                              f"{', '.join(k for k, v in score.items() if v == best)})")


#: The notes' claims (7.4.2): scheme, claim, test, rule; tests take the scheme statistics.
CLAIMS = (
    ("angular-rate", "fast", _fast, "time rank in the faster half"),
    ("angular-rate", "hurt by vibration", vibration_hurts, "error ratio strong/none"),
    ("velocity", "accurate", _accurate, "error rank in the better half"),
    ("velocity", "slow", _slow, "time rank in the slower half"),
    ("position", "slowest", _slowest, "last in time (ties count)"),
    ("position", "least accurate", _least_accurate, "largest error"),
    ("attitude", "fast", _fast, "time rank in the faster half"),
    ("attitude", "medium accuracy", _medium, "error rank in the middle third"),
    ("attitude-matrix", "accurate", _accurate, "error rank in the better half"),
    ("attitude-matrix", "vibration-sensitive", vibration_hurts, "error ratio strong/none"),
    ("velocity+attitude", "best overall", _best_overall, "smallest error rank + time rank"),
)


def claim_verdicts(data, ok):
    """The notes' claims judged on the campaign's data (schemes it holds only; none
    with fewer than :data:`MIN_CLAIM_SCHEMES` schemes).

    Returns
    -------
    DataFrame
        scheme, claim, rule, numbers, verdict ('supported' / 'not supported').
    """
    if "scheme" not in varying(ok) or ok["scheme"].nunique() < MIN_CLAIM_SCHEMES:
        return pd.DataFrame()
    st = _scheme_stats(data, ok)
    rows = []
    for scheme, claim, test, rule in CLAIMS:
        if scheme not in st or (test is vibration_hurts and not np.isfinite(st[scheme]["vib"])):
            continue
        passed, numbers = test(st, scheme)
        rows.append((scheme, claim, rule, numbers, "supported" if passed else "not supported"))
    return pd.DataFrame(rows, columns=["scheme", "claim (notes 7.4.2)", "rule", "numbers",
                                       "verdict"])


def scheme_sentences(data, ok):
    """The most and least accurate, fastest and slowest schemes, and vibration's effect."""
    if "scheme" not in varying(ok):
        return []
    st = _scheme_stats(data, ok)
    by_err = sorted(st, key=lambda s: st[s]["err"])
    by_t = sorted(st, key=lambda s: float(inf_nan(st[s]["t"])))
    best, worst = by_err[0], by_err[-1]
    ref = ", ".join(value_text(f, reference(ok, f)) for f in varying(ok) if f != "scheme")
    out = [f"On {platform_text(data, ok)}, reference conditions ({ref or 'all runs'}): "
           f"{best} is the most accurate scheme "
           f"({st[best]['err']:.3g} arcmin RMS final |μ error|), {by_err[1]} next "
           f"({st[by_err[1]]['err']:.3g} arcmin); {worst} is the least accurate "
           f"({st[worst]['err']:.3g} arcmin, {st[worst]['err'] / st[best]['err']:.3g} times "
           f"{best}'s). Fastest to settle (RMS |μ error| below {SETTLE_FACTOR:g} times its final "
           f"level for good): {by_t[0]} ({settle_text(st[by_t[0]]['t'])}), slowest: {by_t[-1]} "
           f"({settle_text(st[by_t[-1]]['t'])})."]
    return out + vibration_sentences(ok, st, best)


def claims_section(data, ok):
    """The notes' claims and their verdicts; None when the campaign cannot judge them."""
    table = claim_verdicts(data, ok)
    if not len(table):
        return None
    n = int((table["verdict"] == "supported").sum())
    platform = platform_text(data, ok)
    return Section(f"The notes' claims on matching schemes: {platform}", [
        f"{n} of {len(table)} claims are supported by this campaign's data on {platform}. "
        "Speed is the settling time: the first time after which the RMS over seeds of "
        f"|μ error| stays below {SETTLE_FACTOR:g} times its level over the last tenth of the "
        "record; accuracy is the RMS over seeds of the final |μ error|; both under the "
        "reference conditions; ranks "
        "1 = best, ties share their mean rank. Vibration sensitivity compares strong with no "
        "vibration."], [Table(f"Claims and verdicts: {platform}", table)])
