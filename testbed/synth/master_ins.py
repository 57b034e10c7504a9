"""The master INS: the navigation solution a transfer alignment takes as its reference.

It is a strapdown (:func:`sinsalign.strapdown.strapdown`, J2 gravity like the truth) of the
corrupted master IMU, started from the true initial state plus small initial errors (a
well-aligned navigation-grade INS: a few arcsec of attitude, decimetres of position,
centimetres per second of velocity), with a baro-inertial vertical channel as aircraft INS
have (:func:`baro_aided`).

Horizontally the INS is free-inertial: it oscillates with the Schuler period (84 min),
bounded by the sensor errors (a 50 ug accelerometer bias gives up to b / omega_s = 0.4 m/s,
a 3 arcsec tilt 0.12 m/s; on the 600 s ``wing-rock-s-turn`` flight, 12 seeds, 0.41 and
0.32 m/s RMS east and north at 600 s). A free-inertial vertical channel is unstable (time
constant sqrt(R / 2 g) of about 9.5 min): on the same flight it reached up to 0.6 m/s and
170 m (3 seeds). The vertical channel is therefore damped by a barometric altimeter through
a third-order loop (:class:`BaroAiding`: gains, baro error model; 0.027 m/s and 5.6 m RMS
at worst over the 600 s, 12 seeds).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import schur
from scipy.signal import cont2discrete, lfilter

from sinsalign import earth
from sinsalign.units import ARCSEC, G0
from sinsalign.rotations import apply_misalignment, misalignment
from sinsalign.strapdown import NavSolution, strapdown
from sinsalign.rotations import wrap_pi

__all__ = ["InitialErrorSigmas", "InitialErrors", "draw_initial_errors", "perturb",
           "BaroAiding", "BARO", "baro_heights", "baro_aided", "run_master_ins", "nav_errors"]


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


@dataclass(frozen=True)
class BaroAiding:
    """Baro-inertial vertical channel: the loop and the barometric altimeter's errors.

    The loop (a classic third-order baro-inertial loop) on the baro height ``h_b`` sampled
    at ``rate_hz``, with ``e = h - h_b``::

        dh/dt = v_u - k1 e,   dv_u/dt = a_u - k2 e - a_hat,   da_hat/dt = k3 e

    ``a_hat`` estimates the vertical acceleration error (accelerometer bias, gravity model).
    With the free channel's gravity feedback ``+2 g / R dh`` the error equation is
    ``s^3 + k1 s^2 + (k2 - 2 g / R) s + k3``; the gains put its three poles at
    ``-1 / time_constant_s``: ``k1 = 3 p``, ``k2 = 3 p^2 + 2 g / R``, ``k3 = p^3``. A
    vertical accelerometer bias b then gives the height error ``b t^2 exp(-p t) / 2``
    (peak ``2 b / (e p)^2`` at ``t = 2 / p``: 0.33 m for 50 ug), the vertical-velocity
    error ``b (t + p t^2) exp(-p t)`` (peak 0.84 b / p at p t = 1.618: 0.021 m/s) and no
    steady error; a constant baro error passes to the height in full, not to the velocity.

    Baro errors: the altimeter is set at the alignment (error 0 at the start), then its
    error grows at a rate that is a first-order Gauss-Markov process (standard deviation
    ``rate_sigma_mps``, correlation time ``rate_tau_s``, stationary from the start): the
    pressure field along the track, 1 hPa per 100 km (8 m) crossed at 200 m/s giving
    0.016 m/s. White noise ``noise_m`` per sample (static-source and quantisation) adds to
    it. A steady rate passes to the vertical velocity in full.

    Attributes
    ----------
    time_constant_s : float
        Time constant of the loop's triple pole, s.
    rate_hz : float
        Baro sampling rate and loop update rate, Hz.
    rate_sigma_mps, rate_tau_s : float
        Gauss-Markov rate of the baro height error: sigma [m/s] and correlation time [s].
    noise_m : float
        White noise of each baro sample, m.
    """

    time_constant_s: float = 50.0
    rate_hz: float = 10.0
    rate_sigma_mps: float = 0.01
    rate_tau_s: float = 1800.0
    noise_m: float = 0.3

    def gains(self):
        """(k1 [1/s], k2 [1/s^2], k3 [1/s^3]) of the loop."""
        p = 1.0 / self.time_constant_s
        return 3.0 * p, 3.0 * p * p + _GRAVITY_GRADIENT, p ** 3

    def to_dict(self):
        """JSON-ready description for the run manifest."""
        k1, k2, k3 = self.gains()
        return {"aiding": "baro, third-order loop", "time_constant_s": self.time_constant_s,
                "rate_hz": self.rate_hz, "k1_per_s": k1, "k2_per_s2": k2, "k3_per_s3": k3,
                "baro_error_rate_sigma_mps": self.rate_sigma_mps,
                "baro_error_rate_tau_s": self.rate_tau_s, "baro_noise_m": self.noise_m}


#: The master INS's vertical channel (every fly run).
BARO = BaroAiding()
#: Free-air gradient of gravity, 2 g / R [1/s^2]: the free vertical channel's instability.
_GRAVITY_GRADIENT = 2.0 * G0 / earth.A


def baro_heights(truth, rng, aiding=BARO, errors=True):
    """Baro altimeter samples along a true trajectory.

    Parameters
    ----------
    truth : NavSolution
        True master trajectory (its height [m] is interpolated to the baro times).
    rng : numpy.random.Generator
    aiding : BaroAiding
    errors : bool
        False: error-free baro (for ideal sensors).

    Returns
    -------
    t_b : ndarray, shape (m,)
        Baro times from ``truth.t[0]`` every ``1 / rate_hz`` [s].
    h_b : ndarray, shape (m,)
        Baro heights [m].
    """
    dt = 1.0 / aiding.rate_hz
    n = int(np.floor((truth.t[-1] - truth.t[0]) / dt + 1e-9))
    t_b = truth.t[0] + dt * np.arange(n + 1)
    h_b = np.interp(t_b, truth.t, truth.h)
    if not errors:
        return t_b, h_b
    phi = np.exp(-dt / aiding.rate_tau_s)
    w = rng.standard_normal(len(t_b)) * aiding.rate_sigma_mps * np.sqrt(1.0 - phi * phi)
    w[0] = rng.standard_normal() * aiding.rate_sigma_mps          # stationary start
    rate = lfilter([1.0], [1.0, -phi], w)
    drift = np.concatenate([[0.0], np.cumsum(rate[:-1]) * dt])    # set at the alignment
    return t_b, h_b + drift + rng.standard_normal(len(t_b)) * aiding.noise_m


def baro_aided(nav, t_b, h_b, aiding=BARO):
    """A free-inertial solution with its vertical channel aided by baro heights.

    The aided channel is the free one plus a correction ``x = [dh, dv_u, a_hat]`` that obeys
    the loop of :class:`BaroAiding` linearised about the free solution (gravity feedback
    ``2 g / R dh``), driven by ``u = h_free - h_b``: ``dx/dt = A x + B u`` with
    ``A = [[-k1, 1, 0], [2 g / R - k2, 0, -1], [k3, 0, 0]]`` and ``B = [-k1, -k2, k3]``.
    Discretised exactly for ``u`` linear between baro samples (first-order hold: no lag
    behind the free solution's growing error), run by :func:`_linear_recursion`, and
    interpolated linearly to the INS times (the correction is smooth: its error is below
    1e-5 m), extrapolated after the last baro sample. The horizontal channels stay
    free-inertial (their coupling to the vertical velocity, ``2 Omega cos L v_u``, is not
    corrected: under 1e-4 of the vertical velocity error, in m/s^2).

    Parameters
    ----------
    nav : NavSolution
        Free-inertial solution, n samples.
    t_b, h_b : ndarray, shape (m,)
        Baro times (uniform, ``1 / aiding.rate_hz`` apart, from ``nav.t[0]``) [s] and
        heights [m] (:func:`baro_heights`).
    aiding : BaroAiding

    Returns
    -------
    NavSolution
        ``nav`` with ``h`` and the up velocity corrected.
    """
    k1, k2, k3 = aiding.gains()
    A = np.array([[-k1, 1.0, 0.0], [_GRAVITY_GRADIENT - k2, 0.0, -1.0], [k3, 0.0, 0.0]])
    B = np.array([[-k1], [-k2], [k3]])
    Ad, Bd, _, Dd, _ = cont2discrete((A, B, np.eye(3), np.zeros((3, 1))),
                                      1.0 / aiding.rate_hz, method="foh")
    u = np.interp(t_b, nav.t, nav.h) - h_b
    # the hold's state xi: x = xi + Dd u (Cd = I); the correction starts at 0
    d = Dd[:, 0]
    x = _linear_recursion(Ad, Bd[:, 0], u, -d * u[0]) + np.outer(u, d)
    # linear in time between baro samples, and after the last one (the end of the record)
    slope = (x[-1] - x[-2]) * aiding.rate_hz if len(t_b) > 1 else np.zeros(3)
    after = np.maximum(nav.t - t_b[-1], 0.0)
    dh, dv = (np.interp(nav.t, t_b, x[:, i]) + after * slope[i] for i in (0, 1))
    v_n = np.array(nav.v_n, dtype=float, copy=True)
    v_n[:, 2] += dv
    return NavSolution(nav.t, nav.lat, nav.lon, nav.h + dh, v_n, nav.C_bn)


def _linear_recursion(Ad, bd, u, x0):
    """States of ``x[k+1] = Ad x[k] + bd u[k]`` from ``x[0] = x0``, shape (m, 3).

    The loop's triple pole makes its transfer-function polynomials ill-conditioned (poles
    near 1 - p dt); in the complex Schur basis ``Ad = Q T Q^H`` (T upper triangular,
    backward stable) the recursion is a cascade of first-order IIR filters, last state
    first, each run by ``lfilter`` plus its free response ``z0 T_ii^k``.
    """
    T, Q = schur(Ad, output="complex")
    g, z0 = Q.conj().T @ bd, Q.conj().T @ x0
    k = np.arange(len(u))
    z = np.zeros((len(bd), len(u)), dtype=complex)
    for i in reversed(range(len(bd))):
        drive = g[i] * u + T[i, i + 1:] @ z[i + 1:]
        z[i] = lfilter([0.0, 1.0], [1.0, -T[i, i]], drive) + z0[i] * T[i, i] ** k
    return (Q @ z).real.T


def run_master_ins(t, dtheta, dv, truth_start, errors, gravity="j2", baro=None):
    """The master INS through the record.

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
    baro : (t_b, h_b) or None
        Baro samples (:func:`baro_heights`) aiding the vertical channel with :data:`BARO`;
        None: free-inertial.

    Returns
    -------
    NavSolution
        n + 1 samples (start, then every IMU time).
    """
    nav = strapdown(t, dtheta, dv, perturb(truth_start, errors), gravity=gravity)
    return nav if baro is None else baro_aided(nav, *baro)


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
