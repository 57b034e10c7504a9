"""Coarse (self-)alignment from static-base IMU increments.

Public names
------------
analytic
    The course notes' analytic method (7.2).
double_vector
    Double-vector (TRIAD) alignment: gravity exact, the Earth rate for heading.
inertial_frame
    The inertial-frame (i0) method, which tolerates angular sway.
CoarseResult
    Their result.
check_latitude
    The one latitude check of the self-aligners.
MAX_LAT_DEG, SPECIFIC_FORCE_TOL, MAX_MEAN_RATE
    The limits a static record and its site must meet.

Notes
-----
All three use gravity and the Earth rate as the two reference vectors (ENU
n-frame, RFU b-frame, ``C_bn`` maps b to n; conventions: docs/conventions.md).

* :func:`analytic`: at rest the IMU reads ``f_b = C_nb f_n`` and
  ``omega_ib_b = C_nb omega_ie_n`` with ``f_n = -g_n = [0, 0, g]`` (specific
  force points up). Writing ``T = C_bn`` and solving row by row (errata fixed:
  ``T33 = f_z / g``, and the third product line is ``T13``)::

      T3j = f_j / g
      T2j = (omega_j - T3j Omega sin L) / (Omega cos L)
      T1  = T2 x T3   (T11 = T22 T33 - T23 T32, T12 = T23 T31 - T21 T33,
                       T13 = T21 T32 - T22 T31)

  then orthonormalised. The same solution in matrix form,
  ``C_bn = [f_n, w_n, f_n x w_n] [f_b, w_b, f_b x w_b]^-1``, is what is computed:
  it reduces to the rows above for a vertical ``g_n`` and stays exact for the
  J2 model's sub-arcsecond deflection of gravity from the ellipsoid normal.
* :func:`double_vector`: gravity aligned exactly (primary vector), the Earth
  rate fixing heading (scipy ``Rotation.align_vectors`` with an infinite weight).
* :func:`inertial_frame`: gyros carry the body attitude from t0, and the
  specific force integrated in the body-at-t0 frame is matched by least
  squares (Wahba) to the known rotation of gravity in the Earth-fixed-at-t0 frame.

Error budget (first order, biases resolved in n: ``nabla_n = C_bn nabla_b``,
``eps_n = C_bn eps_b``). TRIAD and i0::

    phi_E = -nabla_N / g,  phi_N = nabla_E / g,
    phi_U = tan L nabla_E / g - eps_E / (Omega cos L)

The analytic method has the same ``phi_N`` and ``phi_U``, but the polar
(SVD) orthonormalisation shares the non-orthogonality of rows 2 and 3 between
them, so the Earth-rate row leaks into the level::

    phi_E = (-nabla_N / g + (eps_U - Omega sin L nabla_U / g) / (Omega cos L)) / 2

(about 1.4 arcmin for a 0.01 deg/h vertical gyro bias at 34 deg): prefer TRIAD.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from sinsalign import earth
from sinsalign.errors import InputError
from sinsalign.io import ImuRecord
from sinsalign.rotations import dcm_to_euler, orthonormalize
from sinsalign.strapdown import Rz, body_frame_integrals
from sinsalign.units import DPH

#: Above this latitude [deg] the horizontal Earth rate Omega cos L is too small to find north.
MAX_LAT_DEG = 89.0
#: A static record's mean specific force is within this fraction of g.
SPECIFIC_FORCE_TOL = 0.05
#: A static record's mean angular rate is below this [rad/s]: 50 Omega_ie leaves room
#: for a MEMS gyro bias (tens of deg/h) and for the residual mean of a sway.
MAX_MEAN_RATE = 50.0 * earth.OMEGA_IE


@dataclass(frozen=True)
class CoarseResult:
    """A coarse alignment.

    Attributes
    ----------
    C_bn : ndarray, shape (3, 3)
        Attitude at the last sample ``t``.
    C_bn0 : ndarray, shape (3, 3)
        Attitude at the start of the record ``t0`` (equal to ``C_bn`` for the
        methods that assume a fixed attitude).
    t0, t : float
        Start of the first increment interval and time of the last sample [s].
    f_b : ndarray, shape (3,)
        Mean specific force over the record, b-frame [m/s^2].
    omega_ib_b : ndarray, shape (3,)
        Mean angular rate over the record, b-frame [rad/s].
    """

    C_bn: np.ndarray
    C_bn0: np.ndarray
    t0: float
    t: float
    f_b: np.ndarray
    omega_ib_b: np.ndarray

    @property
    def euler(self):
        """Pitch, roll, yaw [rad] at the last sample."""
        return tuple(float(a) for a in dcm_to_euler(self.C_bn))

    @property
    def pitch(self):
        return self.euler[0]

    @property
    def roll(self):
        return self.euler[1]

    @property
    def yaw(self):
        return self.euler[2]


@dataclass(frozen=True)
class _Record:
    """An IMU record with its mean rate and specific force and the site's gravity."""

    imu: ImuRecord
    f_b: np.ndarray
    omega_ib_b: np.ndarray
    lat: float
    lon: float
    g_n: np.ndarray


def check_latitude(lat):
    """Reject latitudes where heading cannot be found from the Earth rate.

    Parameters
    ----------
    lat : float
        Geodetic latitude [rad].

    Raises
    ------
    InputError
        Not finite, outside (-90, 90) deg, or beyond ``MAX_LAT_DEG``.
    """
    if not np.isfinite(lat) or abs(lat) >= np.pi / 2:
        raise InputError(f"latitude must be inside (-90, 90) deg, got {np.degrees(lat):g}")
    if abs(lat) > np.radians(MAX_LAT_DEG):
        raise InputError(
            f"latitude {np.degrees(lat):.2f} deg is too close to the pole for self-alignment: "
            f"the horizontal Earth rate Omega cos L ({earth.OMEGA_IE * np.cos(lat):.2e} rad/s) "
            f"cannot give heading beyond |L| = {MAX_LAT_DEG} deg")


def check_site(lat, lon, h):
    """:func:`check_latitude`, and a finite longitude [rad] and height [m].

    Raises
    ------
    InputError
        A bad latitude, or a non-finite longitude or height.
    """
    check_latitude(lat)
    if not (np.isfinite(lon) and np.isfinite(h)):
        raise InputError(f"lon and h must be finite, got {float(lon):g}, {float(h):g}")


def _record(imu, lat, lon, h, gravity):
    if not isinstance(imu, ImuRecord):
        raise TypeError(f"imu must be a sinsalign.io.ImuRecord, got {type(imu).__name__}")
    check_site(lat, lon, h)
    duration = imu.t[-1] - imu.t0
    f_b = imu.dv.sum(axis=0) / duration
    omega_ib_b = imu.dtheta.sum(axis=0) / duration
    g_n = earth.gravity_n(lat, lon, h, gravity)
    return _Record(imu, f_b, omega_ib_b, float(lat), float(lon), g_n)


def _check_static(rec):
    g = np.linalg.norm(rec.g_n)
    f = np.linalg.norm(rec.f_b)
    if abs(f - g) > SPECIFIC_FORCE_TOL * g:
        raise InputError(f"record is not static: mean specific force {f:.4g} m/s^2, "
                         f"expected g = {g:.4g} m/s^2")
    w = np.linalg.norm(rec.omega_ib_b)
    if w > MAX_MEAN_RATE:
        raise InputError(f"record is not static: mean angular rate {w / DPH:.4g} deg/h, "
                         f"expected about the Earth rate {earth.OMEGA_IE / DPH:.4g} deg/h")


def _result(rec, C_bn):
    return CoarseResult(C_bn, C_bn, float(rec.imu.t0), float(rec.imu.t[-1]), rec.f_b,
                        rec.omega_ib_b)


def analytic(imu, lat, lon=0.0, h=0.0, gravity="j2"):
    """The course notes' analytic coarse alignment (see the module's Notes).

    Parameters
    ----------
    imu : ImuRecord
        The static record: angle [rad] and velocity [m/s] increments, b-frame (RFU).
    lat, lon : float
        Geodetic latitude and longitude of the site [rad].
    h : float
        Height above the ellipsoid [m].
    gravity : {"j2", "somigliana"}
        Gravity model of the reference vector.

    Returns
    -------
    CoarseResult

    Raises
    ------
    InputError
        A latitude beyond ``MAX_LAT_DEG``, a non-finite longitude or height, or a
        record whose mean specific force or rate is not that of a body at rest.
    """
    rec = _record(imu, lat, lon, h, gravity)
    _check_static(rec)
    f_n, w_n = -rec.g_n, earth.omega_ie_n(lat)
    N = np.column_stack([f_n, w_n, np.cross(f_n, w_n)])
    B = np.column_stack([rec.f_b, rec.omega_ib_b, np.cross(rec.f_b, rec.omega_ib_b)])
    return _result(rec, orthonormalize(N @ np.linalg.inv(B)))


def double_vector(imu, lat, lon=0.0, h=0.0, gravity="j2"):
    """Double-vector (TRIAD) coarse alignment: gravity exact, Earth rate for heading.

    Parameters and returns as :func:`analytic`.
    """
    rec = _record(imu, lat, lon, h, gravity)
    _check_static(rec)
    rot, _ = Rotation.align_vectors(np.stack([-rec.g_n, earth.omega_ie_n(lat)]),
                                    np.stack([rec.f_b, rec.omega_ib_b]),
                                    weights=[np.inf, 1.0])
    return _result(rec, rot.as_matrix())


def _earth_rotation_integral(tau):
    """int_0^tau Rz(Omega s) ds, shape (m, 3, 3) [s]: maps a fixed ECEF vector to its i0 integral."""
    a = earth.OMEGA_IE * tau
    s, c = np.sin(a) / earth.OMEGA_IE, (1.0 - np.cos(a)) / earth.OMEGA_IE
    z = np.zeros_like(tau)
    return np.stack([np.stack([s, -c, z], -1), np.stack([c, s, z], -1),
                     np.stack([z, z, tau], -1)], axis=-2)


def inertial_frame(imu, lat, lon=0.0, h=0.0, gravity="j2"):
    """Inertial-frame (i0) coarse alignment, for a base that sways but does not travel.

    With e0 the ECEF frame frozen at t0 and b0 the body frame at t0,
    ``C_bn(t) = C_en Rz(-Omega (t - t0)) C_b0^e0 C_b^b0(t)``. The gyros give
    ``C_b^b0(t)``; at rest the specific force integrated in e0 is the known
    ``V_e0(t) = -int Rz(Omega s) ds g_e``, and in b0 it is the measured
    ``V_b0(t) = sum C_b^b0 dv``. ``C_b0^e0`` is the least-squares rotation
    (Wahba, ``Rotation.align_vectors``) taking every ``V_b0(t_k)`` to
    ``V_e0(t_k)``; the vectors' lengths, growing like g t, weight the late
    samples, where the sway velocity is small against them.

    Parameters and returns as :func:`analytic`; ``C_bn0`` of the result is the
    attitude at t0 and ``C_bn`` the one at the last sample. Angular motion of
    any size is allowed; the check is that the mean specific force in the
    inertial frame, ``|V_b0(t)| / (t - t0)``, is g.
    """
    rec = _record(imu, lat, lon, h, gravity)
    C_b0b, dV_b0 = body_frame_integrals(imu.dtheta, imu.dv)
    V_b0 = np.cumsum(dV_b0, axis=0)
    tau = imu.t - imu.t0
    g = np.linalg.norm(rec.g_n)
    f_i = np.linalg.norm(V_b0[-1]) / tau[-1]
    if abs(f_i - g) > SPECIFIC_FORCE_TOL * g:
        raise InputError(f"record is not static: mean specific force {f_i:.4g} m/s^2 in the "
                         f"inertial frame, expected g = {g:.4g} m/s^2")
    C_ne = earth.C_ne(lat, lon)
    V_e0 = -_earth_rotation_integral(tau) @ (C_ne @ rec.g_n)
    rot, _ = Rotation.align_vectors(V_e0, V_b0)
    C_b0e0 = rot.as_matrix()
    C_bn0 = C_ne.T @ C_b0e0
    C_bn = C_ne.T @ Rz(-earth.OMEGA_IE * tau[-1]) @ C_b0e0 @ C_b0b[-1]
    return CoarseResult(C_bn, C_bn0, float(imu.t0), float(imu.t[-1]), rec.f_b, rec.omega_ib_b)
