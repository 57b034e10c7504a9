"""Frame and unit conversions at the JSBSim boundary (pure numpy, no JSBSim import).

JSBSim: body Forward-Right-Down (FRD), local North-East-Down (NED), feet, 3-2-1 Euler angles
(psi yaw clockwise from North, theta pitch nose-up positive, phi roll right-wing-down positive),
``C_frd^ned = Rz(psi) Ry(theta) Rx(phi)``.

Testbed (conventions: docs/conventions.md): body Right-Forward-Up (RFU), local
East-North-Up (ENU), SI, ``C_b^n = Rz(psi) Rx(theta) Ry(gamma)`` with pitch theta about x
(right), roll gamma about y (forward), yaw psi about z (up), psi positive counter-clockwise
from North -- :func:`sinsalign.rotations.euler_to_dcm` and
:func:`sinsalign.rotations.dcm_to_euler`, the one definition of the convention.

The same permutation ``P = [[0,1,0],[1,0,0],[0,0,-1]]`` maps FRD to RFU and NED to ENU
(``P = P^T = P^-1``), so ``C_rfu^enu = P C_frd^ned P``. Both Euler sequences are
yaw-pitch-roll about (down/up, right, forward), hence exactly

    pitch_deg = theta_jsbsim,  roll_deg = phi_jsbsim,  yaw_deg = -psi_jsbsim (wrapped).

A nose-up attitude gives positive pitch; right wing down gives positive roll
(``Ry(gamma)`` turns the right-wing axis x_b = [1,0,0] into [cos g, 0, -sin g]: down).
"""

from __future__ import annotations

import numpy as np

__all__ = ["FT_TO_M", "SLUG_TO_KG", "LBF_TO_N", "P_FRD_RFU", "frd_to_rfu", "ned_to_enu",
           "C_ned_frd_from_euler", "C_bn_from_jsbsim_euler"]

FT_TO_M = 0.3048
SLUG_TO_KG = 14.593902937206364   # 1 slug = 1 lbf s^2/ft = 4.4482216152605 N / 0.3048 m/s^2
LBF_TO_N = 4.4482216152605

P_FRD_RFU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


def frd_to_rfu(v_frd: np.ndarray) -> np.ndarray:
    """Body vector(s) FRD -> RFU.

    Parameters
    ----------
    v_frd : (..., 3) array
        [forward, right, down] components.

    Returns
    -------
    (..., 3) array
        [right, forward, up] components: ``x_rfu = y_frd, y_rfu = x_frd, z_rfu = -z_frd``.
    """
    v = np.asarray(v_frd, dtype=float)
    return np.stack([v[..., 1], v[..., 0], -v[..., 2]], axis=-1)


def ned_to_enu(v_ned: np.ndarray) -> np.ndarray:
    """Local vector(s) NED -> ENU, shape (..., 3) -> (..., 3)."""
    v = np.asarray(v_ned, dtype=float)
    return np.stack([v[..., 1], v[..., 0], -v[..., 2]], axis=-1)


def C_ned_frd_from_euler(phi: np.ndarray, theta: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """JSBSim body-to-local DCM ``C_frd^ned = Rz(psi) Ry(theta) Rx(phi)``.

    Parameters
    ----------
    phi, theta, psi : (N,) arrays
        JSBSim roll, pitch, yaw, rad.

    Returns
    -------
    (N, 3, 3) array
    """
    phi, theta, psi = (np.asarray(a, dtype=float) for a in (phi, theta, psi))
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    C = np.empty(phi.shape + (3, 3))
    C[..., 0, 0] = ct * cp
    C[..., 0, 1] = sf * st * cp - cf * sp
    C[..., 0, 2] = cf * st * cp + sf * sp
    C[..., 1, 0] = ct * sp
    C[..., 1, 1] = sf * st * sp + cf * cp
    C[..., 1, 2] = cf * st * sp - sf * cp
    C[..., 2, 0] = -st
    C[..., 2, 1] = sf * ct
    C[..., 2, 2] = cf * ct
    return C


def C_bn_from_jsbsim_euler(phi: np.ndarray, theta: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """Testbed attitude ``C_b^n`` (RFU -> ENU) from JSBSim Euler angles (rad), (N, 3, 3)."""
    C = C_ned_frd_from_euler(phi, theta, psi)
    P = P_FRD_RFU
    return P @ C @ P
