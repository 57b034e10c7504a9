"""Wing flexure and vibration between the master and the slave IMU.

The flexure angle ``theta(t)`` (master-body RFU axes, rad) enters the slave attitude as
``C_s^m = exp([(mu + theta) x])`` (DESIGN.md). It is the sum of

* **quasi-static bending** driven by the wing load: ``theta_qs = b (n(t) - 1)`` with ``b``
  the configured bending per g [rad/g] and ``n`` the load factor of the flight [g]; the
  load factor is interpolated by a cubic spline, whose derivatives give ``theta_qs_dot``;
* **dynamic flexure**: per axis a second-order Gauss-Markov process
  ``theta'' + 2 beta theta' + beta^2 theta = w``, ``beta = 2.146 / tau``, white ``w`` of PSD
  ``q = 4 beta^3 sigma^2`` (stationary std ``sigma``, std of ``theta'`` ``beta sigma``;
  its autocorrelation ``sigma^2 exp(-beta|l|)(1 + beta|l|)`` falls to 1/e at lag ``tau``),
  discretised exactly (Van Loan) and started stationary;
* **angular vibration**: sinusoidal modes plus band-limited broadband vibration.

The slave also moves: the bending displaces it by ``d_bend = SPAN_FACTOR * (theta_b x r)``
(``theta_b`` the bending part, quasi-static + dynamic, ``r`` the rigid lever arm), and the
linear vibration adds ``d_vib``.

Vibration is a sum of cosines (angles and displacements, with their exact derivatives):
each discrete mode acts on all three axes with the mode's amplitude and an independent
random phase per axis; broadband vibration is a random-phase multisine of
:data:`BROADBAND_TONES` tones per axis at random frequencies in the vibration's band,
with equal amplitudes giving the configured RMS (linear: acceleration; angular: rate).
Everything is analytic in time, so it can be evaluated at any rate.

The engine-driven **airframe vibration** at the master (:func:`airframe_vibration`, from a
scenario's ``sensors.engine_vibration``) is built the same way -- the same mode and broadband
multisines -- but as a rigid-body oscillation of the master: an angle ``alpha`` and a
displacement ``d`` in master-body axes (:func:`testbed.slave.vibrated_truth`), which the
slave inherits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.linalg import expm
from scipy.signal import lfilter

from sinsalign.gauss_markov import BETA_PER_TAU
from sinsalign.units import ARCMIN

__all__ = ["SPAN_FACTOR", "BROADBAND_TONES", "BETA_PER_TAU",
           "FlexureMotion", "Multisine", "gm2_discrete", "gauss_markov2", "quasi_static",
           "vibration_multisines", "flexure_motion", "AirframeVibration",
           "airframe_vibration"]

#: Tip deflection / (tip slope * span) of a uniformly loaded cantilever (w L^4/8EI over
#: w L^3/6EI times L): the bending displacement is this fraction of a rigid rotation's.
SPAN_FACTOR = 0.75
#: Tones per axis of the broadband multisine.
BROADBAND_TONES = 32
#: beta * tau of the second-order Gauss-Markov model (autocorrelation 1/e at lag tau).


@dataclass
class FlexureMotion:
    """Flexure of the slave relative to the master, master-body (RFU) axes, at times t.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time [s].
    theta, theta_dot, theta_ddot : ndarray, shape (n, 3)
        Flexure angle [rad] (bending + vibration, without mu) and its first and second time
        derivatives [rad/s, rad/s^2]. ``theta_ddot`` of the Gauss-Markov part is the ODE's
        deterministic part ``-2 beta theta' - beta^2 theta`` (the white drive has no finite
        value).
    d, d_dot : ndarray, shape (n, 3)
        Displacement of the slave from its rigid position [m] and its rate [m/s].
    """

    t: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    theta_ddot: np.ndarray
    d: np.ndarray
    d_dot: np.ndarray


def _vec3(value, name, positive=False, nonnegative=False):
    v = np.broadcast_to(np.asarray(value, dtype=float), (3,)).copy()
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name}: must be finite, got {v}")
    if positive and np.any(v <= 0):
        raise ValueError(f"{name}: must be > 0, got {v}")
    if nonnegative and np.any(v < 0):
        raise ValueError(f"{name}: must be >= 0, got {v}")
    return v


def _uniform_step(t):
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) < 2:
        raise ValueError("t: need a 1-D array of at least 2 times")
    dt = np.diff(t)
    h = (t[-1] - t[0]) / (len(t) - 1)
    if h <= 0 or np.max(np.abs(dt - h)) > 1e-6 * h:
        raise ValueError("t: times must be uniformly spaced and increasing")
    return t, h


# --- second-order Gauss-Markov -----------------------------------------------------------

def gm2_discrete(beta, sigma, dt):
    """Exact discretisation of ``theta'' + 2 beta theta' + beta^2 theta = w``.

    Parameters
    ----------
    beta : float
        Damping rate [1/s] (> 0).
    sigma : float
        Stationary standard deviation of theta.
    dt : float
        Sample interval [s].

    Returns
    -------
    Phi : ndarray, shape (2, 2)
        State transition of x = [theta, theta'] over dt.
    Qd : ndarray, shape (2, 2)
        Covariance of the noise accumulated over dt (Van Loan), white-noise PSD
        ``q = 4 beta^3 sigma^2``.
    """
    A = np.array([[0.0, 1.0], [-beta**2, -2.0 * beta]])
    Qc = np.array([[0.0, 0.0], [0.0, 4.0 * beta**3 * sigma**2]])
    M = np.block([[-A, Qc], [np.zeros((2, 2)), A.T]]) * dt
    E = expm(M)
    Phi = E[2:, 2:].T
    Qd = Phi @ E[:2, 2:]
    return Phi, 0.5 * (Qd + Qd.T)


def _homogeneous(beta, x0, tk):
    """expm(A t) x0 in closed form (repeated eigenvalue -beta), shape (n, 2)."""
    e = np.exp(-beta * tk)
    th = e * ((1.0 + beta * tk) * x0[0] + tk * x0[1])
    thd = e * (-beta**2 * tk * x0[0] + (1.0 - beta * tk) * x0[1])
    return np.column_stack([th, thd])


def _gm2_axis(rng, n, dt, beta, sigma):
    """theta, theta' (n, 2) of one axis, stationary start."""
    if sigma == 0.0:
        return np.zeros((n, 2))
    Phi, Qd = gm2_discrete(beta, sigma, dt)
    L = np.linalg.cholesky(Qd)
    x0 = rng.normal(size=2) * np.array([sigma, beta * sigma])
    u = rng.normal(size=(n, 2)) @ L.T      # u_k drives x_{k+1} = Phi x_k + u_k
    a = [1.0, -np.trace(Phi), np.linalg.det(Phi)]
    th = lfilter([0.0, 1.0, -Phi[1, 1]], a, u[:, 0]) + lfilter([0.0, 0.0, Phi[0, 1]], a, u[:, 1])
    thd = lfilter([0.0, 0.0, Phi[1, 0]], a, u[:, 0]) + lfilter([0.0, 1.0, -Phi[0, 0]], a, u[:, 1])
    return np.column_stack([th, thd]) + _homogeneous(beta, x0, dt * np.arange(n))


def gauss_markov2(rng, t, sigma, tau):
    """Second-order Gauss-Markov flexure angles, per axis, at uniformly spaced times.

    Parameters
    ----------
    rng : numpy.random.Generator
    t : ndarray, shape (n,)
        Uniformly spaced times [s].
    sigma : array_like, shape (3,)
        Stationary standard deviation per axis [rad] (>= 0).
    tau : array_like, shape (3,)
        Correlation time per axis [s] (> 0), ``beta = 2.146 / tau``.

    Returns
    -------
    theta, theta_dot, theta_ddot : ndarray, shape (n, 3)
        Angle [rad], rate [rad/s] and the ODE's deterministic acceleration [rad/s^2].
    """
    t, h = _uniform_step(t)
    sigma = _vec3(sigma, "sigma", nonnegative=True)
    beta = BETA_PER_TAU / _vec3(tau, "tau", positive=True)
    x = np.stack([_gm2_axis(rng, len(t), h, beta[i], sigma[i]) for i in range(3)], axis=1)
    theta, theta_dot = x[..., 0], x[..., 1]
    return theta, theta_dot, -2.0 * beta * theta_dot - beta**2 * theta


# --- quasi-static bending ----------------------------------------------------------------

def quasi_static(t_nodes, load_factor_g, bending_rad_per_g, t):
    """Quasi-static bending angle ``b (n - 1)`` and its derivatives at times t.

    Parameters
    ----------
    t_nodes : ndarray, shape (m,)
        Times of the load-factor samples [s].
    load_factor_g : ndarray, shape (m,)
        Load factor [g] (specific force along body-up over standard gravity).
    bending_rad_per_g : array_like, shape (3,)
        Bending angle per g above 1 g, per master-body axis [rad/g].
    t : ndarray, shape (n,)
        Evaluation times [s], inside ``t_nodes``' span.

    Returns
    -------
    theta, theta_dot, theta_ddot : ndarray, shape (n, 3)
    """
    b = _vec3(bending_rad_per_g, "bending_rad_per_g")
    n_g = np.asarray(load_factor_g, dtype=float)
    if n_g.shape != np.shape(t_nodes) or not np.all(np.isfinite(n_g)):
        raise ValueError("load_factor_g: must be finite, one value per node time")
    spline = CubicSpline(t_nodes, n_g - 1.0)
    return tuple(np.outer(spline(t, nu), b) for nu in (0, 1, 2))


# --- vibration ---------------------------------------------------------------------------

@dataclass
class Multisine:
    """Per-axis sums of cosines ``x_i(t) = sum_k a_ik cos(w_ik t + p_ik)``.

    Attributes
    ----------
    amplitude, omega, phase : ndarray, shape (3, K)
        Amplitudes (unit of x), angular frequencies [rad/s], phases [rad].
    """

    amplitude: np.ndarray
    omega: np.ndarray
    phase: np.ndarray

    def __add__(self, other):
        return Multisine(*(np.concatenate([a, b], axis=1) for a, b in
                           zip((self.amplitude, self.omega, self.phase),
                               (other.amplitude, other.omega, other.phase))))

    def evaluate(self, t):
        """x, x', x'' at uniformly spaced times t, each of shape (n, 3).

        The phasors ``exp(i w t_k)`` are products of a coarse and a fine table
        (``t_k = t_0 + (B b + j) h``), about sqrt(n) times fewer transcendental evaluations
        than a direct evaluation, equal to it at rounding level.
        """
        t, h = _uniform_step(t)
        n = len(t)
        block = int(np.ceil(np.sqrt(n)))
        k = np.arange(n)
        out = np.zeros((3, n, 3))
        for i in range(3):
            keep = self.amplitude[i] != 0.0
            a, w, p = self.amplitude[i, keep], self.omega[i, keep], self.phase[i, keep]
            if not len(a):
                continue
            coarse = np.exp(1j * (np.outer(t[0] + h * block * np.arange(-(-n // block)), w) + p))
            fine = np.exp(1j * np.outer(h * np.arange(block), w))
            z = coarse[k // block] * fine[k % block]
            out[0, :, i] = z.real @ a
            out[1, :, i] = -(z.imag @ (a * w))
            out[2, :, i] = -(z.real @ (a * w**2))
        return out[0], out[1], out[2]


def _modes(rng, freqs_hz, amplitudes):
    """Each mode on all three axes, independent uniform phases per axis."""
    w = 2.0 * np.pi * np.asarray(freqs_hz, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    phase = rng.uniform(0.0, 2.0 * np.pi, (3, len(w)))
    return Multisine(np.tile(a, (3, 1)), np.tile(w, (3, 1)), phase)


def _broadband(rng, rms, band_hz):
    """Random-phase multisine in ``band_hz`` with RMS ``rms`` per axis (of x'')."""
    lo, hi = band_hz
    w = 2.0 * np.pi * rng.uniform(lo, hi, (3, BROADBAND_TONES))
    phase = rng.uniform(0.0, 2.0 * np.pi, (3, BROADBAND_TONES))
    return Multisine(rms * np.sqrt(2.0 / BROADBAND_TONES) / w**2, w, phase)


def vibration_multisines(rng, vibration):
    """Angular and linear vibration of a :class:`sinsalign.vibration.Vibration`.

    Parameters
    ----------
    rng : numpy.random.Generator
        Draws the phases and broadband frequencies (always the same number of draws for a
        given number of modes, so a seed means the same realisation whatever the amplitudes).
    vibration : sinsalign.vibration.Vibration
        Modes and broadband RMS in SI units; broadband tones lie in ``vibration.band_hz``.

    Returns
    -------
    angular : Multisine
        Vibration angle [rad].
    linear : Multisine
        Vibration displacement [m].
    """
    freqs = [m.freq_hz for m in vibration.modes]
    w = 2.0 * np.pi * np.asarray(freqs, dtype=float)
    ang = _modes(rng, freqs, [m.angular_amplitude_rad for m in vibration.modes])
    lin = _modes(rng, freqs, np.asarray([m.accel_amplitude_mps2 for m in vibration.modes])
                 / w**2)
    # Broadband angular rate of RMS r is an angle multisine with amplitudes a_k = r_k / w_k.
    bb_ang = _broadband(rng, vibration.broadband_rate_rms_rad_s, vibration.band_hz)
    bb_ang.amplitude *= bb_ang.omega
    bb_lin = _broadband(rng, vibration.broadband_accel_rms_mps2, vibration.band_hz)
    return ang + bb_ang, lin + bb_lin


# --- everything together -----------------------------------------------------------------

def flexure_motion(t, t_nodes, load_factor_g, r_ms_m, flexure, vibration, rng_flexure,
                   rng_vibration):
    """Flexure angle and slave displacement at uniformly spaced times t.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Uniformly spaced evaluation times [s] (the slave rate).
    t_nodes, load_factor_g : ndarray, shape (m,)
        Load factor of the flight [g] at its own times [s].
    r_ms_m : array_like, shape (3,)
        Rigid lever arm master -> slave, master-body axes [m].
    flexure : aircraft_scenarios.spec.Flexure
        ``bending_rad_per_g``, ``sigma_arcmin``, ``tau_s`` (per axis).
    vibration : sinsalign.vibration.Vibration
        The wing's vibration at the slave.
    rng_flexure, rng_vibration : numpy.random.Generator
        Streams of the dynamic flexure and of the vibration phases.

    Returns
    -------
    FlexureMotion
    """
    r = _vec3(r_ms_m, "lever_arm_m")
    qs = quasi_static(t_nodes, load_factor_g, flexure.bending_rad_per_g, t)
    gm = gauss_markov2(rng_flexure, t, np.asarray(flexure.sigma_arcmin) * ARCMIN,
                       flexure.tau_s)
    ang, lin = vibration_multisines(rng_vibration, vibration)
    va, vl = ang.evaluate(t), lin.evaluate(t)
    bend, bend_dot = qs[0] + gm[0], qs[1] + gm[1]
    return FlexureMotion(
        t=np.asarray(t, dtype=float),
        theta=bend + va[0], theta_dot=bend_dot + va[1], theta_ddot=qs[2] + gm[2] + va[2],
        d=SPAN_FACTOR * np.cross(bend, r) + vl[0],
        d_dot=SPAN_FACTOR * np.cross(bend_dot, r) + vl[1],
    )


# --- airframe (engine) vibration at the master -------------------------------------------

@dataclass
class AirframeVibration:
    """Rigid-body vibration of the master IMU, master-body (RFU) axes, at times t.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time [s].
    alpha, alpha_dot : ndarray, shape (n, 3)
        Vibration rotation vector [rad] (``C_vib = C_rigid exp([alpha x])``) and its rate.
    d, d_dot : ndarray, shape (n, 3)
        Vibration displacement of the IMU in the rigid body's axes [m] and its rate [m/s].
    """

    t: np.ndarray
    alpha: np.ndarray
    alpha_dot: np.ndarray
    d: np.ndarray
    d_dot: np.ndarray

    def every(self, factor):
        """The samples at every ``factor``-th time (bit for bit), an AirframeVibration."""
        nodes = slice(None, None, int(factor))
        return AirframeVibration(*(getattr(self, a)[nodes] for a in
                                   ("t", "alpha", "alpha_dot", "d", "d_dot")))


def airframe_vibration(t, engine_vibration, rng):
    """Airframe vibration at the master from a scenario's ``sensors.engine_vibration``.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Uniformly spaced times [s].
    engine_vibration : sinsalign.vibration.Vibration
        The airframe's vibration driven by the engine(s).
    rng : numpy.random.Generator
        The ``engine_vibration`` stream (phases and broadband frequencies).

    Returns
    -------
    AirframeVibration
    """
    ang, lin = vibration_multisines(rng, engine_vibration)
    va, vl = ang.evaluate(t), lin.evaluate(t)
    return AirframeVibration(np.asarray(t, dtype=float), va[0], va[1], vl[0], vl[1])
