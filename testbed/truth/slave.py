"""Rigid-body lever arms and the flexing slave: truth trajectories of the master and slave IMUs.

All kinematics are done in the inertial frame i of :mod:`sinsalign.strapdown` (the ECEF frame
frozen at the first sample), where a point P fixed at ``rho_b`` in a body b has

    r_P = r_b + C_bi rho_b,    v_P = v_b + C_bi (omega_ib_b x rho_b + rho_b_dot)

with no Earth-rate or transport terms. The IMU increments are then made from these sampled
trajectories by :func:`sinsalign.strapdown.increments_from_trajectory`, so every lever-arm
and flexure term (omega_dot x r, omega x (omega x r), flexure rates and accelerations) is in
the specific force and angular rate exactly as the project's strapdown integrates them.

The slave is sampled ``factor`` times faster than the master truth: the master is
interpolated between its samples by cubic Hermite polynomials, in position (using the
velocities) and in attitude (a cubic rotation vector ``phi(s)`` with ``C = C_k exp(phi)``
using the body rates), and the returned velocity and body rate are the exact derivatives of
the interpolants, continuous at the samples.

The engine-driven airframe vibration (:class:`testbed.flexure.AirframeVibration`) is a
rigid-body oscillation of the master about its rigid (JSBSim) motion,

    C' = C exp([alpha x]),   r' = r + C d,   v' = v + C (omega x d + d_dot),
    omega' = exp(-[alpha x]) omega + J_r(alpha) alpha_dot

(:func:`vibrated_truth`), exact derivatives of each other; the slave is placed on the
vibrating master (``airframe`` of :func:`slave_truth`), the vibration evaluated
analytically at the slave's own times, not interpolated.

Each trajectory's attitude is expressed in the local-level frame at its own position, so
``C_sn = C_mn exp([(mu + theta) x])`` holds up to the angle between the two local-level frames
(|r| / R_earth, under 0.2 arcsec for a 5 m lever arm); exactly, in ECEF,
``C_se = C_me exp([(mu + theta) x])``.
"""

from __future__ import annotations

import numpy as np

from sinsalign.rotations import dcm_to_rotvec, rotvec_to_dcm, skew
from sinsalign.strapdown import inertial_to_nav, nav_to_inertial

from testbed.truth.flexure import FlexureMotion
from testbed.truth.vibration import AirframeVibration

__all__ = ["right_jacobian", "right_jacobian_inv", "omega_ib_from_attitude", "offset_truth",
           "fine_times", "hermite_upsample", "vibrated_truth", "slave_truth"]

_SERIES_BELOW = 1e-2  # |phi| [rad] under which the Jacobians use their Taylor series


def _jacobian_coefficients(phi):
    th = np.linalg.norm(phi, axis=-1)
    small = th < _SERIES_BELOW
    t = np.where(small, 1.0, th)
    t2 = th**2
    a = np.where(small, 0.5 - t2 / 24.0 + t2**2 / 720.0, (1.0 - np.cos(t)) / t**2)
    b = np.where(small, 1.0 / 6.0 - t2 / 120.0 + t2**2 / 5040.0, (t - np.sin(t)) / t**3)
    c = np.where(small, 1.0 / 12.0 + t2 / 720.0 + t2**2 / 30240.0,
                 1.0 / t**2 - (1.0 + np.cos(t)) / (2.0 * t * np.sin(t)))
    return a, b, c


def right_jacobian(phi):
    """J_r(phi) with ``d/dt exp([phi x]) = exp([phi x]) [(J_r phi_dot) x]``, shape (..., 3, 3)."""
    phi = np.asarray(phi, dtype=float)
    a, b, _ = _jacobian_coefficients(phi)
    K = skew(phi)
    return np.eye(3) - a[..., None, None] * K + b[..., None, None] * (K @ K)


def right_jacobian_inv(phi):
    """Inverse of :func:`right_jacobian` (|phi| < pi), shape (..., 3, 3)."""
    phi = np.asarray(phi, dtype=float)
    _, _, c = _jacobian_coefficients(phi)
    K = skew(phi)
    return np.eye(3) + 0.5 * K + c[..., None, None] * (K @ K)


def _apply(M, x):
    return np.einsum("...ij,...j->...i", M, x)


def omega_ib_from_attitude(nav):
    """Inertial body rates estimated from an attitude history (second-order differences).

    Parameters
    ----------
    nav : NavSolution
        At least 2 samples.

    Returns
    -------
    ndarray, shape (n, 3)
        omega_ib_b [rad/s]: the mean of the two adjacent intervals' constant rates (one
        interval at the ends).
    """
    tau, _, _, C_bi = nav_to_inertial(nav)
    rate = dcm_to_rotvec(np.swapaxes(C_bi[:-1], -1, -2) @ C_bi[1:]) / np.diff(tau)[:, None]
    out = np.empty((len(tau), 3))
    out[0], out[-1] = rate[0], rate[-1]
    out[1:-1] = 0.5 * (rate[:-1] + rate[1:])
    return out


def _check_rates(nav, omega_ib_b):
    omega = np.asarray(omega_ib_b, dtype=float)
    if omega.shape != (len(nav), 3) or not np.all(np.isfinite(omega)):
        raise ValueError(f"omega_ib_b: need finite shape ({len(nav)}, 3), got {omega.shape}")
    return omega


def _vector(value, name):
    v = np.asarray(value, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: need 3 finite values, got {value!r}")
    return v


def offset_truth(nav_cg, omega_ib_b, r_off_b):
    """Truth of a point rigidly fixed at ``r_off_b`` from the CG (e.g. the master IMU).

    Parameters
    ----------
    nav_cg : NavSolution
        CG trajectory, shape (n,).
    omega_ib_b : ndarray, shape (n, 3)
        Inertial body rates [rad/s], RFU.
    r_off_b : array_like, shape (3,)
        Offset of the point, body RFU axes [m].

    Returns
    -------
    NavSolution
        Same times; position ``r + C_bi r_off``, velocity ``v + C_bi (omega_ib_b x r_off)``
        (Earth-relative, ENU, once converted); the body's attitude, expressed in the
        local-level frame at the point (it differs from the CG's C_bn by the angle between
        the two local-level frames, |r_off| / R_earth).
    """
    omega = _check_rates(nav_cg, omega_ib_b)
    r_off = _vector(r_off_b, "master_offset_m")
    tau, r_i, v_i, C_bi = nav_to_inertial(nav_cg)
    r = r_i + _apply(C_bi, np.broadcast_to(r_off, r_i.shape))
    v = v_i + _apply(C_bi, np.cross(omega, r_off))
    return inertial_to_nav(nav_cg.t, tau, r, v, C_bi)


def fine_times(t, factor):
    """Times ``factor`` times denser than t (uniform), t[0] .. t[-1], shape ((n-1) factor + 1,)."""
    t = np.asarray(t, dtype=float)
    if int(factor) != factor or factor < 1:
        raise ValueError(f"factor: must be an integer >= 1, got {factor!r}")
    factor = int(factor)
    i = np.arange((len(t) - 1) * factor + 1)
    k = np.minimum(i // factor, len(t) - 2)
    out = t[k] + (i / factor - k) * (t[k + 1] - t[k])
    out[::factor] = t  # the samples themselves, bit for bit
    return out


def _hermite_basis(s):
    s2, s3 = s * s, s**3
    value = (2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2)
    slope = (6 * s2 - 6 * s, 3 * s2 - 4 * s + 1, -6 * s2 + 6 * s, 3 * s2 - 2 * s)
    return [b[:, None] for b in value], [b[:, None] for b in slope]


def hermite_upsample(tau, r_i, v_i, C_bi, omega_ib_b, factor):
    """C1 interpolation of an inertial-frame trajectory at ``factor`` times its rate.

    Parameters
    ----------
    tau : ndarray, shape (n,)
        Uniformly spaced times [s].
    r_i, v_i : ndarray, shape (n, 3)
        Inertial position [m] and velocity [m/s].
    C_bi : ndarray, shape (n, 3, 3)
        Body-to-inertial attitude.
    omega_ib_b : ndarray, shape (n, 3)
        Body rates [rad/s].
    factor : int
        Upsampling factor (>= 1).

    Returns
    -------
    tau_f : ndarray, shape (m,), m = (n - 1) factor + 1
    r, v : ndarray, shape (m, 3)
        Interpolated position and its exact derivative.
    C : ndarray, shape (m, 3, 3)
    omega : ndarray, shape (m, 3)
        Exact body rate of the interpolated attitude. At the samples, every output equals
        its input exactly.
    """
    tau_f = fine_times(tau, factor)
    factor = int(factor)
    i = np.arange(len(tau_f))
    k = np.minimum(i // factor, len(tau) - 2)
    h = (tau[k + 1] - tau[k])[:, None]
    s = (tau_f - tau[k]) / h[:, 0]
    (b0, b1, b2, b3), (d0, d1, d2, d3) = _hermite_basis(s)

    r = b0 * r_i[k] + b1 * h * v_i[k] + b2 * r_i[k + 1] + b3 * h * v_i[k + 1]
    v = (d0 * r_i[k] + d1 * h * v_i[k] + d2 * r_i[k + 1] + d3 * h * v_i[k + 1]) / h

    step = dcm_to_rotvec(np.swapaxes(C_bi[:-1], -1, -2) @ C_bi[1:])        # (n-1, 3)
    dt = np.diff(tau)[:, None]
    m0 = dt * omega_ib_b[:-1]
    m1 = dt * _apply(right_jacobian_inv(step), omega_ib_b[1:])
    phi = b1 * m0[k] + b2 * step[k] + b3 * m1[k]
    phi_s = d1 * m0[k] + d2 * step[k] + d3 * m1[k]
    C = C_bi[k] @ rotvec_to_dcm(phi)
    omega = _apply(right_jacobian(phi), phi_s) / h
    # At the samples, the inputs themselves (not their rounded re-compositions).
    nodes = slice(None, None, factor)
    r[nodes], v[nodes], C[nodes], omega[nodes] = r_i, v_i, C_bi, omega_ib_b
    return tau_f, r, v, C, omega


def _vibrate(r_i, v_i, C_bi, omega, vib):
    """Inertial r, v, C, omega of the body vibrated by ``vib`` (same samples)."""
    r = r_i + _apply(C_bi, vib.d)
    v = v_i + _apply(C_bi, np.cross(omega, vib.d) + vib.d_dot)
    E = rotvec_to_dcm(vib.alpha)
    w = _apply(np.swapaxes(E, -1, -2), omega) + _apply(right_jacobian(vib.alpha), vib.alpha_dot)
    return r, v, C_bi @ E, w


def _check_times(name, t_expected, t):
    if len(t) != len(t_expected) or np.max(np.abs(t - t_expected)) > 1e-9:
        raise ValueError(f"{name}: must be evaluated at the trajectory's times")


def vibrated_truth(nav, omega_ib_b, vib):
    """A rigid-body truth with the airframe vibration added (e.g. the master IMU's).

    Parameters
    ----------
    nav : NavSolution
        Truth without the vibration, shape (n,).
    omega_ib_b : ndarray, shape (n, 3)
        Its inertial body rates [rad/s].
    vib : AirframeVibration
        The vibration at ``nav.t``.

    Returns
    -------
    nav_v : NavSolution
        Vibrated truth: ``C exp([alpha x])``, position ``r + C d``, velocity
        ``v + C (omega x d + d_dot)`` (inertial frame, then converted).
    omega_v : ndarray, shape (n, 3)
        Its inertial body rates ``exp(-[alpha x]) omega + J_r(alpha) alpha_dot`` [rad/s].
    """
    omega = _check_rates(nav, omega_ib_b)
    if not isinstance(vib, AirframeVibration):
        raise ValueError("vib: need an AirframeVibration")
    _check_times("vib", nav.t, vib.t)
    tau, r_i, v_i, C_bi = nav_to_inertial(nav)
    r, v, C, w = _vibrate(r_i, v_i, C_bi, omega, vib)
    return inertial_to_nav(nav.t, tau, r, v, C), w


def slave_truth(nav_m, omega_im_m, r_ms_m, mu_rad, flex, factor, airframe=None):
    """Truth trajectory of the slave IMU, ``factor`` times denser than the master's.

    Parameters
    ----------
    nav_m : NavSolution
        Master-IMU truth, shape (n,), uniformly spaced.
    omega_im_m : ndarray, shape (n, 3)
        Master inertial body rates [rad/s].
    r_ms_m : array_like, shape (3,)
        Rigid lever arm master -> slave, master-body axes [m].
    mu_rad : array_like, shape (3,)
        Constant mounting misalignment [rad].
    flex : FlexureMotion
        Flexure at the fine times ``fine_times(nav_m.t, factor)``.
    factor : int
        Upsampling factor.
    airframe : AirframeVibration, optional
        Airframe vibration of the master at the fine times. Given, ``nav_m`` and
        ``omega_im_m`` are the master's truth *without* it: the upsampled master is vibrated
        (:func:`vibrated_truth`'s formulas) before the slave is placed on it.

    Returns
    -------
    NavSolution
        Slave truth at the fine times: ``C_sn = C_mn exp([(mu + theta) x])``, position
        ``r_m + C_mi (r + d)``, velocity ``v_m + C_mi (omega_im x (r + d) + d_dot)``
        (master quantities those of the vibrated master when ``airframe`` is given).
    """
    omega = _check_rates(nav_m, omega_im_m)
    r = _vector(r_ms_m, "lever_arm_m")
    mu = _vector(mu_rad, "mu")
    tau, r_i, v_i, C_mi = nav_to_inertial(nav_m)
    tau_f, r_f, v_f, C_f, w_f = hermite_upsample(tau, r_i, v_i, C_mi, omega, factor)
    t_f = fine_times(nav_m.t, factor)
    if not isinstance(flex, FlexureMotion) or len(flex.t) != len(t_f) \
            or np.max(np.abs(flex.t - t_f)) > 1e-9:
        raise ValueError("flex: flexure must be evaluated at fine_times(nav_m.t, factor)")
    if airframe is not None:
        if not isinstance(airframe, AirframeVibration):
            raise ValueError("airframe: need an AirframeVibration")
        _check_times("airframe", t_f, airframe.t)
        r_f, v_f, C_f, w_f = _vibrate(r_f, v_f, C_f, w_f, airframe)
    rho = r + flex.d
    r_s = r_f + _apply(C_f, rho)
    v_s = v_f + _apply(C_f, np.cross(w_f, rho) + flex.d_dot)
    C_s = C_f @ rotvec_to_dcm(mu + flex.theta)
    return inertial_to_nav(t_f, tau_f, r_s, v_s, C_s)
