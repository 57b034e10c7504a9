"""The report statistics: interval coverage by seeded Monte-Carlo, closed forms, verdicts on
synthetic paired indices whose answer is known."""

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from reports.stats import (NEAR, Estimate, mean_ci, median_ci, paired, proportion_ci,
                           ratio_ci, rms_ci, verdict)

REPS = 1000
#: Binomial 3-sigma band of an estimated 95 % coverage over REPS replicates.
COVER_TOL = 3 * np.sqrt(0.95 * 0.05 / REPS)


def _coverage(make_interval, truth, rng, n):
    hits = [make_interval(rng, n).contains(truth) for _ in range(REPS)]
    return np.mean(hits)


@pytest.mark.parametrize("n", [3, 8, 30])
def test_rms_interval_covers_the_true_sigma_95_percent(n):
    rng = np.random.default_rng(1)
    cover = _coverage(lambda r, m: rms_ci(2.0 * r.standard_normal(m)), 2.0, rng, n)
    assert abs(cover - 0.95) <= COVER_TOL


def test_rms_interval_closed_form():
    """n = 4 errors of RMS 1: [sqrt(4/chi2(0.975, 4)), sqrt(4/chi2(0.025, 4))]."""
    est = rms_ci([1.0, -1.0, 1.0, -1.0])
    assert est.value == pytest.approx(1.0, rel=1e-12)
    assert est.lo == pytest.approx(np.sqrt(4 / sps.chi2.ppf(0.975, 4)), rel=1e-12)
    assert est.hi == pytest.approx(np.sqrt(4 / sps.chi2.ppf(0.025, 4)), rel=1e-12)
    assert est.lo == pytest.approx(0.5991, abs=1e-4)
    assert est.hi == pytest.approx(2.8736, abs=1e-4)


@pytest.mark.parametrize("n", [2, 5, 20])
def test_mean_interval_covers_95_percent(n):
    rng = np.random.default_rng(2)
    cover = _coverage(lambda r, m: mean_ci(3.0 + r.standard_normal(m)), 3.0, rng, n)
    assert abs(cover - 0.95) <= COVER_TOL


@pytest.mark.parametrize("n", [6, 11, 40])
def test_median_interval_covers_at_least_95_percent_on_skewed_times(n):
    """Distribution-free: exponential times of median ln 2 * 10 s."""
    rng = np.random.default_rng(3)
    truth = 10.0 * np.log(2.0)
    cover = _coverage(lambda r, m: median_ci(r.exponential(10.0, m)), truth, rng, n)
    assert cover >= 0.95 - COVER_TOL


def test_median_of_times_keeps_runs_not_within_the_record():
    t = [5.0, 6.0, np.nan, np.nan, np.inf, 7.0, np.nan]
    est = median_ci(t)
    assert np.isinf(est.value)                      # 4 of 7 never got there
    assert est.text("s") == "not within the record (95 % CI from 5 s)"
    assert median_ci([np.nan] * 7).text("s") == "not within the record"
    few = median_ci([1.0, 2.0, 3.0, 4.0, 5.0])      # 5 seeds: no finite 95 % order interval
    assert (few.value, few.lo, few.hi) == (3.0, 0.0, np.inf)
    six = median_ci([1.0, 2.0, 3.0, 4.0, 5.0, 60.0])
    assert (six.lo, six.hi) == (1.0, 60.0)


def test_proportion_interval_is_clopper_pearson():
    est = proportion_ci([True] * 48 + [False] * 2)
    assert est.value == pytest.approx(0.96)
    assert est.lo == pytest.approx(sps.beta.ppf(0.025, 48, 3), rel=1e-9)
    assert est.hi == pytest.approx(sps.beta.ppf(0.975, 49, 2), rel=1e-9)


def _index(ratio, n_seeds=10, spread=0.3, seed=4):
    """A synthetic campaign index: configuration A's error is ``ratio`` times B's, seed by
    seed, times independent lognormal noise of ``spread``; both share a per-seed level."""
    rng = np.random.default_rng(seed)
    level = rng.lognormal(0.0, 1.0, n_seeds)
    rows = []
    for s in range(n_seeds):
        rows.append(("A", s, level[s] * ratio * rng.lognormal(0.0, spread)))
        rows.append(("B", s, level[s] * rng.lognormal(0.0, spread)))
    return pd.DataFrame(rows, columns=["scheme", "seed_index", "err"])


def _judge(index, claim):
    a, b = paired(index, "scheme", "A", "B", "err")
    return verdict(ratio_ci(a, b), claim)


def test_clearly_better_is_supported():
    assert _judge(_index(0.5), "below") == "supported"


def test_identical_is_inconclusive():
    idx = _index(1.0)
    idx.loc[idx["scheme"] == "A", "err"] = idx.loc[idx["scheme"] == "B", "err"].to_numpy()
    assert _judge(idx, "below") == "inconclusive"
    assert _judge(idx, "above") == "inconclusive"
    assert _judge(idx, "near") == "supported"


def test_clearly_worse_is_refuted():
    assert _judge(_index(2.0), "below") == "refuted"
    assert _judge(_index(3.0), "near") == "refuted"


def test_few_seeds_cannot_decide_a_small_effect():
    assert _judge(_index(0.8, n_seeds=3, spread=0.5), "below") == "inconclusive"


def test_pairing_removes_the_shared_seed_level():
    """A 20 % improvement under a seed-to-seed level spread of a factor e: paired, the
    interval is narrow and excludes 1; an unpaired comparison of the means could not say."""
    idx = _index(0.8, n_seeds=10, spread=0.05)
    a, b = paired(idx, "scheme", "A", "B", "err")
    est = ratio_ci(a, b)
    assert est.contains(0.8) and est.hi < 0.9
    assert not (mean_ci(a).hi < mean_ci(b).lo)


def test_ratio_interval_covers_the_true_ratio_95_percent():
    rng = np.random.default_rng(5)

    def one(r, n):
        base = r.lognormal(0.0, 1.0, n)
        return ratio_ci(0.7 * base * r.lognormal(0.0, 0.4, n), base * r.lognormal(0.0, 0.4, n))

    assert abs(_coverage(one, 0.7, rng, 8) - 0.95) <= COVER_TOL


def test_censoring_at_the_record_length():
    a = np.array([10.0, 12.0, np.nan, 11.0])
    b = np.array([20.0, np.nan, np.nan, 22.0])
    est = ratio_ci(a, b, censor=60.0)
    # Seed 2 never got there in either (dropped); seed 1's b censored at 60 s.
    assert est.n == 3
    expected = np.exp(np.mean(np.log([10 / 20, 12 / 60, 11 / 22])))
    assert est.value == pytest.approx(expected, rel=1e-12)
    assert ratio_ci(a, b).n == 2                    # without a censor: dropped


def test_mostly_censored_pairs_cannot_decide():
    """The full matching study's 'position slowest': position never within 1' in 20 seeds,
    angular-rate only in 2, both at 119.7 s of a 120 s record. The 2 identical ratios would
    give a zero-width interval and a verdict; with 18 of 20 pairs censored on both sides the
    seeds cannot say which scheme is slower."""
    position = np.full(20, np.nan)
    other = np.r_[119.7, 119.7, np.full(18, np.nan)]
    est = ratio_ci(position, other, censor=120.0)
    assert est.n == 2 and est.value == pytest.approx(120.0 / 119.7)
    assert (est.lo, est.hi) == (0.0, np.inf)
    assert verdict(est, "above") == "inconclusive"
    # more than half the pairs decided: the t interval as usual
    decided = ratio_ci(np.r_[30.0, 32.0, 31.0, np.nan], np.r_[60.0, 61.0, 66.0, np.nan],
                       censor=120.0)
    assert decided.n == 3 and np.isfinite(decided.hi) and decided.hi < 1.0


def test_bad_pairs_are_refused():
    with pytest.raises(ValueError, match="paired"):
        ratio_ci([1.0, 2.0], [1.0])
    with pytest.raises(ValueError, match="positive"):
        ratio_ci([0.0, 1.0], [1.0, 1.0])
    idx = pd.concat([_index(0.5), _index(0.5)])
    with pytest.raises(ValueError, match="several runs per seed"):
        paired(idx, "scheme", "A", "B", "err")


def test_verdict_near_margin():
    assert verdict(Estimate(1.0, 1 / NEAR, NEAR, 10), "near") == "supported"
    assert verdict(Estimate(1.0, 0.5, 1.2, 10), "near") == "inconclusive"
    assert verdict(Estimate(np.nan, np.nan, np.nan, 0), "below") == "inconclusive"
    with pytest.raises(ValueError, match="claim"):
        verdict(Estimate(1.0, 0.9, 1.1, 5), "better")


def test_estimate_text():
    assert Estimate(1.234, 1.01, 1.5, 8).text("arcmin") == (
        "1.23 arcmin (95 % CI 1.01 to 1.5 arcmin)")
    assert Estimate(12.0, 0.0, np.inf, 4).text("s") == (
        "12 s (95 % CI 0 to beyond the record)")
