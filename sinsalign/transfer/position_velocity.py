"""Position and velocity matching, with the slave's flexure displacement.

The slave's reference from the master (lever arm r, master-body axes) is
``p_s = p_m + C_mn r`` and ``v_s = v_m + C_mn (omega_em^m x r)``
(:mod:`sinsalign.transfer.reference`). The flexure also displaces the slave from
``r``, by ``d = k (theta x r)`` (``k`` the span factor of
:class:`sinsalign.transfer.FlexureModel`, 0.75 for the testbed's uniformly loaded
cantilever), so the true slave is at ``p_m + C_mn (r + d)`` moving at
``v_m + C_mn (omega x (r + d) + d_dot)``. The reference leaves ``d`` out; the
position and velocity rows carry it as ``-k C_mn [r x] theta`` and
``-k C_mn ([r x] theta_dot + [omega x][r x] theta)`` (:func:`displacement_jacobians`),
on the flexure states where the filter has them, otherwise in R.

position
    ``z = [L_s - L_ref, lambda_s - lambda_ref]``
    = ``[dL, dlambda] + D C_mn d - D dr_m - D [d_n x] psi_m``
    (``D`` the north / east metres to latitude / longitude; the vertical is held by
    the filter's height reset; ``dr_m`` the master's horizontal position error,
    ``d_n = C_mn r``).
velocity
    ``z = v_s_hat - v_ref = dv + C_mn (omega x d + d_dot) - dv_m - [u x] psi_m`` (``dv_m``
    the master's velocity error; ``u = C_mn (omega x r)`` the lever-arm velocity, turned by
    the master's attitude error psi_m).

The master's errors are states or R (:func:`sinsalign.transfer.master_error.master_rows`).
"""

from __future__ import annotations

import numpy as np

from sinsalign import earth
from sinsalign.rotations import skew, wrap_pi
from sinsalign.transfer.master_error import ATT, POS, VEL, master_rows
from sinsalign.transfer.noise import mean_gm2_rate_var, vib_sample_var
from sinsalign.transfer.windows import (Measurement, eye_stack, mean_samples, sample_lag,
                                        sandwich, window_spacing)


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


def _displacement(seg, w0, w1):
    """Window means of the displacement Jacobians (see :func:`displacement_jacobians`)."""
    G = displacement_jacobians(seg.C_mn, seg.omega_m, seg.lever_arm, seg.span_factor)
    return tuple(mean_samples(g, w0, w1) for g in G)


def position(seg, w0, w1, noise):
    """Horizontal position matching: ``z = [dL, dlambda] + D C_mn d - D dr_m`` [rad]."""
    d = np.column_stack([seg.lat - seg.lat_ref, wrap_pi(seg.lon - seg.lon_ref)])
    z = mean_samples(d, w0, w1)
    lat = seg.lat_ref[w1]
    R_M, R_N = earth.radii(lat)
    h = seg.h_ref[w1]
    # [dL, dlambda] per metre north / east
    to_rad = np.column_stack([1.0 / (R_M + h), 1.0 / ((R_N + h) * np.cos(lat))])
    var = (noise.sigma_pos_m * to_rad) ** 2
    G = _displacement(seg, w0, w1)[0][:, [1, 0], :] * to_rad[:, :, None]
    # dr_m is [E, N] metres, z is [dL, dlambda]
    D = np.zeros((len(z), 2, 2))
    D[:, 0, 1], D[:, 1, 0] = -to_rad[:, 0], -to_rad[:, 1]
    d_n = mean_samples(np.einsum("kij,j->ki", seg.C_mn, seg.lever_arm), w0, w1)
    H_att = -skew(d_n)[:, [1, 0], :] * to_rad[:, :, None]
    blocks = {"pos": eye_stack(len(z), 2), "theta": G}
    R = var[:, :, None] * np.eye(2) + sandwich(G, noise.flex_var_rad2)
    return _with_master(seg, w0, w1, noise, Measurement(z, blocks, R, sample_lag(seg, w0, w1)),
                        ((POS, D), (ATT, H_att)))


def _with_master(seg, w0, w1, noise, mm, groups):
    """``mm`` with the master-error blocks ``groups`` ((group, H0) pairs) in H or R."""
    R = mm.R
    for group, H0 in groups:
        H_m, R_m = master_rows(seg, w0, w1, noise.master, group, H0)
        R = R + R_m
        if H_m is not None:
            mm.blocks[group] = H_m
    return mm._replace(R=R)


def velocity(seg, w0, w1, noise):
    """Velocity matching with lever-arm compensation:
    ``z = dv + C_mn (omega x d + d_dot) - dv_m``."""
    z = mean_samples(seg.v_n - seg.v_ref, w0, w1)
    _, G, G_dot = _displacement(seg, w0, w1)
    n, dt = window_spacing(seg, w0, w1)
    rate_var = mean_gm2_rate_var(noise.flex_sigma_rad, noise.flex_beta, n, dt)
    vib = vib_sample_var(seg, w0, w1, noise.vibration, "velocity_var")
    R = (eye_stack(len(z), 3) * (noise.sigma_v_mps**2 + vib)[:, None, None]
         + sandwich(G_dot, rate_var) + sandwich(G, noise.flex_sigma_rad**2))
    u = np.einsum("kij,kj->ki", seg.C_mn, np.cross(seg.omega_m, seg.lever_arm))
    blocks = {"dv": eye_stack(len(z), 3), "theta": G, "theta_dot": G_dot}
    return _with_master(seg, w0, w1, noise, Measurement(z, blocks, R, sample_lag(seg, w0, w1)),
                        ((VEL, -eye_stack(len(z), 3)), (ATT, -skew(mean_samples(u, w0, w1)))))
