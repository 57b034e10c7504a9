"""Specific-force matching with the lever arm, the flexure's acceleration and the vibration.

``f_s = C_ms f_lev``, ``f_lev = f_m + omega_dot x r + omega x (omega x r)``
(``omega = omega_im^m``): ``z = f_s - C_ms_hat f_lev = [f x] da + nabla + K_a f_s``;
over a window ``int omega_dot x r dt = (omega_end - omega_start) x r``.
"""

from __future__ import annotations

import numpy as np

from sinsalign.rotations import skew
from sinsalign.transfer.noise import (flex_angle_noise, gm2_accel_projection,
                                      gm2_rate_increment_var, mean_gm2_rate_var,
                                      vibration_noise, window_increment_noise)
from sinsalign.transfer.rate import scale_block
from sinsalign.transfer.windows import (Measurement, eye_stack, increment_lag, mean_samples,
                                        sandwich, sum_increments, window_spacing)


def _lever_arm_dv(seg, w0, w1):
    """int (omega_dot x r + omega x (omega x r)) dt over each window [m/s], master axes."""
    r = seg.lever_arm
    dth = seg.dtheta_m
    centripetal = np.cross(dth, np.cross(dth, r)) / seg.dt[:, None]
    return (np.cross(seg.omega_m[w1] - seg.omega_m[w0], r)
            + sum_increments(centripetal, w0, w1))


#: Autocorrelation of the fourth-order rate stencil ``(-1, 7, 7, -1) / 12`` at lags 0..3.
_STENCIL_AUTOCORR = np.array([100.0, 35.0, -14.0, 1.0]) / 144.0


def lever_arm_rate_noise(seg, w0, w1, master_arw):
    """Covariance (m, 3, 3) of ``(omega_end - omega_start) x r / T`` from master gyro noise.

    The sample rates are stencils of interval rates with white noise of variance
    ``arw^2 / dt``; two samples ``l`` intervals apart differ by noise of variance
    ``2 (c(0) - c(l)) arw^2 / dt`` (c the stencil's autocorrelation, 0 beyond lag 3).
    """
    lag = w1 - w0
    c = np.where(lag < 4, _STENCIL_AUTOCORR[np.minimum(lag, 3)], 0.0)
    T = sum_increments(seg.dt, w0, w1)
    var = 2.0 * (_STENCIL_AUTOCORR[0] - c) * master_arw**2 * lag / T**3
    r = seg.lever_arm
    return var[:, None, None] * (r @ r * np.eye(3) - np.outer(r, r))


def acceleration(seg, w0, w1, noise):
    """Specific-force matching: ``z = f_s - C_ms_hat f_lev = [f x] da + nabla + K_a f_s``."""
    C_ms = seg.C_sm_hat.T
    R, T = window_increment_noise(seg, w0, w1, noise.vrw, noise.sigma_f_mps2**2)
    dv_lev = sum_increments(seg.dv_m, w0, w1) + _lever_arm_dv(seg, w0, w1)
    f = dv_lev @ C_ms.T / T[:, None]
    f_s = sum_increments(seg.dv_s, w0, w1) / T[:, None]
    z = f_s - f
    flex_blocks, R_flex = _flexure_acceleration(seg, w0, w1, noise, T)
    R = (R + flex_angle_noise(f, noise.flex_var_rad2) + R_flex
         + C_ms @ lever_arm_rate_noise(seg, w0, w1, noise.master_arw) @ C_ms.T
         + vibration_noise(seg, w0, w1, noise.vibration, f, T, "accel_var")
         + C_ms @ _master_vibration_noise(seg, w0, w1, noise.master_vibration, T) @ C_ms.T)
    blocks = {"a": skew(f), "nabla": eye_stack(len(z), 3), "ka": scale_block(f_s), **flex_blocks}
    return Measurement(z, blocks, R, increment_lag(seg, w0, w1))


def _master_vibration_noise(seg, w0, w1, vibration, T):
    """Covariance (m, 3, 3), master axes, of the sampled ``(omega_end - omega_start) x r / T``
    under the airframe vibration (:meth:`Vibration.lever_arm_rate_diff_var`)."""
    if vibration is None:
        return np.zeros((len(T), 3, 3))
    _, dt = window_spacing(seg, w0, w1)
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
    n, dt = window_spacing(seg, w0, w1)
    Gc = 2.0 * C_ms @ skew(mean_samples(seg.omega_m, w0, w1)) @ (C_ms.T @ CG)
    R = (sandwich(np.broadcast_to(CG, (len(T), 3, 3)),
                   gm2_rate_increment_var(noise.flex_sigma_rad, noise.flex_beta, T))
         + sandwich(Gc, mean_gm2_rate_var(noise.flex_sigma_rad, noise.flex_beta, n, dt)))
    a_th, a_rate, var_nu = gm2_accel_projection(noise.state_flex_sigma_rad,
                                                noise.state_flex_beta, T)
    blocks = {"theta_epoch": CG * a_th[:, None, :], "theta_dot_epoch": CG * a_rate[:, None, :],
              "theta_dot": Gc}
    return blocks, R + sandwich(np.broadcast_to(CG, (len(T), 3, 3)), var_nu)
