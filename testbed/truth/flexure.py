"""Wing flexure between the master and the slave IMU.

The flexure angle ``theta(t)`` (master-body RFU axes, rad) enters the slave attitude as
``C_s^m = exp([(mu + theta) x])`` (conventions: docs/conventions.md). It is the sum of

* **quasi-static bending** driven by the wing load: ``theta_qs = b (n(t) - 1)`` with ``b``
  the configured bending per g [rad/g] and ``n`` the load factor of the flight [g]; the
  load factor is interpolated by a cubic spline, whose derivatives give ``theta_qs_dot``;
* **dynamic flexure**: per axis a second-order Gauss-Markov process
  ``theta'' + 2 beta theta' + beta^2 theta = w``, ``beta = BETA_PER_TAU / tau``
  (:data:`sinsalign.gauss_markov.BETA_PER_TAU`), white ``w`` of PSD ``q = 4 beta^3 sigma^2``
  (stationary std ``sigma``, std of ``theta'`` ``beta sigma``; its autocorrelation
  ``sigma^2 exp(-beta|l|)(1 + beta|l|)`` falls to 1/e at lag ``tau``), discretised exactly
  (:func:`sinsalign.kalman.van_loan`) and started stationary;
* **angular vibration**: sinusoidal modes plus band-limited broadband vibration
  (:mod:`testbed.truth.vibration`).

The slave also moves: the bending displaces it by ``d_bend = SPAN_FACTOR * (theta_b x r)``
(``theta_b`` the bending part, quasi-static + dynamic, ``r`` the rigid lever arm), and the
linear vibration adds ``d_vib``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.linalg.lapack import dtbtrs

from sinsalign.gauss_markov import BETA_PER_TAU
from sinsalign.kalman import van_loan
from sinsalign.units import ARCMIN
from testbed.truth.vibration import uniform_step, vibration_multisines

__all__ = ["SPAN_FACTOR", "FlexureMotion", "gm2_discrete", "gauss_markov2", "quasi_static",
           "flexure_motion"]

#: Tip deflection / (tip slope * span) of a uniformly loaded cantilever (w L^4/8EI over
#: w L^3/6EI times L): the bending displacement is this fraction of a rigid rotation's.
SPAN_FACTOR = 0.75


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
    return van_loan(A, Qc, dt)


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
    # The driven part as an ARMA(2, 2) per component: denominator det(I - Phi z^-1),
    # numerators adj(I z - Phi) z^-2, i.e. u_{k-1} plus adj terms of u_{k-2}.
    drive = np.zeros((n, 2))
    drive[1:] += u[:-1]
    drive[2:] += u[:-2] @ np.array([[-Phi[1, 1], Phi[0, 1]], [Phi[1, 0], -Phi[0, 0]]]).T
    ab = np.zeros((3, n))                  # y_k - tr(Phi) y_{k-1} + det(Phi) y_{k-2}
    ab[0] = 1.0
    ab[1, :-1] = -np.trace(Phi)
    ab[2, :-2] = np.linalg.det(Phi)
    # Forward substitution (LAPACK tbtrs), not scipy.signal.lfilter: its import costs
    # half a second of every fly run.
    x = dtbtrs(ab, drive, uplo="L")[0]
    return x + _homogeneous(beta, x0, dt * np.arange(n))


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
        Correlation time per axis [s] (> 0), ``beta = BETA_PER_TAU / tau``.

    Returns
    -------
    theta, theta_dot, theta_ddot : ndarray, shape (n, 3)
        Angle [rad], rate [rad/s] and the ODE's deterministic acceleration [rad/s^2].
    """
    t, h = uniform_step(t)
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
