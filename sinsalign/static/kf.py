"""Static-base fine alignment by a 12-state Kalman filter (course notes 7.2 (4), (7)).

State ``x = [dv_E, dv_N, dv_U, phi_E, phi_N, phi_U, eps_x, eps_y, eps_z,
nabla_x, nabla_y, nabla_z]`` with the dynamics of
:func:`sinsalign.errormodel.static_F` (``dv_N' = +g phi_E``; conventions:
docs/conventions.md) and, on a base fixed to the Earth, the measurement ``z = v^n``: the
mechanised velocity *is* the velocity error.

Design
------
* **Closed loop in segments** (:func:`sinsalign.closed_loop.run_segments`). The
  strapdown is a vectorised batch integrator, so the record is mechanised in
  segments of ``segment_s`` seconds. Inside a segment the filter runs open loop
  over its filter steps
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
from sinsalign.closed_loop import epoch_bounds, run_segments, segment_spans, step_means
from sinsalign.errormodel import static_F
from sinsalign.errors import InputError
from sinsalign.io import ImuRecord
from sinsalign.units import ARCMIN
from sinsalign.rotations import dcm_to_euler
from sinsalign.static.priors import FILTER_PERIOD_S, MEASUREMENT_H, AlignmentPriors
from sinsalign.strapdown import NavSolution

DV, PHI, EPS, NABLA = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12)
N_STATES = 12
#: Attitude spread [rad] below which one cached Phi, Q serves a whole segment.
_STATIC_TOL_RAD = 1e-4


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


def limit_matrix(lat, C_bn, g):
    """L, shape (3, 6), with ``phi_limit = L @ [eps_b, nabla_b]`` (see :func:`physical_limit`)."""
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
    return limit_matrix(lat, np.asarray(C_bn, dtype=float), g) @ np.concatenate(
        [np.asarray(gyro_bias, dtype=float), np.asarray(accel_bias, dtype=float)])


def limit_deviation_sigma(P, lat, C_bn, g=None):
    """The filter's 1-sigma of ``phi - physical_limit(residual biases)`` [rad], shape (3,).

    The part of the attitude error the biases do not explain -- noise and
    unfinished convergence -- as the covariance P of [dv, phi, eps, nabla] sees it.
    """
    g = float(earth.gravity_somigliana(lat, 0.0)) if g is None else g
    a = np.zeros((3, N_STATES))
    a[:, PHI] = np.eye(3)
    a[:, 6:] = -limit_matrix(lat, np.asarray(C_bn, dtype=float), g)
    return np.sqrt(np.einsum("ij,jk,ik->i", a, P, a))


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


class _Pass:
    """One pass of the static filter as a :class:`sinsalign.closed_loop.SegmentModel`.

    ``ts`` (n+1,) are the sample times in the pass's direction and ``dtheta``, ``dv``
    (n, 3) its increments (already reversed and negated for a backward pass, ``sign``
    -1). The state is ``(v_n, C_bn, eps_b, nabla_b)``: the start velocity and attitude
    of the next segment and the total bias estimates.
    """

    phi = PHI

    def __init__(self, ts, dtheta, dv, site, sign, disc, R, average=False):
        self.ts, self.dtheta, self.dv = ts, dtheta, dv
        self.lat, self.lon, self.h, self.gravity = site
        self.sign, self.disc, self.R, self.average = sign, disc, R, average

    def start(self, state, a):
        # The position is reset to the known site: the static model has no position states.
        v_n, C_bn, eps, nabla = state
        init = NavSolution(self.ts[a], self.lat, self.lon, self.h, v_n, C_bn)
        return init, eps, nabla, None, None

    def chunk_s(self, a, b):
        return 60.0

    def system(self, state, nav, dth, dv, epochs):
        local = epochs - epochs[0]
        C_mean, T = step_means(nav.C_bn, local), np.diff(self.ts[epochs])
        Phi, Q = self.disc(C_mean, T, self.sign)
        m = len(local) - 1
        R = np.broadcast_to(self.R, (m, 3, 3))
        if not self.average:
            H = np.broadcast_to(MEASUREMENT_H, (m,) + MEASUREMENT_H.shape)
            return Phi, Q, nav.v_n[local[1:]], H, R
        # The step's mean velocity error is dv at the step's end less |T|/2 of its rate:
        # H = H0 - |T|/2 H0 F (F signed as the pass runs).
        F = self.sign * static_F(self.lat, C_mean, self.disc.g)
        H = MEASUREMENT_H - 0.5 * np.abs(T)[:, None, None] * (MEASUREMENT_H @ F)
        return Phi, Q, step_means(nav.v_n, local), H, R

    def feed_back(self, state, nav, epochs, x, steps):
        # C_true = exp([phi x]) C_est; the next segment starts error-free.
        _, _, eps, nabla = state
        xs = steps.x
        xs[:, EPS] += eps
        xs[:, NABLA] += nabla
        hist = (self.ts[epochs[1:]], xs, np.sqrt(steps.var), steps.C_bn, steps.nis)
        new = (nav.v_n[-1] - x[DV], steps.C_bn[-1], eps + x[EPS], nabla + x[NABLA])
        return new, np.zeros(N_STATES), hist


def _check_options(imu, lat, C_bn0, t0, filter_period_s, segment_s, passes):
    if not isinstance(imu, ImuRecord):
        raise TypeError("imu must be an ImuRecord")
    if not abs(lat) < np.pi / 2:
        raise InputError(f"latitude must be inside (-90, 90) deg, got {float(np.degrees(lat)):g}")
    C_bn0 = np.asarray(C_bn0, dtype=float)
    if C_bn0.shape != (3, 3) or not np.allclose(C_bn0 @ C_bn0.T, np.eye(3), atol=1e-6):
        raise ValueError("C_bn0 must be a 3 x 3 rotation matrix")
    t0 = imu.t0 if t0 is None else t0
    if not t0 < imu.t[0]:
        raise InputError("t0 must precede the first time stamp")
    ts = np.concatenate([[t0], imu.t])
    dt_imu = float(np.median(np.diff(ts)))
    if not np.isfinite(filter_period_s) or filter_period_s < 0.999 * dt_imu:
        raise InputError(f"filter_period_s must be >= the IMU interval {dt_imu:g} s")
    if not np.isfinite(segment_s) or segment_s < filter_period_s:
        raise InputError("segment_s must be >= filter_period_s")
    if int(passes) != passes or passes < 1 or passes % 2 == 0:
        raise InputError(f"passes must be an odd positive integer, got {passes}")
    n_per = max(1, int(round(filter_period_s / dt_imu)))
    n_seg = max(1, int(round(segment_s / (n_per * dt_imu))))
    return ts, C_bn0, n_per, n_seg


def fine_align(imu, lat, lon, h, C_bn0, priors, *, t0=None,
               filter_period_s=FILTER_PERIOD_S, segment_s=5.0, passes=1, gravity="j2",
               measurement="sample"):
    """Kalman fine alignment of a static (or swaying) base from a coarse attitude.

    The record is filtered in closed loop (:func:`sinsalign.closed_loop.run_segments`)
    over feedback segments of 1, 2, 4, ... filter steps growing to ``segment_s``:
    feeding back early keeps the initial tilt error short-lived (a tilt phi left in the
    mechanisation for a whole segment adds the unmodelled second-order vertical error
    ``-g (phi_E^2 + phi_N^2) / 2``, 0.5 ug at 3 arcmin, which vanishes at the feedback
    and would be mistaken for bias information).

    Parameters
    ----------
    imu : ImuRecord
        Angle [rad] and velocity [m/s] increments, b-frame (RFU).
    lat, lon, h : float
        Known position of the site [rad, rad, m].
    C_bn0 : ndarray, shape (3, 3)
        Coarse attitude at the start time ``t0``.
    priors : AlignmentPriors
        The filter's sensor model (e.g. ``AlignmentPriors.from_grade(grade)``).
    t0 : float, optional
        Start time of the record [s]; by default ``imu.t0`` (one IMU interval before
        the first time stamp).
    filter_period_s : float
        Filter period [s], rounded to a whole number of IMU intervals
        (from one IMU interval up to about 1 s).
    segment_s : float
        Length of the closed-loop feedback segments [s].
    passes : int
        1: forward only; 3: forward, backward, forward over the same data; 5, ...
    gravity : {"j2", "somigliana"}
        Gravity model of the mechanisation.
    measurement : {"sample", "average"}
        The velocity at each filter step's end, or its mean over the step. The mean
        rejects a vehicle's vibration above the filter rate (its boxcar has zeros at the
        multiples of 1 / period, where a sampled measurement aliases engine tones to
        slowly varying errors) and most of the quantisation; ``priors.sigma_z`` must then
        be the noise of that mean.

    Returns
    -------
    FineAlignment

    Raises
    ------
    InputError
        For a latitude outside (-90, 90) deg, a filter period shorter than the IMU
        interval, a segment shorter than the filter period, an even number of passes
        or a ``t0`` not before the first time stamp.
    """
    ts, C_bn0, n_per, n_seg = _check_options(imu, lat, C_bn0, t0, filter_period_s, segment_s,
                                             passes)
    if not isinstance(priors, AlignmentPriors):
        raise ValueError("priors must be an AlignmentPriors")
    g = float(earth.gravity_somigliana(lat, h))
    site = (lat, lon, h, gravity)
    disc = _Discretizer(lat, g, priors.GQG())
    R = priors.R()
    state, P = (np.zeros(3), C_bn0, np.zeros(3), np.zeros(3)), priors.P0()
    bounds = epoch_bounds(len(imu), n_per)
    spans = segment_spans(len(bounds) - 1, n_seg, grow=True)
    if measurement not in ("sample", "average"):
        raise InputError(f"measurement must be 'sample' or 'average', got {measurement!r}")
    average = measurement == "average"
    forward = _Pass(ts, imu.dtheta, imu.dv, site, 1, disc, R, average)
    backward = _Pass(ts[::-1], -imu.dtheta[::-1], -imu.dv[::-1], site, -1, disc, R, average)
    histories = []
    for i in range(passes):
        state, _, P, hist = run_segments(forward if i % 2 == 0 else backward, bounds, spans,
                                         state, np.zeros(N_STATES), P)
        histories.append(tuple(np.concatenate(h) for h in zip(*hist)))
    t_h, x_h, s_h, C_h, nis_h = (np.concatenate(parts) for parts in zip(*histories))
    pass_index = np.concatenate([np.full(len(hh[0]), i) for i, hh in enumerate(histories)])
    return FineAlignment(C_bn=state[1], P=P, gyro_bias=state[2], accel_bias=state[3], t=t_h,
                         x=x_h, sigma=s_h, C_bn_history=C_h, nis=nis_h, pass_index=pass_index)
