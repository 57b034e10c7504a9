"""Overlapping Allan deviation of IMU increments, with its confidence interval.

Public names
------------
AllanCurve
    The Allan deviation of one series against the cluster time, with its 95 % interval.
allan_deviation
    The curve of one series of increments (angle or velocity) at a uniform interval.
imu_allan
    The six curves (gyro x y z, accelerometer x y z) of an IMU record, after checking it.
MIN_SAMPLES
    The shortest record analysed.

Notes
-----
The overlapping Allan variance at cluster time ``tau = m dt`` of the rate (or specific
force) whose integral ``x`` (the running sum of the increments) is sampled at
``x_0 .. x_n`` is (IEEE Std 952, annex C)::

    sigma^2(tau) = sum_k (x_{k+2m} - 2 x_{k+m} + x_k)^2 / (2 tau^2 (n - 2m + 1))

computed by ``allantools.oadev`` (phase data: the integral). Its confidence interval is
the chi-square interval with the equivalent degrees of freedom of the overlapping
estimator (NIST SP 1065, table 5, after Howe) for white, flicker and random-walk rate
noise, whichever is smallest: the curve's noise type is what is being identified, so the
interval takes the widest. For ``K = n / m`` clusters these are about ``1.5 K`` (less at
m = 1, 2), ``1.25 K`` and ``K``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sinsalign.errors import InputError

#: Fewer samples than this leave under two decades of cluster times.
MIN_SAMPLES = 1000
#: Cluster times per decade of the curve.
TAUS_PER_DECADE = 10
#: Stamps must be uniform to this fraction of the interval.
STAMP_TOLERANCE = 0.01
#: Probability content of the intervals.
CONFIDENCE = 0.95
#: Series names of :func:`imu_allan`, gyro then accelerometer, b-frame axes.
SERIES = ("gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z")


@dataclass(frozen=True)
class AllanCurve:
    """The Allan deviation of one series.

    Attributes
    ----------
    tau_s : ndarray, shape (m,)
        Cluster times [s].
    adev : ndarray, shape (m,)
        Overlapping Allan deviation [rad/s for angle increments, m/s^2 for velocity ones].
    lo, hi : ndarray, shape (m,)
        Its 95 % confidence interval [same unit].
    dof : ndarray, shape (m,)
        Equivalent degrees of freedom of the interval (:func:`equivalent_dof`).
    dt_s : float
        The sample interval [s].
    duration_s : float
        Length of the record [s].
    """

    tau_s: np.ndarray
    adev: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    dof: np.ndarray
    dt_s: float
    duration_s: float

    def cluster_size(self):
        """Samples per cluster, m (ints, shape (m,))."""
        return np.round(self.tau_s / self.dt_s).astype(int)


def cluster_sizes(n, per_decade=TAUS_PER_DECADE):
    """Log-spaced cluster sizes m (ints, 1 .. n // 2: at least two independent clusters)."""
    top = np.log10(n // 2)
    m = np.unique(np.round(np.logspace(0.0, top, int(np.ceil(top * per_decade)) + 1)))
    return m.astype(int)


def equivalent_dof(n_phase, m):
    """The smallest of the overlapping estimator's equivalent degrees of freedom for white,
    flicker and random-walk rate noise (NIST SP 1065, table 5).

    Parameters
    ----------
    n_phase : int
        Points of the integral (increments + 1).
    m : ndarray, shape (k,)
        Cluster sizes (2 m < n_phase).

    Returns
    -------
    ndarray, shape (k,)
    """
    N, m = float(n_phase), np.asarray(m, dtype=float)
    white = (3.0 * (N - 1.0) / (2.0 * m) - 2.0 * (N - 2.0) / N) * 4.0 * m**2 / (4.0 * m**2 + 5.0)
    flicker = np.where(m == 1, 2.0 * (N - 2.0)**2 / (2.3 * N - 4.9),
                       5.0 * N**2 / (4.0 * m * (N + 3.0 * m)))
    walk = (N - 2.0) / (m * (N - 3.0)**2) * ((N - 1.0)**2 - 3.0 * m * (N - 1.0) + 4.0 * m**2)
    return np.minimum(np.minimum(white, flicker), walk)


def chi2_interval(adev, dof, confidence=CONFIDENCE):
    """The chi-square interval (lo, hi) of Allan deviations ``adev`` with ``dof`` degrees of freedom."""
    from scipy.stats import chi2

    tail = (1.0 - confidence) / 2.0
    lo = adev * np.sqrt(dof / chi2.ppf(1.0 - tail, dof))
    hi = adev * np.sqrt(dof / chi2.ppf(tail, dof))
    return lo, hi


def allan_deviation(increments, dt_s, per_decade=TAUS_PER_DECADE):
    """The overlapping Allan deviation of the rate whose increments are ``increments``.

    Parameters
    ----------
    increments : ndarray, shape (n,)
        Angle [rad] or velocity [m/s] increments over equal intervals.
    dt_s : float
        The interval [s].
    per_decade : int
        Cluster times per decade.

    Returns
    -------
    AllanCurve
        In rad/s (angle increments) or m/s^2 (velocity increments).
    """
    import allantools

    increments = np.asarray(increments, dtype=float)
    n = len(increments)
    m = cluster_sizes(n, per_decade)
    x = np.concatenate([[0.0], np.cumsum(increments)])
    # Phase data: the integral itself, so the rate is never formed by division.
    tau, adev, _, _ = allantools.oadev(x, rate=1.0 / dt_s, data_type="phase", taus=m * dt_s)
    m = np.round(tau / dt_s)
    tau = m * dt_s                # allantools returns m / rate, a few ulps off
    dof = equivalent_dof(n + 1, m)
    lo, hi = chi2_interval(adev, dof)
    return AllanCurve(tau, adev, lo, hi, dof, dt_s, n * dt_s)


def uniform_interval(t, what="IMU record"):
    """The common interval [s] of stamps ``t`` (n,), or an InputError naming the first odd row."""
    dt = np.diff(t)
    step = float(np.median(dt))
    odd = np.flatnonzero(np.abs(dt - step) > STAMP_TOLERANCE * step)
    if odd.size:
        k = odd[0] + 1
        raise InputError(f"{what}: stamps are not uniform at row {k} (interval "
                         f"{dt[odd[0]]:.6g} s, median {step:.6g} s); the Allan deviation needs "
                         f"equal intervals")
    return step


def imu_allan(imu, what="IMU record"):
    """The Allan deviation of each gyro and accelerometer axis of ``imu``.

    Parameters
    ----------
    imu : sinsalign.io.ImuRecord
        A static record (increments over uniform intervals; NaN rows are refused by
        ImuRecord itself).
    what : str
        How error messages name the record.

    Returns
    -------
    dict
        :data:`SERIES` name -> :class:`AllanCurve`; gyro in rad/s, accelerometer in m/s^2.

    Raises
    ------
    InputError
        Fewer than :data:`MIN_SAMPLES` samples, non-uniform stamps, or a series without
        noise (constant increments).
    """
    n = len(imu)
    if n < MIN_SAMPLES:
        raise InputError(f"{what} has {n} samples; the Allan deviation needs at least "
                         f"{MIN_SAMPLES}")
    # The first stamp ends an interval whose start is unknown: the intervals are the diffs.
    dt = uniform_interval(imu.t, what)
    data = np.hstack([imu.dtheta, imu.dv])
    curves = {}
    for i, name in enumerate(SERIES):
        curves[name] = allan_deviation(data[:, i], dt)
        # Constant increments (a dead or saturated channel) leave only the integral's
        # rounding, or nothing, to analyse.
        if np.ptp(data[:, i]) == 0 or not np.all(curves[name].adev > 0):
            raise InputError(f"{what}: {name} has no noise to analyse (its increments are "
                             f"constant or repeat exactly: a dead or saturated channel?)")
    return curves
