"""Attitude matching: the attitude matrix and the Euler-angle difference.

The truth is ``C_sn = C_mn C_sm`` with ``C_sm = C_sm_hat exp([da x])`` (``da`` the
residual mounting misalignment plus flexure, slave axes); the slave SINS computes
``C_sn_hat = exp(-[phi x]) C_sn`` and the reference is ``C_ref = C_mn_hat C_sm_hat`` from
the master's computed attitude ``C_mn_hat = exp(-[psi_m x]) C_mn``
(:mod:`sinsalign.transfer.master_error`). Below ``C_ref`` stands for the true
``C_mn C_sm_hat`` in the algebra; H is evaluated at the computed one (first-order equal).

attitude-matrix
    ``C_ref_hat^T C_sn_hat = C_ref^T exp([psi_m x]) (I - [phi x]) C_ref (I + [da x])`` so
    ``z = log(C_ref_hat^T C_sn_hat) = -C_ref^T (phi - psi_m) + da`` (slave-body axes).
    H is evaluated at the master-derived ``C_ref``, not at the slave's own
    ``C_sn_hat``: both agree to first order, but only ``C_ref`` keeps the
    exactly unobservable direction (``phi = C_mn da`` gives ``z = 0`` whatever
    the motion) unobservable in the model; ``C_sn_hat`` would let the
    second-order difference ``[da x] phi`` pass for information.
attitude (Euler-angle difference)
    With ``C_sn_hat = (I - [e x]) C_ref_hat``, ``e = phi - psi_m - C_ref da``, and the n-frame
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
"""

from __future__ import annotations

import numpy as np

from sinsalign.rotations import dcm_to_euler, dcm_to_rotvec, wrap_pi
from sinsalign.transfer.master_error import ATT, master_rows
from sinsalign.transfer.noise import vib_sample_var
from sinsalign.transfer.windows import Measurement, eye_stack, mean_samples, sample_lag


def attitude_matrix(seg, w0, w1, noise):
    """DCM matching: ``z = log(C_ref^T C_sn_hat) = -C_ref^T (phi - psi_m) + da``
    [rad, body axes]."""
    C_ref = seg.C_mn @ seg.C_sm_hat
    z = mean_samples(dcm_to_rotvec(np.swapaxes(C_ref, -1, -2) @ seg.C_sn), w0, w1)
    H_phi = -mean_samples(np.swapaxes(C_ref, -1, -2), w0, w1)
    m = len(z)
    vib = vib_sample_var(seg, w0, w1, noise.vibration, "angle_var")
    H_m, R_m = master_rows(seg, w0, w1, noise.master, ATT, -H_phi)
    R = (eye_stack(m, 3) * (noise.sigma_att_rad**2 + vib)[:, None, None]
         + noise.flex_var_rad2[:, None] * np.eye(3) + R_m)
    return Measurement(z, _blocks(H_phi, eye_stack(m, 3), H_m), R, sample_lag(seg, w0, w1))


def _blocks(H_phi, H_a, H_master):
    out = {"phi": H_phi, "a": H_a}
    if H_master is not None:
        out[ATT] = H_master
    return out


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


def attitude(seg, w0, w1, noise):
    """Euler-angle matching:
    ``z = euler(C_sn_hat) - euler(C_ref) = -M^-1 (phi - psi_m) + M^-1 C_ref da``."""
    C_ref = seg.C_mn @ seg.C_sm_hat
    d = wrap_pi(np.stack(dcm_to_euler(seg.C_sn), -1) - np.stack(dcm_to_euler(C_ref), -1))
    Minv = euler_jacobian(C_ref)
    A = Minv @ C_ref
    z = mean_samples(d, w0, w1)
    H_phi = -mean_samples(Minv, w0, w1)
    H_a = mean_samples(A, w0, w1)
    # The master's isotropic white output noise and body-axis flexure noise, mapped to Euler angles.
    Rs = (noise.sigma_att_rad**2 * Minv @ np.swapaxes(Minv, -1, -2)
          + (A * noise.flex_var_rad2) @ np.swapaxes(A, -1, -2))
    # The vibration angle is isotropic, so C_ref drops out: M^-1 M^-T var.
    vib = vib_sample_var(seg, w0, w1, noise.vibration, "angle_var")
    H_m, R_m = master_rows(seg, w0, w1, noise.master, ATT, -H_phi)
    R = Rs[w1] + vib[:, None, None] * (Minv @ np.swapaxes(Minv, -1, -2))[w1] + R_m
    return Measurement(z, _blocks(H_phi, H_a, H_m), R, sample_lag(seg, w0, w1))
