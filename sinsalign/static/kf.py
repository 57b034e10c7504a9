"""Static-base fine alignment by a 12-state Kalman filter (course notes 7.2 (4), (7)).

State ``x = [dv_E, dv_N, dv_U, phi_E, phi_N, phi_U, eps_x, eps_y, eps_z,
nabla_x, nabla_y, nabla_z]`` with the dynamics of
:func:`sinsalign.errormodel.static_F` (``dv_N' = +g phi_E``, see DESIGN.md's
errata) and, on a base fixed to the Earth, the measurement ``z = v^n``: the
mechanised velocity *is* the velocity error.

Design
------
* **Closed loop in segments.** The strapdown is a vectorised batch
  integrator, so the record is mechanised in segments of ``segment_s``
  seconds. Inside a segment the filter runs open loop over its filter steps
  (the errors grow from small values for a few seconds only, far inside the
  linear regime); at the segment's end the estimated ``phi`` and ``dv`` are
  fed back into the start state of the next segment and zeroed, the bias
  estimates are subtracted from the next segments' increments, and the
  position is reset to the known site (the static model has no position
  states, so they must stay zero).
* **Time-varying F.** Each filter step uses the mechanised attitude averaged
  over that step, so a swaying base or a two-position turn is modelled.
  Phi and Q are discretised in a batch per segment
  (:func:`sinsalign.kalman.discretize`), or once and cached while the attitude
  stays within ``1e-4`` rad (a static base): the coupling blocks are then off
  by less than 1e-4 relative.
* **Forward-backward reprocessing** (``passes=3``, 5, ...): after the forward
  pass the same stored data are mechanised backwards in time (increments
  reversed and negated; the strapdown then runs with decreasing time stamps,
  so the Earth's rotation is handled by its inertial-frame formulation) and
  filtered with ``Phi = expm(-F T)``, starting from the forward pass's
  estimate and covariance; then forward again. The result is the last
  forward pass's attitude at the last sample. Reusing the data makes the
  filter's covariance somewhat optimistic for the noise-driven part; the
  unobservable bias part, which dominates on a static base, is unaffected.

Physical limit
--------------
With constant biases the static filter can only estimate ``-g phi_N +
nabla_E``, ``g phi_E + nabla_N`` and ``Omega cos L phi_U + eps_E``, so the
residual attitude error settles at::

    phi_E = -nabla_N / g,   phi_N = nabla_E / g,
    phi_U = tan L nabla_E / g - eps_E / (Omega_ie cos L)

(steady state of ``dv_E' = -g phi_N + nabla_E = 0``, ``dv_N' = g phi_E +
nabla_N = 0``, ``phi_E' = Omega sin L phi_N - Omega cos L phi_U - eps_E = 0``
with n-frame projections ``C_bn @ bias``); see :func:`physical_limit`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sinsalign import earth, kalman
from sinsalign.errormodel import static_F
from sinsalign.units import ARCMIN
from sinsalign.rotations import dcm_to_euler, rotvec_to_dcm
from sinsalign.static.priors import AlignmentPriors
from sinsalign.strapdown import NavSolution, strapdown

DV, PHI, EPS, NABLA = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12)
N_STATES = 12
#: Attitude spread [rad] below which one cached Phi, Q serves a whole segment.
_STATIC_TOL_RAD = 1e-4
#: Measurement-noise floor [m/s]: the mechanisation's rounding, far below any sensor's noise;
#: it keeps S invertible when a noise-free record meets a noise-free sensor model.
_SIGMA_Z_FLOOR_MPS = 1e-7
_H = np.hstack([np.eye(3), np.zeros((3, 9))])


@dataclass
class FineAlignment:
    """Result of :func:`fine_align`.

    Attributes
    ----------
    C_bn : ndarray, shape (3, 3)
        Attitude at the last sample of the record.
    P : ndarray, shape (12, 12)
        Final covariance of [dv, phi, eps_b, nabla_b] (the residual errors).
    gyro_bias, accel_bias : ndarray, shape (3,)
        Estimated b-frame biases [rad/s], [m/s^2].
    t : ndarray, shape (m,)
        Time of every filter step of every pass [s].
    x : ndarray, shape (m, 12)
        Estimates after each update: dv and phi of the mechanised solution
        (before feedback), biases as total estimates.
    sigma : ndarray, shape (m, 12)
        sqrt(diag P) after each update.
    C_bn_history : ndarray, shape (m, 3, 3)
        Corrected attitude at each filter step.
    nis : ndarray, shape (m,)
        Normalised innovation squared (chi-square, 3 dof).
    pass_index : ndarray, shape (m,)
        0 for the first forward pass, 1 for the backward pass, ...
    """

    C_bn: np.ndarray
    P: np.ndarray
    gyro_bias: np.ndarray
    accel_bias: np.ndarray
    t: np.ndarray
    x: np.ndarray
    sigma: np.ndarray
    C_bn_history: np.ndarray
    nis: np.ndarray
    pass_index: np.ndarray

    @property
    def sigma_phi_arcmin(self):
        """Final 1-sigma misalignment [E, N, U] [arcmin]."""
        return np.sqrt(np.diag(self.P)[PHI]) / ARCMIN

    @property
    def euler(self):
        """Pitch, roll, yaw at the last sample [rad]."""
        return dcm_to_euler(self.C_bn)


def _limit_matrix(lat, C_bn, g):
    """L (3 x 6) with ``phi_limit = L @ [eps_b, nabla_b]``."""
    L = np.zeros((3, 6))
    L[0, 3:] = -C_bn[1] / g
    L[1, 3:] = C_bn[0] / g
    L[2, 3:] = np.tan(lat) * C_bn[0] / g
    L[2, :3] = -C_bn[0] / (earth.OMEGA_IE * np.cos(lat))
    return L


def physical_limit(lat, C_bn, gyro_bias, accel_bias, g=None):
    """Attitude error a static alignment settles at with constant biases [rad].

    Parameters
    ----------
    lat : float
        Latitude [rad].
    C_bn : ndarray, shape (3, 3)
        Attitude (projects the b-frame biases onto ENU).
    gyro_bias, accel_bias : array_like, shape (3,)
        b-frame biases [rad/s], [m/s^2].
    g : float, optional
        Gravity [m/s^2]; Somigliana at h = 0 by default.

    Returns
    -------
    phi : ndarray, shape (3,)
        ``[-nabla_N / g, nabla_E / g, tan L nabla_E / g - eps_E / (Omega cos L)]``.
    """
    g = float(earth.gravity_somigliana(lat, 0.0)) if g is None else g
    return _limit_matrix(lat, np.asarray(C_bn, dtype=float), g) @ np.concatenate(
        [np.asarray(gyro_bias, dtype=float), np.asarray(accel_bias, dtype=float)])


def limit_deviation_sigma(P, lat, C_bn, g=None):
    """The filter's 1-sigma of ``phi - physical_limit(residual biases)`` [rad], shape (3,).

    The part of the attitude error the biases do not explain -- noise and
    unfinished convergence -- as the covariance P of [dv, phi, eps, nabla] sees it.
    """
    g = float(earth.gravity_somigliana(lat, 0.0)) if g is None else g
    a = np.zeros((3, N_STATES))
    a[:, PHI] = np.eye(3)
    a[:, 6:] = -_limit_matrix(lat, np.asarray(C_bn, dtype=float), g)
    return np.sqrt(np.einsum("ij,jk,ik->i", a, P, a))


def _step_mean_attitude(C_bn, bounds):
    """Trapezoidal mean of C_bn over each filter step; bounds are sample indices."""
    cum = np.concatenate([np.zeros((1, 3, 3)), np.cumsum(0.5 * (C_bn[1:] + C_bn[:-1]), axis=0)])
    return (cum[bounds[1:]] - cum[bounds[:-1]]) / np.diff(bounds)[:, None, None]


class _Discretizer:
    """Phi, Q for a segment's filter steps, with a cache for a static attitude."""

    def __init__(self, lat, g, GQG):
        self.lat, self.g, self.GQG = lat, g, GQG
        self.cache = {}

    def __call__(self, C_mean, T, sign):
        """Phi, Q stacks (m, 12, 12) for steps of length |T| (m,) and mean attitudes C_mean."""
        T = np.abs(T)
        if np.all(np.abs(T - T[0]) <= 1e-9 * T[0]):
            key = (sign, round(T[0], 9))
            hit = self.cache.get(key)
            if hit is None or not _within(C_mean, hit[0]):
                hit = self._single(C_mean[0], T[0], sign) if _within(C_mean, C_mean[0]) else None
                if hit is not None:
                    self.cache[key] = hit
            if hit is not None:
                shape = (len(T), N_STATES, N_STATES)
                return np.broadcast_to(hit[1], shape), np.broadcast_to(hit[2], shape)
        return kalman.discretize(sign * static_F(self.lat, C_mean, self.g), self.GQG, T)

    def _single(self, C_bn, T, sign):
        return (C_bn, *kalman.discretize(sign * static_F(self.lat, C_bn, self.g), self.GQG, T))


def _within(C_stack, C_ref):
    """True if every attitude of the stack is within _STATIC_TOL_RAD of C_ref."""
    cos = (np.einsum("kij,ij->k", C_stack, C_ref) - 1.0) / 2.0
    return bool(np.all(cos >= np.cos(_STATIC_TOL_RAD)))


def _segments(n_steps, n_seg):
    """Feedback segments (first step, end step) of 1, 2, 4, ... steps growing to n_seg.

    Feeding back early keeps the initial tilt error short-lived: a tilt phi
    left in the mechanisation for a whole segment adds the unmodelled
    second-order vertical error -g (phi_E^2 + phi_N^2) / 2 (0.5 ug at 3 arcmin),
    which vanishes at the feedback and would be mistaken for bias information.
    """
    start, length = 0, 1
    while start < n_steps:
        stop = min(start + length, n_steps)
        yield start, stop
        start, length = stop, min(2 * length, n_seg)


def _filter_pass(ts, dtheta, dv, site, state, est, P, n_per, n_seg, sign, disc, R):
    """One pass (forward sign=+1 or backward sign=-1) over the stored increments.

    ``ts`` (n+1,) are the sample times in the pass's direction and
    ``dtheta``, ``dv`` (n, 3) its increments (already reversed and negated for
    a backward pass). ``state`` = (v_n, C_bn) at ts[0]; ``est`` = total bias
    estimates (eps_b, nabla_b). Returns the state at ts[-1], est, P and the
    history arrays.
    """
    lat, lon, h, gravity = site
    n = len(dtheta)
    bounds = np.arange(0, n + 1, n_per)
    if bounds[-1] != n:
        bounds = np.append(bounds, n)
    v_n, C_bn = state
    eps, nabla = est
    dt = np.diff(ts)
    hist_t, hist_x, hist_s, hist_C, hist_nis = [], [], [], [], []
    x0 = np.zeros(N_STATES)
    for s0, s1 in _segments(len(bounds) - 1, n_seg):
        seg_b = bounds[s0:s1 + 1]
        a, b = seg_b[0], seg_b[-1]
        # The bias of a measured increment is bias * dt with the signed dt of this pass.
        dth = dtheta[a:b] - np.outer(dt[a:b], eps)
        dvc = dv[a:b] - np.outer(dt[a:b], nabla)
        init = NavSolution(ts[a], lat, lon, h, v_n, C_bn)
        nav = strapdown(ts[a + 1:b + 1], dth, dvc, init, gravity=gravity)
        local = seg_b - a
        Phi, Q = disc(_step_mean_attitude(nav.C_bn, local), np.diff(ts[seg_b]), sign)
        x = x0
        m = len(local) - 1
        xs = np.empty((m, N_STATES))
        ss = np.empty((m, N_STATES))
        nis = np.empty(m)
        for k in range(m):
            x, P = kalman.predict(x, P, Phi[k], Q[k])
            x, P, inn = kalman.update(x, P, nav.v_n[local[k + 1]], _H, R)
            xs[k] = x
            ss[k] = np.diag(P)
            nis[k] = inn.nis
        C_fb = rotvec_to_dcm(xs[:, PHI]) @ nav.C_bn[local[1:]]
        xs[:, EPS] += eps
        xs[:, NABLA] += nabla
        hist_t.append(ts[seg_b[1:]])
        hist_x.append(xs)
        hist_s.append(np.sqrt(ss))
        hist_C.append(C_fb)
        hist_nis.append(nis)
        # Feedback: C_true = exp([phi x]) C_est; the next segment starts error-free.
        C_bn = C_fb[-1]
        v_n = nav.v_n[-1] - x[DV]
        eps = eps + x[EPS]
        nabla = nabla + x[NABLA]
    history = tuple(np.concatenate(hh) for hh in (hist_t, hist_x, hist_s, hist_C, hist_nis))
    return (v_n, C_bn), (eps, nabla), P, history


def _check_inputs(t, dtheta, dv, lat, C_bn0, t0, filter_period_s, segment_s, passes):
    t = np.asarray(t, dtype=float)
    dtheta = np.asarray(dtheta, dtype=float)
    dv = np.asarray(dv, dtype=float)
    C_bn0 = np.asarray(C_bn0, dtype=float)
    if t.ndim != 1 or len(t) < 2:
        raise ValueError(f"t must be a 1-D array of at least 2 samples, got shape {t.shape}")
    if dtheta.shape != (len(t), 3) or dv.shape != (len(t), 3):
        raise ValueError(f"dtheta and dv must have shape ({len(t)}, 3), "
                         f"got {dtheta.shape} and {dv.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(dtheta)) and np.all(np.isfinite(dv))):
        raise ValueError("IMU data contain NaN or inf")
    if not np.all(np.diff(t) > 0):
        raise ValueError("IMU time stamps must increase")
    if not abs(lat) < np.pi / 2:
        raise ValueError(f"latitude must be inside (-90, 90) deg, got {np.degrees(lat)}")
    if C_bn0.shape != (3, 3) or not np.allclose(C_bn0 @ C_bn0.T, np.eye(3), atol=1e-6):
        raise ValueError("C_bn0 must be a 3 x 3 rotation matrix")
    if t0 is None:
        t0 = t[0] - (t[1] - t[0])
    if not t0 < t[0]:
        raise ValueError("t0 must precede the first time stamp")
    ts = np.concatenate([[t0], t])
    dt_imu = float(np.median(np.diff(ts)))
    if not np.isfinite(filter_period_s) or filter_period_s < 0.999 * dt_imu:
        raise ValueError(f"filter_period_s must be >= the IMU interval {dt_imu:g} s")
    if not np.isfinite(segment_s) or segment_s < filter_period_s:
        raise ValueError("segment_s must be >= filter_period_s")
    if int(passes) != passes or passes < 1 or passes % 2 == 0:
        raise ValueError(f"passes must be an odd positive integer, got {passes}")
    n_per = max(1, int(round(filter_period_s / dt_imu)))
    n_seg = max(1, int(round(segment_s / (n_per * dt_imu))))
    return ts, dtheta, dv, C_bn0, n_per, n_seg


def fine_align(t, dtheta, dv, lat, lon, h, C_bn0, priors, *, t0=None, filter_period_s=0.1,
               segment_s=5.0, passes=1, gravity="j2"):
    """Kalman fine alignment of a static (or swaying) base from a coarse attitude.

    Parameters
    ----------
    t : ndarray, shape (n,)
        End time of each IMU interval [s].
    dtheta, dv : ndarray, shape (n, 3)
        Angle [rad] and velocity [m/s] increments, b-frame (RFU).
    lat, lon, h : float
        Known position of the site [rad, rad, m].
    C_bn0 : ndarray, shape (3, 3)
        Coarse attitude at the start time ``t0``.
    priors : AlignmentPriors
        The filter's sensor model (e.g. ``AlignmentPriors.from_grade(grade)``).
    t0 : float, optional
        Start time of the record; by default one IMU interval before t[0].
    filter_period_s : float
        Filter period [s], rounded to a whole number of IMU intervals
        (from one IMU interval up to about 1 s).
    segment_s : float
        Length of the closed-loop feedback segments [s].
    passes : int
        1: forward only; 3: forward, backward, forward over the same data; 5, ...
    gravity : {"j2", "somigliana"}
        Gravity model of the mechanisation.

    Returns
    -------
    FineAlignment
    """
    ts, dtheta, dv, C_bn0, n_per, n_seg = _check_inputs(
        t, dtheta, dv, lat, C_bn0, t0, filter_period_s, segment_s, passes)
    if not isinstance(priors, AlignmentPriors):
        raise ValueError("priors must be an AlignmentPriors")
    g = float(earth.gravity_somigliana(lat, h))
    site = (lat, lon, h, gravity)
    disc = _Discretizer(lat, g, priors.GQG())
    R = np.eye(3) * (priors.sigma_z**2 + _SIGMA_Z_FLOOR_MPS**2)
    state, est, P = (np.zeros(3), C_bn0), (np.zeros(3), np.zeros(3)), priors.P0()
    reversed_data = (ts[::-1], -dtheta[::-1], -dv[::-1])
    histories = []
    for i in range(passes):
        data = (ts, dtheta, dv) if i % 2 == 0 else reversed_data
        state, est, P, hist = _filter_pass(*data, site, state, est, P, n_per, n_seg,
                                           1 if i % 2 == 0 else -1, disc, R)
        histories.append(hist)
    t_h, x_h, s_h, C_h, nis_h = (np.concatenate(parts) for parts in zip(*histories))
    pass_index = np.concatenate([np.full(len(hh[0]), i) for i, hh in enumerate(histories)])
    return FineAlignment(C_bn=state[1], P=P, gyro_bias=est[0], accel_bias=est[1], t=t_h,
                         x=x_h, sigma=s_h, C_bn_history=C_h, nis=nis_h, pass_index=pass_index)
