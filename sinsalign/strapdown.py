"""Strapdown mechanisation from increments, and its exact inverse.

Public names
------------
strapdown
    Mechanise increments from an initial state.
increments_from_trajectory
    Error-free increments that mechanise back into a trajectory.
NavSolution, NAV_COLUMNS
    A navigation solution and its table's columns.
body_frame_integrals, coning_rotvec, sculling_dv, Rz, inertial_to_nav, nav_to_inertial
    The building blocks, shared with the coarse and PI aligners.

Notes
-----
The mechanisation is carried out in an inertial frame (the ECEF frame frozen
at the start time ``t0``), where the equations have no Coriolis or transport
terms and every step can be vectorised:

* attitude: ``C_bi[k] = C_bi[k-1] @ exp([phi_k x])`` with the
  previous-sample coning correction ``phi_k = dtheta_k + dtheta_{k-1} x dtheta_k / 12``,
  composed for all k at once by a parallel prefix product of quaternions;
* velocity: ``v_i[k] = v_i[k-1] + C_bi[k-1] @ dv_sf_k + (G[k-1] + G[k]) dt / 2``
  with rotation and sculling compensation
  ``dv_sf_k = dv_k + dtheta_k x dv_k / 2 + (dtheta_{k-1} x dv_k + dv_{k-1} x dtheta_k) / 12``;
* position: trapezoidal integration of ``v_i``.

The gravitation G depends on the position being computed, so position and
velocity are solved by Picard iteration over chunks short against the Schuler
period (each pass shrinks the error by about ``(omega_s * chunk)^2 / 2``).

:func:`increments_from_trajectory` inverts these equations exactly, so a
trajectory turned into increments and integrated again comes back to rounding
error: that is how error-free IMU data are made from a truth trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from sinsalign import earth
from sinsalign.rotations import dcm_to_euler, dcm_to_rotvec, euler_to_dcm

NAV_COLUMNS = (
    "t_s", "lat_deg", "lon_deg", "h_m", "ve_mps", "vn_mps", "vu_mps",
    "pitch_deg", "roll_deg", "yaw_deg",
)


@dataclass
class NavSolution:
    """A navigation solution (or truth) at times ``t``.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time [s].
    lat, lon : ndarray, shape (n,)
        Geodetic latitude and longitude [rad].
    h : ndarray, shape (n,)
        Height above the WGS-84 ellipsoid [m].
    v_n : ndarray, shape (n, 3)
        Earth-relative velocity, ENU [m/s].
    C_bn : ndarray, shape (n, 3, 3)
        Attitude, body (RFU) to ENU.
    """

    t: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    h: np.ndarray
    v_n: np.ndarray
    C_bn: np.ndarray

    def __len__(self):
        return len(self.t)

    def at(self, k):
        """The solution at index k (scalars), handy as an initial state."""
        return NavSolution(self.t[k], self.lat[k], self.lon[k], self.h[k],
                           self.v_n[k], self.C_bn[k])

    def to_frame(self):
        """The trajectory table (conventions: docs/conventions.md)."""
        pitch, roll, yaw = dcm_to_euler(self.C_bn)
        data = dict(zip(NAV_COLUMNS, (
            self.t, np.degrees(self.lat), np.degrees(self.lon), self.h,
            self.v_n[:, 0], self.v_n[:, 1], self.v_n[:, 2],
            np.degrees(pitch), np.degrees(roll), np.degrees(yaw),
        )))
        return pd.DataFrame(data)

    @classmethod
    def from_frame(cls, df):
        """Inverse of :meth:`to_frame`."""
        a = {c: df[c].to_numpy(dtype=float) for c in NAV_COLUMNS}
        C_bn = euler_to_dcm(np.radians(a["pitch_deg"]), np.radians(a["roll_deg"]),
                            np.radians(a["yaw_deg"]))
        v_n = np.column_stack([a["ve_mps"], a["vn_mps"], a["vu_mps"]])
        return cls(a["t_s"], np.radians(a["lat_deg"]), np.radians(a["lon_deg"]),
                   a["h_m"], v_n, C_bn)


# --- quaternions (scalar first), only what the prefix product needs -------------------

def _quat_mul(p, q):
    pw, px, py, pz = np.moveaxis(p, -1, 0)
    qw, qx, qy, qz = np.moveaxis(q, -1, 0)
    return np.stack([
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    ], axis=-1)


def _quat_from_rotvec(v):
    angle = np.linalg.norm(v, axis=-1)
    half = 0.5 * angle
    # sin(x/2)/x, with its series where x is tiny (increments often are).
    small = angle < 1e-6
    k = np.where(small, 0.5 - angle**2 / 48.0, np.sin(half) / np.where(small, 1.0, angle))
    return np.concatenate([np.cos(half)[..., None], v * k[..., None]], axis=-1)


def _quat_to_dcm(q):
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=-2)


def _prefix_product(q):
    """Inclusive prefix product q[0] q[1] ... q[k] for all k (Hillis-Steele scan)."""
    q = q.copy()
    shift = 1
    while shift < len(q):
        q[shift:] = _quat_mul(q[:-shift], q[shift:])
        shift *= 2
    return q


def _rot_z(v, angle):
    """Rotate vectors v (n, 3) about z by angle (n,)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.column_stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1], v[:, 2]])


def Rz(angle):
    """Rotation matrices about z by ``angle`` (the Earth's rotation), shape (..., 3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1),
                     np.stack([z, z, o], -1)], axis=-2)


def _previous(x):
    """x shifted one sample later, with zeros at the start (no sample before the first)."""
    out = np.zeros_like(x)
    out[1:] = x[:-1]
    return out


def coning_rotvec(dtheta):
    """Attitude increments with the previous-sample coning correction, shape (n, 3)."""
    return dtheta + np.cross(_previous(dtheta), dtheta) / 12.0


def sculling_dv(dtheta, dv):
    """Specific-force velocity increments in the b-frame at the interval start, shape (n, 3)."""
    return (dv + 0.5 * np.cross(dtheta, dv)
            + (np.cross(_previous(dtheta), dv) + np.cross(_previous(dv), dtheta)) / 12.0)


def body_frame_integrals(dtheta, dv):
    """Body attitude and specific-force increments relative to the body frame at the start.

    The start body frame b0 is frozen in inertial space; coning and sculling are
    compensated as in :func:`strapdown`.

    Parameters
    ----------
    dtheta, dv : ndarray, shape (n, 3)
        Angle [rad] and velocity [m/s] increments.

    Returns
    -------
    C_b0b : ndarray, shape (n + 1, 3, 3)
        ``C_b^b0`` at the start (identity) and at every sample.
    dV_b0 : ndarray, shape (n, 3)
        Specific-force velocity increment of every interval, in b0 [m/s].
    """
    q = _prefix_product(_quat_from_rotvec(coning_rotvec(dtheta)))
    C_b0b = np.concatenate([np.eye(3)[None], _quat_to_dcm(q)])
    dV_b0 = np.einsum("kij,kj->ki", C_b0b[:-1], sculling_dv(dtheta, dv))
    return C_b0b, dV_b0


def _gravitation_i(r_i, tau, model):
    """Gravitation in the start-time inertial frame at positions r_i and times tau."""
    r_e = _rot_z(r_i, -earth.OMEGA_IE * tau)
    return _rot_z(earth.gravitation_ecef(r_e, model), earth.OMEGA_IE * tau)


def _integrate_translation(tau, dV_i, r0, v0, model, chunk_s, tol_m=1e-7, max_iter=30):
    """Velocity and position in the inertial frame at every sample (index 0 = start)."""
    n = len(tau)
    r_i = np.empty((n, 3))
    v_i = np.empty((n, 3))
    r_i[0], v_i[0] = r0, v0
    start = 0
    while start < n - 1:
        # |tau| grows in either time direction (a backward pass has tau decreasing).
        stop = int(np.searchsorted(np.abs(tau), abs(tau[start]) + chunk_s, side="right"))
        stop = max(min(stop, n), start + 2)
        seg = slice(start, stop)
        dt = np.diff(tau[seg])
        r = r_i[start] + np.outer(tau[seg] - tau[start], v_i[start])  # first guess
        for _ in range(max_iter):
            G = _gravitation_i(r, tau[seg], model)
            dv_tot = dV_i[start:stop - 1] + 0.5 * (G[:-1] + G[1:]) * dt[:, None]
            v = np.vstack([v_i[start], v_i[start] + np.cumsum(dv_tot, axis=0)])
            dr = 0.5 * (v[:-1] + v[1:]) * dt[:, None]
            r_new = np.vstack([r_i[start], r_i[start] + np.cumsum(dr, axis=0)])
            change = np.max(np.abs(r_new - r))
            r = r_new
            if change < tol_m:
                break
        else:
            raise RuntimeError("strapdown gravitation iteration did not converge")
        r_i[seg], v_i[seg] = r, v
        start = stop - 1
    return r_i, v_i


def strapdown(t, dtheta, dv, init, gravity="j2", chunk_s=60.0):
    """Integrate IMU increments from an initial state.

    Parameters
    ----------
    t : ndarray, shape (n,)
        End time of each increment's interval [s], monotonic: increasing, or
        decreasing for a backward (reverse-time) pass over stored data, whose
        increments are then the recorded ones reversed in order and negated.
    dtheta, dv : ndarray, shape (n, 3)
        Angle [rad] and velocity [m/s] increments, b-frame (RFU).
    init : NavSolution
        State at the start time ``init.t`` (scalars), one interval before ``t[0]``
        in the direction of integration.
    gravity : {"j2", "somigliana"}
        Gravity model of the mechanisation.
    chunk_s : float
        Length of the Picard-iteration chunks [s].

    Returns
    -------
    NavSolution
        n + 1 samples: the initial state, then the state at every ``t[k]``.
    """
    t = np.asarray(t, dtype=float)
    dtheta = np.asarray(dtheta, dtype=float)
    dv = np.asarray(dv, dtype=float)
    tau = np.concatenate([[0.0], t - init.t])

    C_ne0 = earth.C_ne(init.lat, init.lon)
    r_e0 = earth.geodetic_to_ecef(init.lat, init.lon, init.h)
    omega = np.array([0.0, 0.0, earth.OMEGA_IE])
    v_i0 = C_ne0 @ init.v_n + np.cross(omega, r_e0)

    C_b0b, dV_b0 = body_frame_integrals(dtheta, dv)
    C_bi0 = C_ne0 @ init.C_bn
    C_bi = C_bi0 @ C_b0b
    dV_i = dV_b0 @ C_bi0.T

    r_i, v_i = _integrate_translation(tau, dV_i, r_e0, v_i0, gravity, chunk_s)
    return inertial_to_nav(init.t + tau, tau, r_i, v_i, C_bi)


def inertial_to_nav(t, tau, r_i, v_i, C_bi):
    """Inverse of :func:`nav_to_inertial`: states in the start-time inertial frame to a NavSolution.

    ``tau`` is the time since the inertial frame was frozen (ECEF at tau = 0).
    """
    angle = -earth.OMEGA_IE * tau
    r_e = _rot_z(r_i, angle)
    omega = np.array([0.0, 0.0, earth.OMEGA_IE])
    v_e = _rot_z(v_i - np.cross(omega, r_i), angle)
    lat, lon, h = earth.ecef_to_geodetic(r_e)
    C_en = np.swapaxes(earth.C_ne(lat, lon), -1, -2)
    v_n = np.einsum("kij,kj->ki", C_en, v_e)
    C_bn = C_en @ Rz(angle) @ C_bi
    return NavSolution(t, lat, lon, h, v_n, C_bn)


def nav_to_inertial(nav):
    """A trajectory in the inertial frame frozen at its first sample (ECEF then).

    Returns
    -------
    tau : ndarray, shape (n,)
        Time since the first sample [s].
    r_i, v_i : ndarray, shape (n, 3)
        Inertial position [m] and velocity [m/s].
    C_bi : ndarray, shape (n, 3, 3)
        Body-to-inertial attitude.
    """
    tau = nav.t - nav.t[0]
    angle = earth.OMEGA_IE * tau
    r_e = earth.geodetic_to_ecef(nav.lat, nav.lon, nav.h)
    C_ne = earth.C_ne(nav.lat, nav.lon)
    v_e = np.einsum("kij,kj->ki", C_ne, nav.v_n)
    omega = np.array([0.0, 0.0, earth.OMEGA_IE])
    r_i = _rot_z(r_e, angle)
    v_i = _rot_z(v_e + np.cross(omega, r_e), angle)
    C_bi = Rz(angle) @ C_ne @ nav.C_bn
    return tau, r_i, v_i, C_bi


def _fixed_point(update, x0, max_iter=60):
    """Iterate x = update(x) to rounding level; the maps used here contract by |dtheta| or less."""
    x = x0
    scale = np.max(np.abs(x0)) + 1e-300
    for _ in range(max_iter):
        x_new = update(x)
        if np.max(np.abs(x_new - x)) <= 1e-15 * scale:
            return x_new
        x = x_new
    raise RuntimeError("increment inversion did not converge (increments too large?)")


def _invert_coning(phi):
    """dtheta such that coning_rotvec(dtheta) == phi."""
    return _fixed_point(lambda d: phi - np.cross(_previous(d), d) / 12.0, phi)


def _invert_sculling(dtheta, dv_sf):
    """dv such that sculling_dv(dtheta, dv) == dv_sf."""
    prev_dtheta = _previous(dtheta)

    def update(dv):
        return dv_sf - (0.5 * np.cross(dtheta, dv)
                        + (np.cross(prev_dtheta, dv) + np.cross(_previous(dv), dtheta)) / 12.0)

    return _fixed_point(update, dv_sf)


def increments_from_trajectory(nav, gravity="j2"):
    """Error-free IMU increments that :func:`strapdown` integrates back into ``nav``.

    Parameters
    ----------
    nav : NavSolution
        Trajectory sampled at ``nav.t`` (n + 1 samples); the increments span
        the intervals between consecutive samples.
    gravity : {"j2", "somigliana"}
        Gravity model the increments are made for.

    Returns
    -------
    t : ndarray, shape (n,)
        End time of each interval [s].
    dtheta, dv : ndarray, shape (n, 3)
        Angle [rad] and velocity [m/s] increments, b-frame.
    """
    tau, r_i, v_i, C_bi = nav_to_inertial(nav)

    # Attitude: phi_k = log(C_bi[k-1]^T C_bi[k]); then undo the coning term.
    phi = dcm_to_rotvec(np.swapaxes(C_bi[:-1], -1, -2) @ C_bi[1:])
    dtheta = _invert_coning(phi)

    # Velocity: remove gravitation, rotate to b, undo rotation and sculling terms.
    dt = np.diff(tau)
    G = _gravitation_i(r_i, tau, gravity)
    dV_i = np.diff(v_i, axis=0) - 0.5 * (G[:-1] + G[1:]) * dt[:, None]
    dv_sf = np.einsum("kji,kj->ki", C_bi[:-1], dV_i)
    dv = _invert_sculling(dtheta, dv_sf)
    return nav.t[1:].copy(), dtheta, dv
