"""Confidence intervals and verdicts of the study reports: every number a conclusion prints.

All intervals are two-sided at :data:`LEVEL` (95 %). Configurations of a campaign that share a
``seed_index`` share their instruments and noise (:mod:`testbed.campaigns.spec`), so
comparisons between them are *paired* by seed: :func:`paired` lines the runs up and
:func:`ratio_ci` estimates the ratio of a metric from the per-seed ratios. A verdict on a claim
(:func:`verdict`) is "supported" or "refuted" only when the whole interval says so, else
"inconclusive": few seeds give wide intervals and therefore inconclusive verdicts, never a
confident wrong one.

Times "not within the record" (NaN or inf) stay infinite in :func:`median_ci` and are censored at
a stated value in :func:`ratio_ci` (the record length: the true time is at least that long, so a
censored ratio is biased toward 1, i.e. toward "inconclusive").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

__all__ = ["LEVEL", "NEAR", "Estimate", "rms_ci", "mean_ci", "median_ci", "proportion_ci",
           "ratio_ci", "paired", "verdict"]

#: Confidence level of every interval.
LEVEL = 0.95
#: Equivalence margin of a "near" claim: the ratio lies within [1/NEAR, NEAR].
NEAR = 1.5
#: The text of an infinite time: the runs did not get there within the record.
NOT_WITHIN = "not within the record"


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its two-sided :data:`LEVEL` confidence interval.

    Attributes
    ----------
    value, lo, hi : float
        Estimate and interval bounds (``lo`` may be -inf or 0, ``hi`` inf: unbounded).
    n : int
        Number of independent samples (seeds, or seed pairs) it rests on.
    """

    value: float
    lo: float
    hi: float
    n: int

    def contains(self, x):
        """Whether ``x`` lies inside the interval (bounds included)."""
        return bool(self.lo <= x <= self.hi)

    def text(self, unit="", digits=3):
        """``"1.23 arcmin (95 % CI 1.01 to 1.5 arcmin)"``; an infinite value or bound reads
        "not within the record" / "beyond the record"."""
        if not self.n:
            return "no runs"
        sep = " " if unit and not unit.startswith(("%", "′", "″")) else ""

        def num(x):
            return f"{x:.{digits}g}{sep}{unit}"

        if np.isinf(self.value):
            return NOT_WITHIN if np.isinf(self.lo) else (
                f"{NOT_WITHIN} (95 % CI from {num(self.lo)})")
        hi = "beyond the record" if np.isinf(self.hi) else num(self.hi)
        lo = "-∞" if np.isneginf(self.lo) else f"{self.lo:.{digits}g}"
        return f"{num(self.value)} (95 % CI {lo} to {hi})"


def _finite(x):
    x = np.asarray(x, dtype=float).ravel()
    return x[np.isfinite(x)]


def rms_ci(x):
    """RMS of zero-mean errors over seeds, with its chi-square interval.

    Parameters
    ----------
    x : array_like, shape (n,)
        One error per seed (NaN entries are dropped).

    Returns
    -------
    Estimate
        ``sqrt(mean(x**2))``; exact interval for Gaussian zero-mean errors
        (``n * rms**2 / sigma**2`` is chi-square with ``n`` degrees of freedom).
    """
    x = _finite(x)
    n = len(x)
    if not n:
        return Estimate(np.nan, np.nan, np.nan, 0)
    rms = float(np.sqrt(np.mean(x**2)))
    a = (1 - LEVEL) / 2
    return Estimate(rms, rms * np.sqrt(n / stats.chi2.ppf(1 - a, n)),
                    rms * np.sqrt(n / stats.chi2.ppf(a, n)), n)


def mean_ci(x):
    """Mean over seeds with its Student-t interval (unbounded with fewer than 2 seeds)."""
    x = _finite(x)
    n = len(x)
    if not n:
        return Estimate(np.nan, np.nan, np.nan, 0)
    mean = float(np.mean(x))
    if n < 2:
        return Estimate(mean, -np.inf, np.inf, n)
    half = stats.t.ppf(1 - (1 - LEVEL) / 2, n - 1) * np.std(x, ddof=1) / np.sqrt(n)
    return Estimate(mean, mean - half, mean + half, n)


def median_ci(t):
    """Median of times over seeds with its distribution-free order-statistic interval.

    Parameters
    ----------
    t : array_like, shape (n,)
        Times [s], one per seed; NaN or inf: not within the record (ranked last).

    Returns
    -------
    Estimate
        The median (inf when most runs never got there). The interval is
        ``[t_(l), t_(n-l+1)]`` of the sorted times, with the largest ``l`` for which a
        Binomial(n, 1/2) count falls below ``l`` with probability at most half of
        ``1 - LEVEL``: exact coverage of at least :data:`LEVEL` whatever the distribution.
        With 5 seeds or fewer no such ``l`` exists and the interval is [0, inf).
    """
    t = np.asarray(t, dtype=float).ravel()
    t = np.sort(np.where(np.isnan(t), np.inf, t))
    n = len(t)
    if not n:
        return Estimate(np.nan, np.nan, np.nan, 0)
    median = float(np.median(t)) if np.isfinite(t[(n - 1) // 2: n // 2 + 1]).all() else np.inf
    counts = np.arange(1, n // 2 + 1)
    ok = counts[stats.binom.cdf(counts - 1, n, 0.5) <= (1 - LEVEL) / 2]
    if not len(ok):
        return Estimate(median, 0.0, np.inf, n)
    lo_rank = int(ok.max())
    return Estimate(median, float(t[lo_rank - 1]), float(t[n - lo_rank]), n)


def proportion_ci(successes):
    """Share of successes (e.g. errors inside 3 sigma) with its Clopper-Pearson interval.

    Parameters
    ----------
    successes : array_like of bool, shape (n,)
    """
    s = np.asarray(successes, dtype=bool).ravel()
    n = len(s)
    if not n:
        return Estimate(np.nan, np.nan, np.nan, 0)
    k = int(s.sum())
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=LEVEL, method="exact")
    return Estimate(k / n, float(ci.low), float(ci.high), n)


def ratio_ci(a, b, censor=None):
    """Paired ratio ``a / b`` over seeds: geometric mean of the per-seed ratios, t interval.

    Parameters
    ----------
    a, b : array_like, shape (n,)
        Positive values of two configurations, position ``i`` of both from the same seed
        (:func:`paired`). NaN or inf: not within the record.
    censor : float, optional
        Value that replaces NaN/inf (e.g. the record length [s] for times); pairs censored on
        both sides are dropped. When that leaves half the pairs or fewer, the interval is
        unbounded: the few seeds in which one side got there cannot say which is faster (two
        seeds both censored at the same time on one side would otherwise give a zero-width
        interval). Without it, pairs with a non-finite value are dropped.

    Returns
    -------
    Estimate
        ``exp(mean(log(a/b)))`` with the Student-t interval of the mean log ratio (unbounded,
        [0, inf), with fewer than 2 pairs). A ratio below 1: ``a`` is smaller (more accurate,
        faster) than ``b`` seed by seed.

    Raises
    ------
    ValueError
        When ``a`` and ``b`` differ in length or hold a value <= 0.
    """
    a, b = (np.asarray(v, dtype=float).ravel() for v in (a, b))
    if a.shape != b.shape:
        raise ValueError(f"ratio_ci needs paired values, got {len(a)} and {len(b)}")
    bad_a, bad_b = ~np.isfinite(a), ~np.isfinite(b)
    if censor is None:
        keep = ~(bad_a | bad_b)
    else:
        keep = ~(bad_a & bad_b)
        a, b = np.where(bad_a, censor, a), np.where(bad_b, censor, b)
    a, b = a[keep], b[keep]
    if (a <= 0).any() or (b <= 0).any():
        raise ValueError("ratio_ci needs positive values")
    est = mean_ci(np.log(a / b))
    if not est.n:
        return Estimate(np.nan, np.nan, np.nan, 0)
    if censor is not None and 2 * est.n <= len(keep):
        return Estimate(float(np.exp(est.value)), 0.0, np.inf, est.n)
    return Estimate(float(np.exp(est.value)), float(np.exp(est.lo)), float(np.exp(est.hi)),
                    est.n)


def paired(frame, factor, a, b, metric):
    """The values of ``metric`` for ``factor == a`` and ``factor == b``, paired by seed.

    Parameters
    ----------
    frame : DataFrame
        Index rows (``seed_index`` and the metric column); every other factor must already be
        fixed by the caller.
    factor, metric : str
        Column names.
    a, b : object
        The two values of ``factor`` to compare.

    Returns
    -------
    (ndarray, ndarray), each shape (n,)
        ``metric`` of the seeds both configurations ran, in seed order.

    Raises
    ------
    ValueError
        When a seed appears twice for one value (another factor still varies).
    """
    sides = []
    for value in (a, b):
        rows = frame[frame[factor] == value]
        if rows["seed_index"].duplicated().any():
            raise ValueError(f"paired({factor}={value!r}): several runs per seed; fix the "
                             "other factors first")
        sides.append(rows.set_index("seed_index")[metric])
    joined = sides[0].to_frame("a").join(sides[1].to_frame("b"), how="inner").sort_index()
    return joined["a"].to_numpy(dtype=float), joined["b"].to_numpy(dtype=float)


def verdict(est, claim):
    """A claim about a ratio judged on its interval.

    Parameters
    ----------
    est : Estimate
        A ratio (:func:`ratio_ci`).
    claim : {"below", "above", "near"}
        "below": the ratio is below 1 (e.g. ``a`` more accurate or faster than ``b``);
        "above": above 1; "near": within [1/NEAR, NEAR].

    Returns
    -------
    str
        "supported" when the whole interval agrees with the claim, "refuted" when the whole
        interval contradicts it (below: the interval lies above 1; near: it lies outside the
        margin), otherwise "inconclusive" (also with no pairs).
    """
    lo, hi = est.lo, est.hi
    if not est.n or np.isnan(lo) or np.isnan(hi):
        return "inconclusive"
    if claim == "below":
        ok, wrong = hi < 1, lo > 1
    elif claim == "above":
        ok, wrong = lo > 1, hi < 1
    elif claim == "near":
        ok, wrong = lo >= 1 / NEAR and hi <= NEAR, hi < 1 / NEAR or lo > NEAR
    else:
        raise ValueError(f"claim must be 'below', 'above' or 'near', got {claim!r}")
    return "supported" if ok else "refuted" if wrong else "inconclusive"
