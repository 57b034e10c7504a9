"""The master INS: the navigation solution a transfer alignment takes as its reference.

It is a free-inertial strapdown (:func:`sinsalign.strapdown.strapdown`, J2 gravity like the
truth) of the corrupted master IMU, started from the true initial state plus small
initial errors (a well-aligned navigation-grade INS: a few arcsec of attitude, decimetres of
position, centimetres per second of velocity).

A free-inertial INS drifts: horizontally it oscillates with the Schuler period (84 min),
bounded by the sensor errors (a 50 ug accelerometer bias gives at most about 0.1 m/s and
a 3 arcsec tilt about 0.15 m/s), and its vertical channel is unstable (time constant
sqrt(R / 2 g) of about 9.5 min). Over the few minutes of a transfer alignment, with a
navigation-grade master, both are small; for records much longer than ~10 min the vertical
channel should be aided (not done here: no baro damping yet).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sinsalign import earth
from sinsalign.units import ARCSEC
from sinsalign.rotations import apply_misalignment, misalignment
from sinsalign.strapdown import NavSolution, strapdown
from sinsalign.transfer.bus import wrap_pi

__all__ = ["InitialErrorSigmas", "InitialErrors", "draw_initial_errors", "perturb",
           "run_master_ins", "nav_errors"]


@dataclass(frozen=True)
class InitialErrorSigmas:
    """1-sigma initial errors of the master INS.

    Attributes
    ----------
    attitude_arcsec : (3,) float
        Misalignment phi [E, N, U], arcsec.
    position_m : (3,) float
        Position error [E, N, U], m.
    velocity_mps : (3,) float
        Velocity error [E, N, U], m/s.
    """

    attitude_arcsec: tuple = (3.0, 3.0, 6.0)
    position_m: tuple = (0.3, 0.3, 0.3)
    velocity_mps: tuple = (0.01, 0.01, 0.01)


@dataclass(frozen=True)
class InitialErrors:
    """One draw of the initial errors (SI): ``phi`` [rad], ``dr_n`` [m], ``dv_n`` [m/s], ENU."""

    phi: np.ndarray
    dr_n: np.ndarray
    dv_n: np.ndarray

    def to_dict(self):
        """JSON-ready values in the manifest's units."""
        return {"phi_arcsec": (self.phi / ARCSEC).tolist(), "position_m": self.dr_n.tolist(),
                "velocity_mps": self.dv_n.tolist()}


def draw_initial_errors(rng, sigmas=InitialErrorSigmas()):
    """Gaussian initial errors with the stated sigmas (drawn: attitude, position, velocity)."""
    return InitialErrors(
        phi=rng.normal(0.0, 1.0, 3) * np.asarray(sigmas.attitude_arcsec) * ARCSEC,
        dr_n=rng.normal(0.0, 1.0, 3) * np.asarray(sigmas.position_m),
        dv_n=rng.normal(0.0, 1.0, 3) * np.asarray(sigmas.velocity_mps),
    )


def perturb(state, errors):
    """A single-sample NavSolution with the initial errors applied.

    Attitude ``exp(-[phi x]) C_bn`` (phi convention: docs/conventions.md), position moved
    by ``dr_n`` metres ENU, velocity plus ``dv_n``.
    """
    R_M, R_N = earth.radii(state.lat)
    lat = state.lat + errors.dr_n[1] / (R_M + state.h)
    lon = state.lon + errors.dr_n[0] / ((R_N + state.h) * np.cos(state.lat))
    return NavSolution(state.t, lat, lon, state.h + errors.dr_n[2],
                       np.asarray(state.v_n) + errors.dv_n,
                       apply_misalignment(state.C_bn, errors.phi))


def run_master_ins(t, dtheta, dv, truth_start, errors, gravity="j2"):
    """Free-inertial master INS through the record.

    Parameters
    ----------
    t : ndarray, shape (n,)
        IMU time stamps (interval ends) [s].
    dtheta, dv : ndarray, shape (n, 3)
        Master IMU increments [rad, m/s].
    truth_start : NavSolution
        True master state at the record's start (single sample, ``truth_start.t < t[0]``).
    errors : InitialErrors
    gravity : {"j2", "somigliana"}
        Gravity model of the mechanisation.

    Returns
    -------
    NavSolution
        n + 1 samples (start, then every IMU time).
    """
    return strapdown(t, dtheta, dv, perturb(truth_start, errors), gravity=gravity)


def nav_errors(nav, truth):
    """Errors of a navigation solution against the truth at the same times.

    Returns
    -------
    dict
        ``position_m`` (n, 3) ENU [m], ``velocity_mps`` (n, 3) ENU [m/s], ``phi_rad`` (n, 3)
        misalignment [E, N, U] (``log(C_true C_est^T)``).
    """
    if len(nav) != len(truth) or np.max(np.abs(nav.t - truth.t)) > 1e-9:
        raise ValueError("nav: the solution and the truth must share their times")
    R_M, R_N = earth.radii(truth.lat)
    dr = np.column_stack([wrap_pi(nav.lon - truth.lon) * (R_N + truth.h) * np.cos(truth.lat),
                          (nav.lat - truth.lat) * (R_M + truth.h), nav.h - truth.h])
    return {"position_m": dr, "velocity_mps": nav.v_n - truth.v_n,
            "phi_rad": misalignment(truth.C_bn, nav.C_bn)}
