"""Angular-rate matching (and the slave's scale-factor block shared with acceleration).

``omega_is^s = C_ms omega_im^m + theta_dot``, ``C_ms = (I - [da x]) C_ms_hat``:
``z = omega_s - C_ms_hat omega_m = [omega x] da + theta_dot + eps + K_g omega_s``,
from the increments summed over the window (observable only with rotation);
``K_g = S_g + M_g`` are the slave gyros' residual scale-factor and
non-orthogonality errors, ``K omega = kron(I, omega^T) vec(K)`` (row-major vec).
"""

from __future__ import annotations

import numpy as np

from sinsalign.rotations import skew
from sinsalign.transfer.noise import flex_angle_noise, vibration_noise, window_increment_noise
from sinsalign.transfer.windows import Measurement, eye_stack, increment_lag, sum_increments


def scale_block(u):
    """``K u = scale_block(u) vec(K)`` for row-major vec(K): ``kron(I, u^T)``, shape (..., 3, 9)."""
    u = np.asarray(u, dtype=float)
    out = np.zeros(u.shape[:-1] + (3, 9))
    for i in range(3):
        out[..., i, 3 * i:3 * i + 3] = u
    return out


def angular_rate(seg, w0, w1, noise):
    """Rate matching: ``z = omega_s - C_ms_hat omega_m = [omega x] da + theta_dot + eps + K w``."""
    C_ms = seg.C_sm_hat.T
    R, T = window_increment_noise(seg, w0, w1, noise.arw, noise.sigma_rate_rad_s**2)
    w_m = sum_increments(seg.dtheta_m, w0, w1) @ C_ms.T / T[:, None]
    w_s = sum_increments(seg.dtheta_s, w0, w1) / T[:, None]
    z = w_s - w_m
    R = (R + noise.flex_rate_var * np.eye(3) + flex_angle_noise(w_m, noise.flex_var_rad2)
         + vibration_noise(seg, w0, w1, noise.vibration, w_m, T, "rate_var"))
    m = len(z)
    blocks = {"a": skew(w_m), "theta_dot": eye_stack(m, 3), "eps": eye_stack(m, 3),
              "kg": scale_block(w_s)}
    return Measurement(z, blocks, R, increment_lag(seg, w0, w1))
