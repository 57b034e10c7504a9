"""The noise terms of an Allan deviation curve: quantisation, white noise, flicker, random walk.

Public names
------------
TERMS
    The terms of the model, with their Allan-variance shapes.
Coefficient
    One fitted coefficient with its 95 % interval, or the reason it is not identifiable.
fit_noise
    Fit the model to an :class:`sinsalign.sensors.allan.AllanCurve`.
gm_allan_peak
    Where and how high the Allan deviation of a first-order Gauss-Markov process peaks.

Notes
-----
The model of the Allan variance (IEEE Std 952, annex C) is the sum of independent terms::

    sigma^2(tau) = 3 Q^2 / tau^2  +  N^2 / tau  +  (2 ln 2 / pi) B^2  +  K^2 tau / 3

Q quantisation [rad, m/s], N white noise (angle / velocity random walk) [rad/sqrt(s),
m/s/sqrt(s)], B flicker (bias instability) [rad/s, m/s^2], K random walk of the rate
[rad/s/sqrt(s), m/s^2/sqrt(s)]. N is the slope -1/2 line read at tau = 1 s, K the slope
+1/2 line read at tau = 3 s, B the flat part divided by sqrt(2 ln 2 / pi) = 0.664.

Fit: non-negative weighted least squares of the model on the Allan variances of clusters
of at least :data:`FIT_MIN_SAMPLES` samples, weights ``dof / (2 model^2)`` (the variance
of a chi-square variance estimate), iterated from the measured values to the model's;
then the terms smaller at every cluster time than the width of the Allan variance's
interval are dropped and the rest refitted (:func:`_significant_fit`).
The shortest clusters are left out because there the curve shows the sampling and the
sensor's output filter rather than the model (sampled flicker noise, for one, has a 44 %
larger Allan variance at one sample than at many).

Value and interval of a coefficient: read at one cluster time tau*, where the term
dominates (its share of the fitted variance is at least :data:`DOMINANCE`) and the
interval is narrowest relative to the value: the measured Allan variance, and its
chi-square interval, less the other terms' fitted variance, divided by the term's shape
(so N is the slope -1/2 line through the curve there, read at 1 s). The other terms'
variance there widens the interval: known to +-:data:`OTHER_TOLERANCE` for a term that
dominates somewhere (the terms are idealisations: sampled flicker noise has 8 % more
Allan variance at three samples than the model; and the fit trades them against each
other), to +-100 % for one that does not. Reading at one tau,
not taking the least-squares value, keeps value and interval consistent: the fit's
points are strongly correlated, and its value of a term can be pulled by the misfit of
the others by more than the interval at tau* allows. A term with no such tau, or whose
lower bound is zero, or whose read line exceeds the measured curve at some cluster time
(beyond its interval, 95 % jointly over the cluster times; no term alone can exceed the
curve: the model does not fit the record there), is not identifiable in the
record; then only a 95 % upper bound is given: the upper end of the Allan variance's
interval taken as the term's alone, at the cluster time where that is tightest.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sinsalign.sensors.allan import CONFIDENCE, chi2_interval

#: Term name -> Allan-variance shape g(tau) per unit coefficient^2.
TERMS = {
    "quantisation": lambda tau: 3.0 / tau**2,
    "white": lambda tau: 1.0 / tau,
    "flicker": lambda tau: np.full_like(tau, 2.0 * np.log(2.0) / np.pi),
    "random_walk": lambda tau: tau / 3.0,
}
#: A term is read where it holds at least this share of the fitted Allan variance.
DOMINANCE = 0.5
#: Relative uncertainty of the other terms' fitted variance where a term is read.
OTHER_TOLERANCE = 0.2
#: The fit uses clusters of at least this many samples.
FIT_MIN_SAMPLES = 3
#: Reweighting passes of the least-squares fit.
ITERATIONS = 8


@dataclass(frozen=True)
class Coefficient:
    """One noise coefficient in SI (units: :data:`TERMS` notes).

    Attributes
    ----------
    value : float or None
        The fitted value; None when not identifiable.
    lo, hi : float
        Its 95 % interval; for a term not identifiable, lo = 0 and hi the upper bound.
    tau_s : float
        The cluster time the interval was read at [s].
    note : str
        Empty, or why the term is not identifiable.
    """

    value: float | None
    lo: float
    hi: float
    tau_s: float
    note: str = ""

    @property
    def identified(self):
        return self.value is not None

    def scaled(self, factor):
        """The same coefficient in another unit (multiplied by ``factor``)."""
        value = None if self.value is None else self.value * factor
        return Coefficient(value, self.lo * factor, self.hi * factor, self.tau_s, self.note)


@dataclass(frozen=True)
class NoiseFit:
    """The fitted model of one curve.

    Attributes
    ----------
    coefficients : dict
        :data:`TERMS` name -> :class:`Coefficient`.
    fitted : dict
        :data:`TERMS` name -> fitted coefficient (>= 0, possibly not identifiable).
    """

    coefficients: dict
    fitted: dict

    def variance(self, tau_s, terms=tuple(TERMS)):
        """The fitted Allan variance at ``tau_s`` (array) from ``terms``."""
        tau_s = np.asarray(tau_s, dtype=float)
        return sum(self.fitted[k]**2 * TERMS[k](tau_s) for k in terms)

    def floor(self, curve):
        """The lowest fitted Allan deviation over the curve's cluster times and its tau [s]."""
        adev = np.sqrt(self.variance(curve.tau_s))
        i = int(np.argmin(adev))
        return float(adev[i]), float(curve.tau_s[i])


def _weighted_nnls(shapes, variance, dof):
    """Coefficients^2 (p,) minimising the weighted misfit; shapes (m, p), variance (m,)."""
    from scipy.optimize import nnls

    scale = np.linalg.norm(shapes, axis=0)
    model = variance
    for _ in range(ITERATIONS):
        w = np.sqrt(dof / 2.0) / model
        x, _ = nnls(shapes / scale * w[:, None], variance * w)
        model = np.maximum(shapes @ (x / scale), variance * 1e-6)
    return x / scale


def fit_noise(curve):
    """The noise terms of one Allan deviation curve.

    Parameters
    ----------
    curve : sinsalign.sensors.allan.AllanCurve

    Returns
    -------
    NoiseFit
    """
    use = curve.cluster_size() >= FIT_MIN_SAMPLES
    tau, adev, lo, hi = curve.tau_s[use], curve.adev[use], curve.lo[use], curve.hi[use]
    shapes = np.column_stack([TERMS[k](tau) for k in TERMS])
    c2 = _significant_fit(shapes, adev, lo, hi, curve.dof[use])
    parts = shapes * c2                                 # (m, p) variance of each term
    share = parts / parts.sum(axis=1, keepdims=True)
    # Where a term is read, the others' variance is known to +-OTHER_TOLERANCE if they
    # dominate somewhere, otherwise (significant, nowhere dominant) to +-100 %.
    tolerance = np.where(np.any(share >= DOMINANCE, axis=0), OTHER_TOLERANCE, 1.0)
    _, joint_hi = chi2_interval(adev, curve.dof[use], 1.0 - (1.0 - CONFIDENCE) / len(tau))
    coefficients = {}
    for j, name in enumerate(TERMS):
        others = np.arange(len(TERMS)) != j
        other, slack = parts[:, others].sum(axis=1), parts[:, others] @ tolerance[others]
        # The measured variance, and its interval widened by the slack, less the others.
        read2 = (adev**2 - other) / shapes[:, j]
        lo2 = (lo**2 - other - slack) / shapes[:, j]
        hi2 = (hi**2 - other + slack) / shapes[:, j]
        note = f"not identifiable in a record of {curve.duration_s:.6g} s"
        ok = np.flatnonzero((share[:, j] >= DOMINANCE) & (lo2 > 0))
        if ok.size:
            i = ok[np.argmin((hi2[ok] - lo2[ok]) / read2[ok])]
            # No term alone can exceed what was measured: where the read line does, the
            # model does not fit the record (base motion, a vibration bump). Tested at every
            # cluster time at once, so with a Bonferroni interval (95 % jointly).
            over = np.flatnonzero(read2[i] * shapes[:, j] > joint_hi**2)
            if not over.size:
                coefficients[name] = Coefficient(float(np.sqrt(read2[i])),
                                                 float(np.sqrt(lo2[i])),
                                                 float(np.sqrt(hi2[i])), float(tau[i]))
                continue
            note += (f" (read at {tau[i]:.4g} s, it would exceed the measured Allan deviation "
                     f"at {tau[over[0]]:.4g} s: the model does not fit the record)")
        # The upper bound: the whole measured variance taken as this term's, tightest tau.
        bound2 = hi**2 / shapes[:, j]
        i = int(np.argmin(bound2))
        coefficients[name] = Coefficient(None, 0.0, float(np.sqrt(bound2[i])), float(tau[i]),
                                         note)
    return NoiseFit(coefficients, {k: float(np.sqrt(v)) for k, v in zip(TERMS, c2)})


def _significant_fit(shapes, adev, lo, hi, dof):
    """Coefficients^2 (p,) of the terms that matter somewhere, 0 for the others.

    Terms smaller everywhere than the width of the Allan variance's interval are dropped
    and the rest refitted: a non-negative fit gives noise a small positive share of every
    term, which would bias the read values low (by 1.4 % for white noise alone, 12000
    samples). A term that is significant but nowhere dominant stays: it is not
    identifiable, yet its share must be taken from the others (quantisation at a few
    samples, in a navigation-grade record).
    """
    width = hi**2 - lo**2
    kept = np.ones(shapes.shape[1], dtype=bool)
    for _ in range(shapes.shape[1]):
        c2 = np.zeros(shapes.shape[1])
        c2[kept] = _weighted_nnls(shapes[:, kept], adev**2, dof)
        significant = np.any(shapes * c2 > width[:, None], axis=0)
        if np.array_equal(significant, kept) or not significant.any():
            break
        kept = significant
    return c2


def gm_allan_peak():
    """The peak of a first-order Gauss-Markov rate's Allan deviation.

    With stationary sigma s and correlation time T, the integral's variance over tau is
    ``D(tau) = 2 s^2 T (tau - T (1 - exp(-tau/T)))`` and the Allan variance
    ``(4 D(tau) - D(2 tau)) / (2 tau^2)``.

    Returns
    -------
    tau_over_T, adev_over_sigma : float
        The cluster time of the peak in correlation times (about 1.89) and its value in
        sigmas (about 0.62).
    """
    from scipy.optimize import minimize_scalar

    def d(u):                                           # D / (s^2 T^2) at u = tau / T
        return 2.0 * (u - (1.0 - np.exp(-u)))

    def negative_avar(log_u):
        u = np.exp(log_u)
        return -(4.0 * d(u) - d(2.0 * u)) / (2.0 * u**2)

    res = minimize_scalar(negative_avar, bracket=(-1.0, 0.5, 2.0))
    return float(np.exp(res.x)), float(np.sqrt(-res.fun))
