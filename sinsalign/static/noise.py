"""The noise a static record actually holds, and the covariance it gives a polynomial fit.

Public names
------------
walk_density
    Random-walk density and white variance of a signal, from its lag variances.
increment_noise
    Random walks (ARW, VRW) and white parts of a static record's gyros and accelerometers.
record_quantum
    The quantum of a record's increments (0 when they are not quantised).
fit_covariance
    Covariance of a least-squares fit's parameters under random-walk, integrated
    random-walk and white noise (the sandwich form, exact for the fit under that model).
base_motion_velocity
    Velocity jitter of the base [m/s], from a fixed-site mechanisation of the record.
mean_velocity_noise
    Noise of the filter-period mean of that velocity, per axis: the averaged
    measurement's R.

Notes
-----
A static record's velocity error (fixed-site mechanisation,
:func:`sinsalign.static.pi.static_velocity`) is, apart from its smooth bias-driven part,
a random walk of the velocity random walk ``vrw``, an integrated random walk
``g arw`` of the tilt that the angle random walk drives, and a bounded, white-like part:
the increments' quantisation and the base's jitter. Differences at lag ``L`` of such a
signal have the variance ``V(L) = c + q L`` (``c`` twice the white variance, ``q`` the
walk's density squared) as long as ``L`` is short against the record: a line fitted to
``V`` over several lags separates the two, and anything correlated over less than the
shortest lag (a van's sway at a few hertz) lands in ``c``, not in ``q``.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import uniform_filter1d

from sinsalign.errors import InputError

#: Lags [s] of the lag-variance fit: from the shortest (above a parked vehicle's sway
#: periods) to a fraction of the record, where the fitted polynomial starts to eat the walk.
MIN_LAG_S = 0.5
MAX_LAG_FRACTION = 1.0 / 30.0
N_LAGS = 10
#: Window of the moving average that separates base jitter from the velocity error [s].
JITTER_WINDOW_S = 0.2


def walk_density(x, dt_s):
    """Random-walk density squared ``q`` and white variance ``s2`` of each column of ``x``.

    Parameters
    ----------
    x : ndarray, shape (m,) or (m, k)
        Evenly sampled signal (a fit residual, a detrended angle) [any unit u].
    dt_s : float
        Sample interval [s].

    Returns
    -------
    q : ndarray, shape (k,)
        ``V(L) = 2 s2 + q L`` slope [u^2/s] (>= 0).
    s2 : ndarray, shape (k,)
        White (bounded) variance [u^2] (>= 0).
    """
    x = np.asarray(x, dtype=float).reshape(len(x), -1)
    lo = max(1, int(round(MIN_LAG_S / dt_s)))
    hi = max(lo + 2, int(len(x) * MAX_LAG_FRACTION))
    lags = np.unique(np.geomspace(lo, hi, N_LAGS).round().astype(int))
    V = np.array([np.mean((x[L:] - x[:-L]) ** 2, axis=0) for L in lags])
    A = np.column_stack([np.ones(len(lags)), lags * dt_s])
    q, c = np.zeros(x.shape[1]), np.zeros(x.shape[1])
    for j in range(x.shape[1]):
        # Each lag variance scatters in proportion to itself: weight the rows by 1 / V.
        w = 1.0 / np.maximum(V[:, j], np.finfo(float).tiny)
        c[j], q[j] = np.linalg.lstsq(A * w[:, None], V[:, j] * w, rcond=None)[0]
    # A walk-free signal can fit a slightly negative slope: then it is white, c its mean V.
    flat = q < 0.0
    q[flat], c[flat] = 0.0, np.mean(V[:, flat], axis=0)
    return q, np.maximum(c, 0.0) / 2.0


def increment_noise(imu):
    """Random-walk density squared and white variance of a static record's sensors.

    In the body frame a body at rest reads constant inputs (the Earth rate, gravity), so
    the cumulative increments minus their mean rate are the sensors' random walks (ARW,
    VRW) plus bounded parts (quantisation, sway); :func:`walk_density` separates them.
    Unlike a mechanised velocity, these carry no tilt-driven walk.

    Returns
    -------
    q_gyro, s2_gyro, q_accel, s2_accel : float
        Means over the three axes [rad^2/s], [rad^2], [m^2/s^3], [m^2/s^2].
    """
    dt = float(np.median(imu.dt))
    tau = imu.t - imu.t0
    out = []
    for x in (imu.dtheta, imu.dv):
        total = np.cumsum(x, axis=0)
        q, s2 = walk_density(total - np.outer(tau, total[-1] / tau[-1]), dt)
        out += [float(np.mean(q)), float(np.mean(s2))]
    return tuple(out)


def record_quantum(x, rel_tol=1e-3):
    """The quantum of increments (m, 3): the largest q with every value a multiple of q.

    Returns 0.0 when the values are not on a common grid (floats from a simulator or a
    reader of scaled rates). Checked per axis; the largest axis quantum is returned.

    Parameters
    ----------
    x : ndarray, shape (m, 3)
        Increments [rad or m/s].
    rel_tol : float
        Tolerance on ``x / q`` being whole, in quanta.
    """
    out = 0.0
    for col in np.asarray(x, dtype=float).T:
        steps = np.diff(np.unique(col))
        # Multiples of q computed in floating point differ by rounding (1e-16 relative)
        # where they should be equal; distinct multiples differ by at least q.
        steps = steps[steps > 1e-9 * np.max(np.abs(col))]
        if steps.size == 0:
            continue
        q = float(np.min(steps))
        ratio = col / q
        if np.max(np.abs(ratio - np.round(ratio))) > rel_tol:
            return 0.0
        out = max(out, q)
    return out


def fit_covariance(A, t_s, walk, iwalk, white):
    """Covariance of ``theta = A y`` for samples ``y`` at ``t_s`` holding three noises.

    ``y(t) = int_0^t dW_1 + int_0^t (t - s) dW_2 + e``, with ``dW_1``, ``dW_2`` white of
    densities squared ``walk``, ``iwalk`` and ``e`` white of variance ``white``. With
    ``S_k`` the sum of A's columns of the samples at or after interval k, the walk gives
    ``walk sum_k dt_k S_k S_k^T``; the integrated walk the same with the kernel
    ``sum_{i >= k} A_i (t_i - s)``, integrated exactly over each interval.

    Parameters
    ----------
    A : ndarray, shape (p, m)
        The fit's linear map from samples to parameters.
    t_s : ndarray, shape (m,)
        Sample times since the walks started (increasing, > 0) [s].
    walk, iwalk, white : float
        [u^2/s], [u^2/s^3], [u^2].

    Returns
    -------
    ndarray, shape (p, p)
    """
    t = np.asarray(t_s, dtype=float)
    dt = np.diff(t, prepend=0.0)
    mid = t - 0.5 * dt
    S = np.cumsum(A[:, ::-1], axis=1)[:, ::-1]
    St = np.cumsum((A * t)[:, ::-1], axis=1)[:, ::-1]
    K = St - S * mid
    # K is linear in s inside each interval: its midpoint value plus the slope's dt^3 / 12.
    return (walk * (S * dt) @ S.T + iwalk * ((K * dt) @ K.T + (S * dt**3 / 12.0) @ S.T)
            + white * A @ A.T)


def base_motion_velocity(imu, C_bn0, site, vrw_mps_rts, accel_quant_mps, gravity="j2"):
    """Velocity jitter of the base (engine vibration, people, wind) [m/s], from the record.

    The velocity of a fixed-site mechanisation (:func:`sinsalign.static.pi.static_velocity`:
    the position held, so no vertical channel to run free) minus its 0.2 s moving average
    holds the base's vibration plus the velocity random walk's own share ``vrw^2 w / 12``
    and the quantisation's ``q^2 / 12``; both are removed (the Kalman filter's R carries
    the quantisation itself). The first and last half windows, where the average is
    one-sided, are left out.

    Parameters
    ----------
    imu : ImuRecord
    C_bn0 : ndarray, shape (3, 3)
        Coarse attitude at the record start.
    site : tuple (lat [rad], lon [rad], h [m])
    vrw_mps_rts : float
        The sensor model's velocity random walk [(m/s)/sqrt(s)].
    accel_quant_mps : float
        Velocity quantum of the record [m/s] (0: none).
    gravity : {"j2", "somigliana"}

    Returns
    -------
    float
        rms velocity jitter per axis [m/s].
    """
    from sinsalign.static.pi import static_velocity

    _, V_n, _ = static_velocity(imu, *site, C_bn0, gravity)
    # An odd window is centred: an even one lags half a sample, and the velocity's slope
    # (g times the tilt error, growing with a poor gyro) would then read as jitter.
    n = max(3, int(round(JITTER_WINDOW_S / np.median(imu.dt))) | 1)
    residual = (V_n - uniform_filter1d(V_n, n, axis=0, mode="nearest"))[n:-n]
    jitter2 = float(np.mean(residual**2))
    own2 = vrw_mps_rts**2 * JITTER_WINDOW_S / 12.0 + accel_quant_mps**2 / 12.0
    return float(np.sqrt(max(0.0, jitter2 - own2)))


def mean_velocity_noise(imu, C_bn0, site, period_s, vrw_mps_rts, gravity="j2"):
    """Noise of the filter-period mean of the velocity error, per ENU axis [m/s], (3,).

    What the Kalman filter's averaged measurement
    (:func:`sinsalign.static.kf.fine_align` with ``measurement="average"``) sees besides
    its modelled errors: the quantisation and the base's jitter that survive a
    ``period_s`` boxcar. The fixed-site velocity (:func:`sinsalign.static.pi.static_velocity`)
    is averaged over each period and its smooth bias-driven part removed (a cubic, the
    identification's model); half the variance of successive differences is that noise
    plus the VRW's share ``vrw^2 T / 3`` (two adjacent T-means of a random walk differ
    with variance ``2 q T / 3``), which is removed: the filter carries the VRW itself.
    The vertical axis of a vehicle usually shakes more than the level ones; hence per axis.
    """
    from sinsalign.static.pi import static_velocity

    tau, V_n, _ = static_velocity(imu, *site, C_bn0, gravity)
    n = max(1, int(round(period_s / np.median(imu.dt))))
    k = (len(V_n) - 1) // n
    if k < 8:
        raise InputError(f"record too short for the measurement noise: {k} filter periods")
    mid = 0.5 * (V_n[1:] + V_n[:-1])[:k * n].reshape(k, n, 3).mean(axis=1)
    s = tau[1:][:k * n].reshape(k, n).mean(axis=1) / tau[-1]
    basis = np.column_stack([np.ones(k), s, s**2, s**3])
    res = mid - basis @ np.linalg.lstsq(basis, mid, rcond=None)[0]
    s2 = 0.5 * np.var(np.diff(res, axis=0), axis=0) - vrw_mps_rts**2 * n * float(
        np.median(imu.dt)) / 3.0
    return np.sqrt(np.maximum(s2, 0.0))
