"""What a design found: the confirmed candidates against the reference, the rank agreement of
screening and Monte-Carlo, the Pareto front, and the best design.

Pure tables from the screening and confirmation indices (:mod:`.search`); the report
(:mod:`.report`) draws them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from testbed.design.candidate import Candidate
from testbed.design.search import bootstrap_ratio, candidate_rows, histories_of, rms_time

__all__ = ["FASTER", "Outcome", "pareto_front", "summarise"]

#: The improvement a design must show: its RMS reaches the target in at most this fraction of
#: the reference's time [-].
FASTER = 0.7


@dataclass
class Outcome:
    """The design's result.

    Attributes
    ----------
    confirmed : DataFrame
        One row per confirmed candidate: ``role`` (best / top / sample / reference),
        ``candidate`` (text), ``screening_s`` (σ time or its penalty), ``mc_rms_s`` (RMS time,
        NaN: not within the record), ``ratio``, ``ratio_lo``, ``ratio_hi`` (against the
        reference, paired by seed), ``flyable_all_seeds``.
    best : Candidate or None
        The confirmed candidate whose RMS gets there first among the flyable ones, the
        reference included (then no screened candidate beats it: :attr:`best_is_reference`).
    reference : Candidate
    verdict : str
        Whether the best design beats the reference by :data:`FASTER` (reports.stats wording).
    rank_rho, rank_p : float
        Spearman rank correlation of screening and Monte-Carlo times over the confirmed
        candidates other than the reference, and its p-value.
    histories : dict
        ``{"best": [...], "reference": [...]}`` per-seed error histories.
    """

    confirmed: pd.DataFrame
    best: Candidate | None
    reference: Candidate
    verdict: str
    rank_rho: float
    rank_p: float
    histories: dict

    @property
    def best_is_reference(self):
        return self.best is not None and self.best == self.reference


def summarise(screened, conf_index, conf_dir, roles, reference, settings):
    """The :class:`Outcome` of a design (``roles``: list of (role, Candidate), reference
    included)."""
    from scipy import stats as sps

    from reports.stats import Estimate, verdict

    ok = conf_index[conf_index["status"] == "ok"]
    ref_h = histories_of(conf_dir, conf_index, reference)
    record = float(ref_h[0]["t_s"].iloc[-1])
    screening = {row["candidate"]: row["objective_s"] for _, row in screened.iterrows()}
    rows, hist = [], {"reference": ref_h}
    for role, cand in roles:
        h = histories_of(conf_dir, conf_index, cand)
        runs = candidate_rows(ok, cand)
        est = bootstrap_ratio(h, ref_h, settings.target_arcmin)
        rows.append({"role": role, "candidate": cand.text(),
                     "screening_s": screening.get(cand.text(), np.nan),
                     "mc_rms_s": rms_time(h, settings.target_arcmin), "ratio": est.value,
                     "ratio_lo": est.lo, "ratio_hi": est.hi, "seeds": est.n,
                     "flyable_all_seeds": bool(runs["flyable"].all()),
                     "peak_load_factor_g": float(runs["peak_load_factor_g"].max())})
        hist[cand.text()] = h
    table = pd.DataFrame(rows)
    # The reference competes too: when the built-in wing rock confirms first, no screened
    # candidate beats it, and the design says so instead of recommending a slower one.
    pool = [(r, c) for (r, c), row in zip(roles, rows)
            if row["flyable_all_seeds"] and np.isfinite(row["mc_rms_s"])]
    best = min(pool, key=lambda rc: (table.loc[table["candidate"] == rc[1].text(),
                                               "mc_rms_s"].iloc[0], rc[0] != "reference"))[1] \
        if pool else None
    judged = "inconclusive"
    if best == reference:
        judged = "refuted"          # the ratio is 1 by construction: not 30 % sooner
        hist["best"] = ref_h
    elif best is not None:
        b = table[table["candidate"] == best.text()].iloc[0]
        judged = verdict(Estimate(b["ratio"] / FASTER, b["ratio_lo"] / FASTER,
                                  b["ratio_hi"] / FASTER, int(b["seeds"])), "below")
        table.loc[table["candidate"] == best.text(), "role"] = "best"
        hist["best"] = hist[best.text()]
    others = table[table["role"] != "reference"]
    mc = others["mc_rms_s"].fillna(record * 2)
    # Undefined when either ranking is all ties (e.g. no candidate got there: all censored).
    rho, p = (sps.spearmanr(others["screening_s"], mc)
              if len(others) >= 3 and others["screening_s"].nunique() > 1 and mc.nunique() > 1
              else (np.nan, np.nan))
    return Outcome(table, best, reference, judged, float(rho), float(p), hist)


def pareto_front(screened, cost="peak_load_factor_g"):
    """The flyable screened candidates no other beats in both time and ``cost``.

    Returns
    -------
    DataFrame
        Those rows, sorted by ``cost``.
    """
    fly = screened[screened["flyable"].astype(bool)].sort_values([cost, "objective_s"])
    best_t = np.minimum.accumulate(fly["objective_s"].to_numpy())
    keep = np.r_[True, best_t[1:] < best_t[:-1]]
    return fly[keep]
