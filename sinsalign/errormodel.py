"""The SINS error model (ENU; phi as in docs/conventions.md), shared by every filter.

Public names
------------
nav_error_F, NAV_STATE_NAMES, PHI, DV, DPOS
    Dynamics of the 9 navigation error states, their names and index slices.
sensor_coupling
    How b-frame sensor errors drive [phi, dv].
static_F, STATIC_STATE_NAMES
    The 12-state static-base model [dv, phi, eps_b, nabla_b] and its state names.

Notes
-----
Navigation error state ``x_nav = [phi_E, phi_N, phi_U, dv_E, dv_N, dv_U, dL, dlambda, dh]``
(rad, m/s, rad, rad, m), with the computed attitude ``(I - [phi x]) C_bn``.
With gyro error ``eps_b`` and accelerometer error ``nabla_b`` (b-frame)::

    phi'  = -omega_in^n x phi + d(omega_in^n) - C_bn eps_b
    dv'   = f^n x phi + v^n x (2 d(omega_ie^n) + d(omega_en^n))
            - (2 omega_ie^n + omega_en^n) x dv + dg^n + C_bn nabla_b
    dL'   = dv_N / (R_M + h) - v_N dh / (R_M + h)^2
    dlam' = dv_E sec L / (R_N + h) + v_E sec L tan L dL / (R_N + h) - v_E sec L dh / (R_N + h)^2
    dh'   = dv_U

On a static base (f^n = [0, 0, g]) this gives dv_E' = -g phi_N and
dv_N' = +g phi_E (the course notes' Kalman slide has the latter's sign wrong,
and also the sign of the 2 omega_ie sin L dv_E term of dv_N').

Functions broadcast over a leading time axis so a whole record's matrices can
be built at once.
"""

from __future__ import annotations

import numpy as np

from sinsalign import earth
from sinsalign.rotations import skew

#: Index slices of the navigation error state.
PHI, DV, DPOS = slice(0, 3), slice(3, 6), slice(6, 9)
NAV_STATE_NAMES = ("phi_E", "phi_N", "phi_U", "dv_E", "dv_N", "dv_U", "dL", "dlambda", "dh")


def nav_error_F(lat, h, v_n, f_n, vertical_gravity=True):
    """Continuous-time dynamics of the 9 navigation error states.

    Parameters
    ----------
    lat, h : float or ndarray, shape (m,)
        Latitude [rad] and height [m].
    v_n, f_n : ndarray, shape (3,) or (m, 3)
        Velocity [m/s] and specific force [m/s^2] in ENU.
    vertical_gravity : bool
        Include the 2 g / R dh gravity-gradient term (the unstable vertical channel).

    Returns
    -------
    F : ndarray, shape (9, 9) or (m, 9, 9)
    """
    lat = np.asarray(lat, dtype=float)
    h = np.asarray(h, dtype=float)
    v_n = np.asarray(v_n, dtype=float)
    f_n = np.asarray(f_n, dtype=float)
    shape = np.broadcast_shapes(lat.shape, h.shape, v_n.shape[:-1], f_n.shape[:-1])
    lat, h = np.broadcast_to(lat, shape), np.broadcast_to(h, shape)
    v_n = np.broadcast_to(v_n, shape + (3,))
    f_n = np.broadcast_to(f_n, shape + (3,))

    R_M, R_N = earth.radii(lat)
    RMh, RNh = R_M + h, R_N + h
    sl, cl, tl = np.sin(lat), np.cos(lat), np.tan(lat)
    ve, vn = v_n[..., 0], v_n[..., 1]
    W = earth.OMEGA_IE
    w_ie = earth.omega_ie_n(lat)
    w_en = earth.omega_en_n(lat, h, v_n)

    # d(omega_ie) and d(omega_en) as linear maps of [dv, dL, dlambda, dh] (3 x 6).
    M_ie = np.zeros(shape + (3, 6))
    M_ie[..., 1, 3] = -W * sl
    M_ie[..., 2, 3] = W * cl
    M_en = np.zeros(shape + (3, 6))
    M_en[..., 0, 1] = -1.0 / RMh
    M_en[..., 0, 5] = vn / RMh**2
    M_en[..., 1, 0] = 1.0 / RNh
    M_en[..., 1, 5] = -ve / RNh**2
    M_en[..., 2, 0] = tl / RNh
    M_en[..., 2, 3] = ve / (cl**2 * RNh)
    M_en[..., 2, 5] = -ve * tl / RNh**2

    F = np.zeros(shape + (9, 9))
    F[..., PHI, PHI] = -skew(w_ie + w_en)
    F[..., PHI, 3:9] = M_ie + M_en
    F[..., DV, PHI] = skew(f_n)
    F[..., DV, 3:9] = skew(v_n) @ (2.0 * M_ie + M_en)
    F[..., DV, DV] -= skew(2.0 * w_ie + w_en)
    if vertical_gravity:
        g = earth.gravity_somigliana(lat, h)
        F[..., 5, 8] += 2.0 * g / earth.A
    F[..., 6, 4] = 1.0 / RMh
    F[..., 6, 8] = -vn / RMh**2
    F[..., 7, 3] = 1.0 / (cl * RNh)
    F[..., 7, 6] = ve * tl / (cl * RNh)
    F[..., 7, 8] = -ve / (cl * RNh**2)
    F[..., 8, 5] = 1.0
    return F


def sensor_coupling(C_bn):
    """How b-frame gyro and accelerometer errors drive [phi, dv]: G (6 x 6) per sample.

    ``[phi', dv'] += G @ [eps_b, nabla_b]`` with ``G = [[-C_bn, 0], [0, C_bn]]``.
    """
    C_bn = np.asarray(C_bn, dtype=float)
    G = np.zeros(C_bn.shape[:-2] + (6, 6))
    G[..., 0:3, 0:3] = -C_bn
    G[..., 3:6, 3:6] = C_bn
    return G


STATIC_STATE_NAMES = ("dv_E", "dv_N", "dv_U", "phi_E", "phi_N", "phi_U",
                      "eps_x", "eps_y", "eps_z", "nabla_x", "nabla_y", "nabla_z")


def static_F(lat, C_bn, g=None):
    """The course notes' 12-state static-base model [dv(3), phi(3), eps_b(3), nabla_b(3)].

    Built from :func:`nav_error_F` at zero velocity with f^n = [0, 0, g]; the
    position errors are dropped (they do not feed back on a static base apart
    from the vertical channel, which a velocity measurement holds).

    Parameters
    ----------
    lat : float
        Latitude [rad].
    C_bn : ndarray, shape (3, 3) or (m, 3, 3)
        Attitude (the blocks coupling the biases follow it on a swaying base).
    g : float, optional
        Gravity magnitude [m/s^2]; Somigliana at h = 0 by default.
    """
    C_bn = np.asarray(C_bn, dtype=float)
    if g is None:
        g = float(earth.gravity_somigliana(lat, 0.0))
    nav = nav_error_F(lat, 0.0, np.zeros(3), np.array([0.0, 0.0, g]), vertical_gravity=False)
    shape = C_bn.shape[:-2]
    F = np.zeros(shape + (12, 12))
    # Reorder [phi, dv] -> [dv, phi].
    F[..., 0:3, 0:3] = nav[DV, DV]
    F[..., 0:3, 3:6] = nav[DV, PHI]
    F[..., 3:6, 0:3] = nav[PHI, DV]
    F[..., 3:6, 3:6] = nav[PHI, PHI]
    F[..., 3:6, 6:9] = -C_bn
    F[..., 0:3, 9:12] = C_bn
    return F
