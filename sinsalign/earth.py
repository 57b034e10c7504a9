"""WGS-84 Earth model: radii, Earth rate, ECEF <-> geodetic, gravity.

Public names
------------
A, F, B, E2, OMEGA_IE, GM, J2, GAMMA_E, SOMIGLIANA_K, GRAVITY_MODELS
    WGS-84 and gravity constants.
radii, omega_ie_n, omega_en_n
    Radii of curvature, Earth and transport rates in the n-frame.
geodetic_to_ecef, ecef_to_geodetic, C_ne
    Position conversions and the n-to-ECEF rotation.
gravity_n, gravity_somigliana, gravitation_ecef, gravitation_j2_ecef, centrifugal_ecef
    Gravity and its parts.

Notes
-----
Two gravity models are offered:

* ``"j2"`` -- point mass plus J2 gravitation (the model JSBSim's truth uses,
  ``FGInertial::GetGravityJ2``) plus the centrifugal term of the rotating Earth;
* ``"somigliana"`` -- the closed-form normal gravity of the WGS-84 ellipsoid
  with the second-order free-air height correction.

All angles in radians, lengths in metres unless a name says otherwise.
The n-frame is East-North-Up (ENU); ``C_ne`` maps n-vectors to ECEF.
"""

from __future__ import annotations

import numpy as np

#: WGS-84 semi-major axis [m].
A = 6378137.0
#: WGS-84 flattening.
F = 1.0 / 298.257223563
#: WGS-84 semi-minor axis [m].
B = A * (1.0 - F)
#: First eccentricity squared.
E2 = F * (2.0 - F)
#: Earth rotation rate [rad/s].
OMEGA_IE = 7.292115e-5
#: Earth gravitational constant [m^3/s^2] (JSBSim: 14.0764417572e15 ft^3/s^2).
GM = 3.986004418e14
#: Second zonal harmonic, the value JSBSim uses.
J2 = 1.08262982e-3
#: Somigliana constants: normal gravity at the equator [m/s^2] and the formula's k.
GAMMA_E = 9.7803253359
SOMIGLIANA_K = 0.00193185265241
#: m = omega^2 a^2 b / GM, used by the free-air correction.
_M = OMEGA_IE**2 * A**2 * B / GM

GRAVITY_MODELS = ("j2", "somigliana")


def radii(lat):
    """Meridian and prime-vertical radii of curvature.

    Parameters
    ----------
    lat : float or array_like
        Geodetic latitude [rad].

    Returns
    -------
    R_M, R_N : float or ndarray
        Meridian (north-south) and transverse (east-west) radii [m].
    """
    s2 = np.sin(lat) ** 2
    w = 1.0 - E2 * s2
    return A * (1.0 - E2) / w**1.5, A / np.sqrt(w)


def omega_ie_n(lat):
    """Earth rate in the ENU n-frame, shape (..., 3) [rad/s]."""
    lat = np.asarray(lat, dtype=float)
    zero = np.zeros_like(lat)
    return np.stack([zero, OMEGA_IE * np.cos(lat), OMEGA_IE * np.sin(lat)], axis=-1)


def omega_en_n(lat, h, v_n):
    """Transport rate of the ENU frame over the Earth, shape (..., 3) [rad/s]."""
    v_n = np.asarray(v_n, dtype=float)
    R_M, R_N = radii(lat)
    ve, vn = v_n[..., 0], v_n[..., 1]
    return np.stack(
        [-vn / (R_M + h), ve / (R_N + h), ve * np.tan(lat) / (R_N + h)], axis=-1
    )


def geodetic_to_ecef(lat, lon, h):
    """ECEF position of geodetic coordinates, shape (..., 3) [m]."""
    _, R_N = radii(lat)
    cl = np.cos(lat)
    return np.stack(
        [
            (R_N + h) * cl * np.cos(lon),
            (R_N + h) * cl * np.sin(lon),
            (R_N * (1.0 - E2) + h) * np.sin(lat),
        ],
        axis=-1,
    )


def _height(p, z, lat):
    """Ellipsoidal height from the polar radius p, z and latitude (stable at every latitude)."""
    return p * np.cos(lat) + z * np.sin(lat) - A * np.sqrt(1.0 - E2 * np.sin(lat) ** 2)


def ecef_to_geodetic(r_e):
    """Geodetic latitude, longitude [rad] and height [m] of ECEF points.

    Uses the fixed-point iteration on latitude, which converges to far below a
    micrometre in four passes for any point above the Earth's centre region.
    """
    r_e = np.asarray(r_e, dtype=float)
    x, y, z = r_e[..., 0], r_e[..., 1], r_e[..., 2]
    p = np.hypot(x, y)
    lon = np.arctan2(y, x)
    lat = np.arctan2(z, p * (1.0 - E2))
    for _ in range(5):
        h = _height(p, z, lat)
        _, R_N = radii(lat)
        lat = np.arctan2(z, p * (1.0 - E2 * R_N / (R_N + h)))
    h = _height(p, z, lat)
    return lat, lon, h


def C_ne(lat, lon):
    """DCM from ENU to ECEF, shape (..., 3, 3); columns are E, N, U in ECEF."""
    sl, cl = np.sin(lat), np.cos(lat)
    so, co = np.sin(lon), np.cos(lon)
    zero = np.zeros_like(sl)
    east = np.stack([-so, co, zero], axis=-1)
    north = np.stack([-sl * co, -sl * so, cl], axis=-1)
    up = np.stack([cl * co, cl * so, sl], axis=-1)
    return np.stack([east, north, up], axis=-1)


def gravitation_j2_ecef(r_e):
    """Point-mass + J2 gravitation (no centrifugal term), ECEF, shape (..., 3) [m/s^2]."""
    r_e = np.asarray(r_e, dtype=float)
    r2 = np.einsum("...i,...i->...", r_e, r_e)
    r = np.sqrt(r2)
    s2 = r_e[..., 2] ** 2 / r2
    pre = 1.5 * J2 * A**2 / r2
    k = -GM / (r2 * r)
    gxy = k * (1.0 + pre * (1.0 - 5.0 * s2))
    gz = k * (1.0 + pre * (3.0 - 5.0 * s2))
    return np.stack([gxy * r_e[..., 0], gxy * r_e[..., 1], gz * r_e[..., 2]], axis=-1)


def centrifugal_ecef(r_e):
    """-omega_ie x (omega_ie x r), ECEF, shape (..., 3) [m/s^2]."""
    r_e = np.asarray(r_e, dtype=float)
    w2 = OMEGA_IE**2
    return np.stack(
        [w2 * r_e[..., 0], w2 * r_e[..., 1], np.zeros_like(r_e[..., 2])], axis=-1
    )


def gravity_somigliana(lat, h):
    """Magnitude of WGS-84 normal gravity at height h [m/s^2]."""
    s2 = np.sin(lat) ** 2
    g0 = GAMMA_E * (1.0 + SOMIGLIANA_K * s2) / np.sqrt(1.0 - E2 * s2)
    return g0 * (1.0 - 2.0 / A * (1.0 + F + _M - 2.0 * F * s2) * h + 3.0 / A**2 * h**2)


def gravity_n(lat, lon, h, model="j2"):
    """Gravity (gravitation + centrifugal) in the ENU n-frame, shape (..., 3) [m/s^2].

    Parameters
    ----------
    lat, lon : float or array_like
        Geodetic latitude and longitude [rad].
    h : float or array_like
        Height above the ellipsoid [m].
    model : {"j2", "somigliana"}
        Gravity model, see the module docstring.
    """
    if model == "somigliana":
        g = np.asarray(gravity_somigliana(lat, h), dtype=float)
        zero = np.zeros_like(g)
        return np.stack([zero, zero, -g], axis=-1)
    if model != "j2":
        raise ValueError(f"unknown gravity model {model!r}; use one of {GRAVITY_MODELS}")
    r_e = geodetic_to_ecef(lat, lon, h)
    g_e = gravitation_j2_ecef(r_e) + centrifugal_ecef(r_e)
    return np.einsum("...ji,...j->...i", C_ne(lat, lon), g_e)


def gravitation_ecef(r_e, model="j2"):
    """Gravitation (gravity minus centrifugal) in ECEF for either model [m/s^2]."""
    if model == "j2":
        return gravitation_j2_ecef(r_e)
    lat, lon, h = ecef_to_geodetic(r_e)
    g_n = gravity_n(lat, lon, h, model)
    return np.einsum("...ij,...j->...i", C_ne(lat, lon), g_n) - centrifugal_ecef(r_e)
