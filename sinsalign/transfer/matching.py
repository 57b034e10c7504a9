"""Measurement models of transfer alignment: every matching scheme's z, H and R.

Frames and errors (DESIGN.md): master m, slave s, ENU n. The truth is
``C_sn = C_mn C_sm`` with ``C_sm = exp([a x])``, ``a = mu + theta`` (mounting
misalignment plus flexure, master-body axes). The slave SINS computes
``C_sn_hat = exp(-[phi x]) C_sn``; the master's computed quantities are taken as
true, their errors go into R. The filter keeps a running estimate
``C_sm_hat = exp([mu_hat x])`` (fed back like the sensor biases); the models
here are written for the residual ``da`` in ``C_sm = C_sm_hat exp([da x])``
(slave axes), which the filter maps to its master-axis states
(:func:`sinsalign.transfer` notes: ``da = C_ms_hat (d_mu + theta)``).

The slave's reference from the master (lever arm r, master-body axes):

* position  ``p_s = p_m + C_mn r`` (converted to latitude / longitude offsets);
* velocity  ``v_s = v_m + C_mn (omega_em^m x r)`` with
  ``omega_em^m = omega_im^m - C_nm omega_ie^n`` (the time derivative of the
  Earth-fixed offset ``C_me r``; the transport rate is part of omega_em);
* attitude  ``C_ref = C_mn C_sm_hat``.

The flexure also displaces the slave from ``r``, by ``d = k (theta x r)`` (``k`` the
span factor of :class:`sinsalign.transfer.FlexureModel`, 0.75 for the testbed's
uniformly loaded cantilever), so the true slave is at ``p_m + C_mn (r + d)`` moving at
``v_m + C_mn (omega x (r + d) + d_dot)``. The reference leaves ``d`` out; the
position and velocity rows carry it as ``-k C_mn [r x] theta`` and
``-k C_mn ([r x] theta_dot + [omega x][r x] theta)`` (:func:`displacement_jacobians`),
on the flexure states where the filter has them, otherwise in R.

Measurements (``z = computed slave - reference``) and their linearisation:

position
    ``z = [L_s - L_ref, lambda_s - lambda_ref]`` = ``[dL, dlambda] + D C_mn d``
    (``D`` the north / east metres to latitude / longitude; the vertical is held by
    the height reset of the filter, see transfer.py).
velocity
    ``z = v_s_hat - v_ref = dv + C_mn (omega x d + d_dot)``.
attitude-matrix
    ``C_ref^T C_sn_hat = C_ref^T (I - [phi x]) C_ref (I + [da x])`` so
    ``z = log(C_ref^T C_sn_hat) = -C_ref^T phi + da`` (slave-body axes).
    H is evaluated at the master-derived ``C_ref``, not at the slave's own
    ``C_sn_hat``: both agree to first order, but only ``C_ref`` keeps the
    exactly unobservable direction (``phi = C_mn da`` gives ``z = 0`` whatever
    the motion) unobservable in the model; ``C_sn_hat`` would let the
    second-order difference ``[da x] phi`` pass for information.
attitude (Euler-angle difference)
    With ``C_sn_hat = (I - [e x]) C_ref``, ``e = phi - C_ref da``, and the n-frame
    small rotation ``-e = M [d_pitch, d_roll, d_yaw]`` of
    ``C = Rz(yaw) Rx(pitch) Ry(roll)`` (the columns of M are the n-frame
    axes of the pitch, roll and yaw rotations: ``Rz e_x``, ``Rz Rx e_y``, ``e_z``)::

        M = [[cos y, -sin y cos p, 0], [sin y, cos y cos p, 0], [0, sin p, 1]]
        M^-1 = [[cos y, sin y, 0],
                [-sin y / cos p, cos y / cos p, 0],
                [tan p sin y, -tan p cos y, 1]]

    with ``cos p = sqrt(1 - T32^2)``, ``cos y = T22 / cos p``,
    ``sin y = -T12 / cos p``. So ``z = -M^-1 phi + M^-1 C_ref da`` (singular at
    pitch +-90 deg; M^-1 evaluated at C_ref).
angular-rate
    ``omega_is^s = C_ms omega_im^m + theta_dot``, ``C_ms = (I - [da x]) C_ms_hat``:
    ``z = omega_s - C_ms_hat omega_m = [omega x] da + theta_dot + eps + K_g omega_s``,
    from the increments summed over the window (observable only with rotation);
    ``K_g = S_g + M_g`` are the slave gyros' residual scale-factor and
    non-orthogonality errors, ``K omega = kron(I, omega^T) vec(K)`` (row-major vec).
acceleration
    ``f_s = C_ms f_lev``, ``f_lev = f_m + omega_dot x r + omega x (omega x r)``
    (``omega = omega_im^m``): ``z = f_s - C_ms_hat f_lev = [f x] da + nabla + K_a f_s``;
    over a window ``int omega_dot x r dt = (omega_end - omega_start) x r``.

Windows: a measurement is formed either by averaging over the filter period
(samples / increments of ``(t_{k-1}, t_k]``) or by sampling its end (the last
sample, or the last IMU increment). An averaged measurement refers to the
state at the window's mean time, a lag ``tau`` before the filter epoch; each
row reports its lag so the filter uses ``H (I - F tau)``.

R collects what the state does not model: master errors (``sigma_*`` of
:class:`MatchNoise`), the white sensor noise of both IMUs averaged over the
window (rate and specific-force schemes), the master gyro noise that the
lever-arm term ``(omega_end - omega_start) x r`` carries into the specific-force
reference and, when flexure is treated as measurement noise, its
white-equivalent variance (angles; the displacement in position rows) or its
variance (rates; the displacement rate in velocity rows, that of its mean over the
window's samples, :func:`mean_gm2_rate_var`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sinsalign import earth
from sinsalign.vibration import Vibration
from sinsalign.rotations import dcm_to_euler, dcm_to_rotvec, skew

COMPONENTS = ("position", "velocity", "angular-rate", "acceleration", "attitude",
              "attitude-matrix")
SCHEMES = COMPONENTS + ("velocity+attitude", "velocity+angular-rate",
                        "velocity+attitude-matrix")
#: Components that need the mounting misalignment in the state.
NEEDS_MU = frozenset({"angular-rate", "acceleration", "attitude", "attitude-matrix"})
#: Rows of each component.
SIZE = {"position": 2, "velocity": 3, "angular-rate": 3, "acceleration": 3, "attitude": 3,
        "attitude-matrix": 3}


def parse_scheme(name):
    """The components of a matching scheme name, e.g. ``("velocity", "attitude")``.

    Raises
    ------
    ValueError
        For a name not in :data:`SCHEMES`.
    """
    if name not in SCHEMES:
        raise ValueError(f"unknown matching scheme {name!r}; use one of {', '.join(SCHEMES)}")
    return tuple(name.split("+"))


class MatchNoise(NamedTuple):
    """Measurement-noise sources (1 sigma, SI).

    Attributes
    ----------
    sigma_pos_m, sigma_v_mps : float
        Master position [m] and velocity [m/s] error (plus lever-arm error).
    sigma_att_rad : float
        Master attitude error per axis [rad].
    sigma_rate_rad_s, sigma_f_mps2 : float
        Extra rate [rad/s] and specific-force [m/s^2] noise (vibration).
    arw, vrw : float
        Combined white noise of both IMUs [rad/sqrt(s)], [(m/s)/sqrt(s)].
    flex_var_rad2 : ndarray, shape (3,)
        White-equivalent flexure-angle variance per filter period [rad^2]
        (zeros when flexure is modelled as states or absent).
    flex_rate_var : ndarray, shape (3,)
        Variance of the flexure rate [rad^2/s^2] (zeros likewise).
    master_arw : float
        Master angle random walk alone [rad/sqrt(s)] (the lever-arm reference's noise).
    flex_sigma_rad, flex_beta : ndarray, shape (3,)
        Stationary std [rad] and damping rate [1/s] of the flexure treated as noise
        (zeros when it is modelled as states or absent): the displacement's statistics.
    state_flex_sigma_rad, state_flex_beta : ndarray, shape (3,)
        The same of the flexure modelled as states (zeros otherwise): the acceleration
        rows' link to theta, theta_dot (:func:`gm2_accel_projection`).
    vibration : Vibration, optional
        The slave's own vibration relative to the master (wing modes, broadband).
    master_vibration : Vibration, optional
        Airframe vibration shared rigidly by both IMUs (only its effect on the sampled
        lever-arm term of the specific-force reference is left).
    """

    sigma_pos_m: float
    sigma_v_mps: float
    sigma_att_rad: float
    sigma_rate_rad_s: float
    sigma_f_mps2: float
    arw: float
    vrw: float
    flex_var_rad2: np.ndarray
    flex_rate_var: np.ndarray
    master_arw: float = 0.0
    flex_sigma_rad: np.ndarray = np.zeros(3)
    flex_beta: np.ndarray = np.zeros(3)
    state_flex_sigma_rad: np.ndarray = np.zeros(3)
    state_flex_beta: np.ndarray = np.zeros(3)
    vibration: Vibration | None = None
    master_vibration: Vibration | None = None


class SegmentData(NamedTuple):
    """What the measurements of one segment are made of (local sample indices 0..n).

    Attributes
    ----------
    lat, lon, v_n, C_sn : slave mechanisation at the samples, shapes (n+1,), (n+1, 3), (n+1, 3, 3)
    lat_ref, lon_ref, h_ref, v_ref : master reference of the slave (lever arm applied)
    C_mn : ndarray, shape (n+1, 3, 3)
        Master attitude.
    omega_m : ndarray, shape (n+1, 3)
        Master inertial rate at the samples [rad/s].
    dtheta_s, dv_s, dtheta_m, dv_m : ndarray, shape (n, 3)
        Slave (bias-compensated) and master increments ending at samples 1..n.
    dt : ndarray, shape (n,)
        Increment intervals [s].
    C_sm_hat : ndarray, shape (3, 3)
        Current mounting estimate ``exp([mu_hat x])``.
    lever_arm : ndarray, shape (3,)
        r [m], master-body axes.
    span_factor : float
        k of the flexure displacement ``d = k (theta x r)`` (0: rigid).
    """

    lat: np.ndarray
    lon: np.ndarray
    v_n: np.ndarray
    C_sn: np.ndarray
    lat_ref: np.ndarray
    lon_ref: np.ndarray
    h_ref: np.ndarray
    v_ref: np.ndarray
    C_mn: np.ndarray
    omega_m: np.ndarray
    dtheta_s: np.ndarray
    dv_s: np.ndarray
    dtheta_m: np.ndarray
    dv_m: np.ndarray
    dt: np.ndarray
    C_sm_hat: np.ndarray
    lever_arm: np.ndarray
    span_factor: float = 0.0


class Measurement(NamedTuple):
    """One component's measurements over m windows.

    Attributes
    ----------
    z : ndarray, shape (m, p)
    blocks : dict
        State group (``phi, dv, pos, eps, nabla, a, theta, theta_dot, kg, ka``) -> H block
        (m, p, k); ``a`` multiplies both the residual mu and the flexure angle (slave
        axes), ``theta`` the flexure angle alone (master axes, the displacement), ``kg`` /
        ``ka`` the row-major 9-vectors of the slave gyro / accelerometer matrices ``S + M``.
    R : ndarray, shape (m, p, p)
    lag : ndarray, shape (m,)
        Time from the window's mean to the filter epoch [s].
    """

    z: np.ndarray
    blocks: dict
    R: np.ndarray
    lag: np.ndarray


def _mean_samples(q, w0, w1):
    """Mean of q over samples w0+1..w1 of each window (q has a leading sample axis)."""
    cum = np.concatenate([np.zeros((1,) + q.shape[1:]), np.cumsum(q, axis=0)])
    n = (w1 - w0).reshape((-1,) + (1,) * (q.ndim - 1))
    return (cum[w1 + 1] - cum[w0 + 1]) / n


def _sum_increments(q, w0, w1):
    """Sum of per-interval q over the intervals ending at samples w0+1..w1."""
    cum = np.concatenate([np.zeros((1,) + q.shape[1:]), np.cumsum(q, axis=0)])
    return cum[w1] - cum[w0]


def _sample_lag(seg, w0, w1):
    cum_t = np.concatenate([[0.0], np.cumsum(seg.dt)])
    return cum_t[w1] - _mean_samples(cum_t, w0, w1)


def _increment_lag(seg, w0, w1):
    return 0.5 * _sum_increments(seg.dt, w0, w1)


def _eye(m, p):
    return np.broadcast_to(np.eye(p), (m, p, p))


def displacement_jacobians(C_mn, omega, r, k):
    """n-frame displacement ``C_mn d`` and its rate per flexure angle and rate.

    With ``d = k (theta x r) = -k [r x] theta``:
    ``C_mn d = G_theta_pos theta`` and
    ``C_mn (omega x d + d_dot) = G_theta theta + G_theta_dot theta_dot``.

    Parameters
    ----------
    C_mn : ndarray, shape (..., 3, 3)
    omega : ndarray, shape (..., 3)
        Master body rate [rad/s] (inertial; the Earth rate's part, 1e-4 of a
        wing rock's, is left out).
    r : ndarray, shape (3,)
        Lever arm [m].
    k : float
        Span factor.

    Returns
    -------
    G_theta_pos, G_theta, G_theta_dot : ndarray, shape (..., 3, 3)
        [m/rad], [m/s/rad], [m/rad].
    """
    S_r = -k * skew(r)
    G_pos = C_mn @ S_r
    return G_pos, C_mn @ skew(omega) @ S_r, G_pos


def mean_gm2_rate_var(sigma, beta, n, dt):
    """Variance of the mean of n consecutive samples of a 2nd-order Gauss-Markov rate.

    ``theta_dot`` has the autocovariance ``sigma^2 beta^2 exp(-beta l) (1 - beta l)``,
    so the mean of n samples spaced dt has the variance
    ``sum_{|j| < n} (n - |j|) R(j dt) / n^2``: ``(beta sigma)^2`` for one sample,
    ``~ 2 sigma^2 / T^2`` for a window ``T = n dt >> 1 / beta``.

    Parameters
    ----------
    sigma, beta : ndarray, shape (3,)
    n : ndarray of int, shape (m,)
    dt : ndarray, shape (m,)
        Sample spacing of each window [s].

    Returns
    -------
    ndarray, shape (m, 3)
    """
    j = np.arange(np.max(n))
    weight = np.clip(n[:, None] - j, 0, None) * np.where(j == 0, 1.0, 2.0)   # (m, L)
    x = beta * (j[None, :, None] * dt[:, None, None])                      # (m, L, 3)
    R = (sigma * beta) ** 2 * np.exp(-x) * (1.0 - x)
    return np.einsum("ml,mli->mi", weight, R) / n[:, None] ** 2


def _window_spacing(seg, w0, w1):
    """Number of samples (m,) and mean sample spacing (m,) [s] of each window."""
    n = w1 - w0
    return n, _sum_increments(seg.dt, w0, w1) / n


def _vib_sample_var(seg, w0, w1, vibration, what):
    """Window-mean (of samples) variance (m,) of the vibration's angle or velocity."""
    if vibration is None:
        return np.zeros(len(w1))
    n, dt = _window_spacing(seg, w0, w1)
    return getattr(vibration, what)(n, dt)


def _vib_increment_var(T, vibration, what):
    """Window-mean (of increments over T) variance (m,) of the vibration's rate or accel."""
    return np.zeros(len(T)) if vibration is None else getattr(vibration, what)(T)


def _sandwich(G, var):
    """``G diag(var) G^T`` for G (m, p, 3) and var (3,) or (m, 3)."""
    var = np.asarray(var)
    return (G * var[..., None, :]) @ np.swapaxes(G, -1, -2)


def _displacement(seg, w0, w1):
    """Window means of the displacement Jacobians (see :func:`displacement_jacobians`)."""
    G = displacement_jacobians(seg.C_mn, seg.omega_m, seg.lever_arm, seg.span_factor)
    return tuple(_mean_samples(g, w0, w1) for g in G)


def position(seg, w0, w1, noise):
    """Horizontal position matching: ``z = [dL, dlambda] + D C_mn d`` [rad]."""
    d = np.column_stack([seg.lat - seg.lat_ref, seg.lon - seg.lon_ref])
    z = _mean_samples(d, w0, w1)
    lat = seg.lat_ref[w1]
    R_M, R_N = earth.radii(lat)
    h = seg.h_ref[w1]
    # [dL, dlambda] per metre north / east
    to_rad = np.column_stack([1.0 / (R_M + h), 1.0 / ((R_N + h) * np.cos(lat))])
    var = (noise.sigma_pos_m * to_rad) ** 2
    G = _displacement(seg, w0, w1)[0][:, [1, 0], :] * to_rad[:, :, None]
    R = var[:, :, None] * np.eye(2) + _sandwich(G, noise.flex_var_rad2)
    return Measurement(z, {"pos": _eye(len(z), 2), "theta": G}, R, _sample_lag(seg, w0, w1))


def velocity(seg, w0, w1, noise):
    """Velocity matching with lever-arm compensation: ``z = dv + C_mn (omega x d + d_dot)``."""
    z = _mean_samples(seg.v_n - seg.v_ref, w0, w1)
    _, G, G_dot = _displacement(seg, w0, w1)
    n, dt = _window_spacing(seg, w0, w1)
    rate_var = mean_gm2_rate_var(noise.flex_sigma_rad, noise.flex_beta, n, dt)
    vib = _vib_sample_var(seg, w0, w1, noise.vibration, "velocity_var")
    R = (_eye(len(z), 3) * (noise.sigma_v_mps**2 + vib)[:, None, None]
         + _sandwich(G_dot, rate_var) + _sandwich(G, noise.flex_sigma_rad**2))
    return Measurement(z, {"dv": _eye(len(z), 3), "theta": G, "theta_dot": G_dot}, R,
                       _sample_lag(seg, w0, w1))


def attitude_matrix(seg, w0, w1, noise):
    """DCM matching: ``z = log(C_ref^T C_sn_hat) = -C_ref^T phi + da`` [rad, body axes]."""
    C_ref = seg.C_mn @ seg.C_sm_hat
    z = _mean_samples(dcm_to_rotvec(np.swapaxes(C_ref, -1, -2) @ seg.C_sn), w0, w1)
    H_phi = -_mean_samples(np.swapaxes(C_ref, -1, -2), w0, w1)
    m = len(z)
    vib = _vib_sample_var(seg, w0, w1, noise.vibration, "angle_var")
    R = (_eye(m, 3) * (noise.sigma_att_rad**2 + vib)[:, None, None]
         + noise.flex_var_rad2[:, None] * np.eye(3))
    return Measurement(z, {"phi": H_phi, "a": _eye(m, 3)}, R, _sample_lag(seg, w0, w1))


def euler_jacobian(C_bn):
    """``M^-1``: Euler-angle errors [pitch, roll, yaw] of ``(I - [e x]) C_bn`` are ``-M^-1 e``.

    Parameters
    ----------
    C_bn : ndarray, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    T12, T22, T32 = C_bn[..., 0, 1], C_bn[..., 1, 1], C_bn[..., 2, 1]
    cp = np.sqrt(1.0 - T32**2)
    cy, sy, tp = T22 / cp, -T12 / cp, T32 / cp
    z, o = np.zeros_like(cp), np.ones_like(cp)
    return np.stack([np.stack([cy, sy, z], -1),
                     np.stack([-sy / cp, cy / cp, z], -1),
                     np.stack([tp * sy, -tp * cy, o], -1)], axis=-2)


def _wrap(angle):
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def attitude(seg, w0, w1, noise):
    """Euler-angle matching: ``z = euler(C_sn_hat) - euler(C_ref) = -M^-1 phi + M^-1 C_ref da``."""
    C_ref = seg.C_mn @ seg.C_sm_hat
    d = _wrap(np.stack(dcm_to_euler(seg.C_sn), -1) - np.stack(dcm_to_euler(C_ref), -1))
    Minv = euler_jacobian(C_ref)
    A = Minv @ C_ref
    z = _mean_samples(d, w0, w1)
    H_phi = -_mean_samples(Minv, w0, w1)
    H_a = _mean_samples(A, w0, w1)
    # Isotropic master attitude noise and body-axis flexure noise, mapped to Euler angles.
    Rs = (noise.sigma_att_rad**2 * Minv @ np.swapaxes(Minv, -1, -2)
          + (A * noise.flex_var_rad2) @ np.swapaxes(A, -1, -2))
    # The vibration angle is isotropic, so C_ref drops out: M^-1 M^-T var.
    vib = _vib_sample_var(seg, w0, w1, noise.vibration, "angle_var")
    R = Rs[w1] + vib[:, None, None] * (Minv @ np.swapaxes(Minv, -1, -2))[w1]
    return Measurement(z, {"phi": H_phi, "a": H_a}, R, _sample_lag(seg, w0, w1))


def _window_increment_noise(seg, w0, w1, white, extra_var):
    T = _sum_increments(seg.dt, w0, w1)
    return (white**2 / T)[:, None, None] * np.eye(3) + extra_var * np.eye(3), T


def scale_block(u):
    """``K u = scale_block(u) vec(K)`` for row-major vec(K): ``kron(I, u^T)``, shape (..., 3, 9)."""
    u = np.asarray(u, dtype=float)
    out = np.zeros(u.shape[:-1] + (3, 9))
    for i in range(3):
        out[..., i, 3 * i:3 * i + 3] = u
    return out


def _flex_angle_noise(omega_or_f, var):
    """Covariance of [w x] theta for white-equivalent flexure variance var (3,)."""
    S = skew(omega_or_f)
    return (S * var) @ np.swapaxes(S, -1, -2)


def angular_rate(seg, w0, w1, noise):
    """Rate matching: ``z = omega_s - C_ms_hat omega_m = [omega x] da + theta_dot + eps + K w``."""
    C_ms = seg.C_sm_hat.T
    R, T = _window_increment_noise(seg, w0, w1, noise.arw, noise.sigma_rate_rad_s**2)
    w_m = _sum_increments(seg.dtheta_m, w0, w1) @ C_ms.T / T[:, None]
    w_s = _sum_increments(seg.dtheta_s, w0, w1) / T[:, None]
    z = w_s - w_m
    R = (R + noise.flex_rate_var * np.eye(3) + _flex_angle_noise(w_m, noise.flex_var_rad2)
         + _vibration_noise(seg, w0, w1, noise.vibration, w_m, T, "rate_var"))
    m = len(z)
    blocks = {"a": skew(w_m), "theta_dot": _eye(m, 3), "eps": _eye(m, 3),
              "kg": scale_block(w_s)}
    return Measurement(z, blocks, R, _increment_lag(seg, w0, w1))


def _lever_arm_dv(seg, w0, w1):
    """int (omega_dot x r + omega x (omega x r)) dt over each window [m/s], master axes."""
    r = seg.lever_arm
    dth = seg.dtheta_m
    centripetal = np.cross(dth, np.cross(dth, r)) / seg.dt[:, None]
    return (np.cross(seg.omega_m[w1] - seg.omega_m[w0], r)
            + _sum_increments(centripetal, w0, w1))


#: Autocorrelation of the fourth-order rate stencil ``(-1, 7, 7, -1) / 12`` at lags 0..3.
_STENCIL_AUTOCORR = np.array([100.0, 35.0, -14.0, 1.0]) / 144.0


def _lever_arm_rate_noise(seg, w0, w1, master_arw):
    """Covariance (m, 3, 3) of ``(omega_end - omega_start) x r / T`` from master gyro noise.

    The sample rates are stencils of interval rates with white noise of variance
    ``arw^2 / dt``; two samples ``l`` intervals apart differ by noise of variance
    ``2 (c(0) - c(l)) arw^2 / dt`` (c the stencil's autocorrelation, 0 beyond lag 3).
    """
    lag = w1 - w0
    c = np.where(lag < 4, _STENCIL_AUTOCORR[np.minimum(lag, 3)], 0.0)
    T = _sum_increments(seg.dt, w0, w1)
    var = 2.0 * (_STENCIL_AUTOCORR[0] - c) * master_arw**2 * lag / T**3
    r = seg.lever_arm
    return var[:, None, None] * (r @ r * np.eye(3) - np.outer(r, r))


def acceleration(seg, w0, w1, noise):
    """Specific-force matching: ``z = f_s - C_ms_hat f_lev = [f x] da + nabla + K_a f_s``."""
    C_ms = seg.C_sm_hat.T
    R, T = _window_increment_noise(seg, w0, w1, noise.vrw, noise.sigma_f_mps2**2)
    dv_lev = _sum_increments(seg.dv_m, w0, w1) + _lever_arm_dv(seg, w0, w1)
    f = dv_lev @ C_ms.T / T[:, None]
    f_s = _sum_increments(seg.dv_s, w0, w1) / T[:, None]
    z = f_s - f
    flex_blocks, R_flex = _flexure_acceleration(seg, w0, w1, noise, T)
    R = (R + _flex_angle_noise(f, noise.flex_var_rad2) + R_flex
         + C_ms @ _lever_arm_rate_noise(seg, w0, w1, noise.master_arw) @ C_ms.T
         + _vibration_noise(seg, w0, w1, noise.vibration, f, T, "accel_var")
         + C_ms @ _master_vibration_noise(seg, w0, w1, noise.master_vibration, T) @ C_ms.T)
    blocks = {"a": skew(f), "nabla": _eye(len(z), 3), "ka": scale_block(f_s), **flex_blocks}
    return Measurement(z, blocks, R, _increment_lag(seg, w0, w1))


def _vibration_noise(seg, w0, w1, vibration, u, T, what):
    """R (m, 3, 3) of the slave's vibration in rate / specific-force rows.

    The rate (``what="rate_var"``) or acceleration (``"accel_var"``) averaged over the
    window, plus the vibration angle's ``[u x] theta_vib`` (u the reference rate or
    specific force), both isotropic.
    """
    direct = _vib_increment_var(T, vibration, what)
    angle = _vib_sample_var(seg, w0, w1, vibration, "angle_var")
    S = skew(u)
    return (direct[:, None, None] * np.eye(3)
            + angle[:, None, None] * (S @ np.swapaxes(S, -1, -2)))


def _master_vibration_noise(seg, w0, w1, vibration, T):
    """Covariance (m, 3, 3), master axes, of the sampled ``(omega_end - omega_start) x r / T``
    under the airframe vibration (:meth:`Vibration.lever_arm_rate_diff_var`)."""
    if vibration is None:
        return np.zeros((len(T), 3, 3))
    _, dt = _window_spacing(seg, w0, w1)
    var = vibration.lever_arm_rate_diff_var(T, dt) / T**2
    r = seg.lever_arm
    return var[:, None, None] * (r @ r * np.eye(3) - np.outer(r, r))


def _flexure_acceleration(seg, w0, w1, noise, T):
    """Blocks and R of the flexure displacement's acceleration in specific-force rows.

    The slave at ``r + d``, ``d = k (theta x r) = G theta``, feels the extra specific force
    ``d_ddot + 2 omega x d_dot`` (``omega x (omega x d)``, ``omega_dot x d``: under 1 %);
    averaged over the window, ``d_ddot`` gives ``G (theta_dot(e) - theta_dot(s)) / T``
    (:func:`gm2_rate_increment_var`) and the Coriolis term ``2 [omega x] G`` times the
    window-mean rate (:func:`mean_gm2_rate_var`; the two are uncorrelated by time
    symmetry). Flexure as noise puts both in R; as states, ``d_ddot`` is regressed on
    theta, theta_dot at the epoch (``*_epoch`` blocks, :func:`gm2_accel_projection`) with
    the rest in R, and the Coriolis term is a ``theta_dot`` block.
    """
    C_ms = seg.C_sm_hat.T
    CG = C_ms @ (-seg.span_factor * skew(seg.lever_arm))
    n, dt = _window_spacing(seg, w0, w1)
    Gc = 2.0 * C_ms @ skew(_mean_samples(seg.omega_m, w0, w1)) @ (C_ms.T @ CG)
    R = (_sandwich(np.broadcast_to(CG, (len(T), 3, 3)),
                   gm2_rate_increment_var(noise.flex_sigma_rad, noise.flex_beta, T))
         + _sandwich(Gc, mean_gm2_rate_var(noise.flex_sigma_rad, noise.flex_beta, n, dt)))
    a_th, a_rate, var_nu = gm2_accel_projection(noise.state_flex_sigma_rad,
                                                noise.state_flex_beta, T)
    blocks = {"theta_epoch": CG * a_th[:, None, :], "theta_dot_epoch": CG * a_rate[:, None, :],
              "theta_dot": Gc}
    return blocks, R + _sandwich(np.broadcast_to(CG, (len(T), 3, 3)), var_nu)



# --- flexure acceleration and vibration in the specific-force / rate rows ---------------

def gm2_rate_increment_var(sigma, beta, T):
    """Variance of ``(theta_dot(t) - theta_dot(t - T)) / T``, the window mean of theta_ddot.

    ``2 (R(0) - R(T)) / T^2`` with the rate's autocovariance
    ``R(l) = sigma^2 beta^2 exp(-beta l) (1 - beta l)``; ``-> 4 beta^3 sigma^2 / T``
    (theta_ddot's white part) for ``beta T << 1``.

    Parameters
    ----------
    sigma, beta : ndarray, shape (3,)
    T : ndarray, shape (m,)
        Window lengths [s].

    Returns
    -------
    ndarray, shape (m, 3)
    """
    x = beta * np.asarray(T)[:, None]
    return 2.0 * (sigma * beta) ** 2 * (1.0 - np.exp(-x) * (1.0 - x)) / np.asarray(T)[:, None] ** 2


def gm2_accel_projection(sigma, beta, T):
    """theta_ddot's window mean ``y`` regressed on the state at the window's end.

    Stationary covariances: ``E[y theta(e)] = -sigma^2 beta^2 exp(-beta T)``,
    ``E[y theta_dot(e)] = sigma^2 beta^2 (1 - exp(-beta T)(1 - beta T)) / T``, so
    ``y = A_theta theta(e) + A_rate theta_dot(e) + nu`` with ``nu`` uncorrelated with the
    state. (The rate gain tends to ``+2 beta``, not the forward model's ``-2 beta``:
    conditioned on the window's end, a high rate means it has just risen.)

    Returns
    -------
    A_theta, A_rate, var_nu : ndarray, shape (m, 3)
    """
    T = np.asarray(T)[:, None]
    x = beta * T
    a_th = -beta**2 * np.exp(-x)
    a_rate = (1.0 - np.exp(-x) * (1.0 - x)) / T
    var_nu = (gm2_rate_increment_var(sigma, beta, T[:, 0])
              - sigma**2 * a_th**2 - (sigma * beta * a_rate) ** 2)
    return a_th, a_rate, np.maximum(var_nu, 0.0)


MODELS = {"position": position, "velocity": velocity, "angular-rate": angular_rate,
          "acceleration": acceleration, "attitude": attitude,
          "attitude-matrix": attitude_matrix}
