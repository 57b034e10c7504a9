"""Measurement noise of transfer alignment: the sources R is made of and their window variances.

R collects what the state does not model: the master's white output noise (``sigma_*``
of :class:`MatchNoise`) and the part of its correlated error the state does not carry
(:mod:`sinsalign.transfer.master_error`), the white sensor noise of both IMUs averaged over the
window (rate and specific-force schemes), the master gyro noise that the
lever-arm term ``(omega_end - omega_start) x r`` carries into the specific-force
reference and, when flexure is treated as measurement noise, its
white-equivalent variance (angles; the displacement in position rows) or its
variance (rates; the displacement rate in velocity rows, that of its mean over the
window's samples, :func:`mean_gm2_rate_var`). The flexure's second-order
Gauss-Markov statistics (:func:`gm2_rate_increment_var`,
:func:`gm2_accel_projection`) and the vibration's window variances
(:class:`sinsalign.vibration.Vibration`) enter likewise.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sinsalign.rotations import skew
from sinsalign.transfer.master_error import MasterNoise, master_noise
from sinsalign.transfer.windows import lag_weights, sum_increments, window_spacing
from sinsalign.vibration import Vibration


class MatchNoise(NamedTuple):
    """Measurement-noise sources (1 sigma, SI).

    Attributes
    ----------
    sigma_pos_m, sigma_v_mps : float
        Master position [m] and velocity [m/s] white output noise.
    sigma_att_rad : float
        Master attitude white output noise per axis [rad].
    sigma_rate_rad_s, sigma_f_mps2 : float
        Extra rate [rad/s] and specific-force [m/s^2] noise (vibration).
    arw, vrw : float
        Combined white noise of both IMUs [rad/sqrt(s)], [(m/s)/sqrt(s)].
    flex_var_rad2 : ndarray, shape (3,)
        White-equivalent flexure-angle variance per filter period [rad^2]
        (zeros when flexure is modelled as states or absent).
    flex_rate_var : ndarray, shape (3,)
        Variance of the flexure rate [rad^2/s^2] (zeros likewise).
    master_arw : float
        Master angle random walk alone [rad/sqrt(s)] (the lever-arm reference's noise).
    flex_sigma_rad, flex_beta : ndarray, shape (3,)
        Stationary std [rad] and damping rate [1/s] of the flexure treated as noise
        (zeros when it is modelled as states or absent): the displacement's statistics.
    state_flex_sigma_rad, state_flex_beta : ndarray, shape (3,)
        The same of the flexure modelled as states (zeros otherwise): the acceleration
        rows' link to theta, theta_dot (:func:`gm2_accel_projection`).
    vibration : Vibration, optional
        The slave's own vibration relative to the master (wing modes, broadband).
    master_vibration : Vibration, optional
        Airframe vibration shared rigidly by both IMUs (only its effect on the sampled
        lever-arm term of the specific-force reference is left).
    master : MasterNoise, optional
        The master's correlated error and which of its groups are states.
    """

    sigma_pos_m: float
    sigma_v_mps: float
    sigma_att_rad: float
    sigma_rate_rad_s: float
    sigma_f_mps2: float
    arw: float
    vrw: float
    flex_var_rad2: np.ndarray
    flex_rate_var: np.ndarray
    master_arw: float = 0.0
    flex_sigma_rad: np.ndarray = np.zeros(3)
    flex_beta: np.ndarray = np.zeros(3)
    state_flex_sigma_rad: np.ndarray = np.zeros(3)
    state_flex_beta: np.ndarray = np.zeros(3)
    vibration: Vibration | None = None
    master_vibration: Vibration | None = None
    master: MasterNoise | None = None


def mean_gm2_rate_var(sigma, beta, n, dt):
    """Variance of the mean of n consecutive samples of a 2nd-order Gauss-Markov rate.

    ``theta_dot`` has the autocovariance ``sigma^2 beta^2 exp(-beta l) (1 - beta l)``,
    so the mean of n samples spaced dt has the variance
    ``sum_{|j| < n} (n - |j|) R(j dt) / n^2``: ``(beta sigma)^2`` for one sample,
    ``~ 2 sigma^2 / T^2`` for a window ``T = n dt >> 1 / beta``.

    Parameters
    ----------
    sigma, beta : ndarray, shape (3,)
    n : ndarray of int, shape (m,)
    dt : ndarray, shape (m,)
        Sample spacing of each window [s].

    Returns
    -------
    ndarray, shape (m, 3)
    """
    j, weight = lag_weights(n)                                              # (m, L)
    x = beta * (j[None, :, None] * dt[:, None, None])                      # (m, L, 3)
    R = (sigma * beta) ** 2 * np.exp(-x) * (1.0 - x)
    return np.einsum("ml,mli->mi", weight, R) / n[:, None] ** 2


def _per_distinct(fn, *columns):
    """fn(*columns) evaluated once per distinct row: a segment's windows share a few lengths
    and spacings, and the vibration kernels cost a sum over every mode and band point."""
    rows = np.round(np.column_stack(columns), 12)     # spacings differ in their last bits
    distinct, inverse = np.unique(rows, axis=0, return_inverse=True)
    return fn(*distinct.T)[inverse.ravel()]


def vib_sample_var(seg, w0, w1, vibration, what):
    """Window-mean (of samples) variance (m,) of the vibration's angle or velocity."""
    if vibration is None:
        return np.zeros(len(w1))
    n, dt = window_spacing(seg, w0, w1)
    return _per_distinct(getattr(vibration, what), n, dt)


def vib_increment_var(T, vibration, what):
    """Window-mean (of increments over T) variance (m,) of the vibration's rate or accel."""
    return (np.zeros(len(T)) if vibration is None
            else _per_distinct(getattr(vibration, what), T))


def window_increment_noise(seg, w0, w1, white, extra_var):
    T = sum_increments(seg.dt, w0, w1)
    return (white**2 / T)[:, None, None] * np.eye(3) + extra_var * np.eye(3), T


def flex_angle_noise(omega_or_f, var):
    """Covariance of [w x] theta for white-equivalent flexure variance var (3,)."""
    S = skew(omega_or_f)
    return (S * var) @ np.swapaxes(S, -1, -2)


def vibration_noise(seg, w0, w1, vibration, u, T, what):
    """R (m, 3, 3) of the slave's vibration in rate / specific-force rows.

    The rate (``what="rate_var"``) or acceleration (``"accel_var"``) averaged over the
    window, plus the vibration angle's ``[u x] theta_vib`` (u the reference rate or
    specific force), both isotropic.
    """
    direct = vib_increment_var(T, vibration, what)
    angle = vib_sample_var(seg, w0, w1, vibration, "angle_var")
    S = skew(u)
    return (direct[:, None, None] * np.eye(3)
            + angle[:, None, None] * (S @ np.swapaxes(S, -1, -2)))


def gm2_rate_increment_var(sigma, beta, T):
    """Variance of ``(theta_dot(t) - theta_dot(t - T)) / T``, the window mean of theta_ddot.

    ``2 (R(0) - R(T)) / T^2`` with the rate's autocovariance
    ``R(l) = sigma^2 beta^2 exp(-beta l) (1 - beta l)``; ``-> 4 beta^3 sigma^2 / T``
    (theta_ddot's white part) for ``beta T << 1``.

    Parameters
    ----------
    sigma, beta : ndarray, shape (3,)
    T : ndarray, shape (m,)
        Window lengths [s].

    Returns
    -------
    ndarray, shape (m, 3)
    """
    x = beta * np.asarray(T)[:, None]
    return 2.0 * (sigma * beta) ** 2 * (1.0 - np.exp(-x) * (1.0 - x)) / np.asarray(T)[:, None] ** 2


def gm2_accel_projection(sigma, beta, T):
    """theta_ddot's window mean ``y`` regressed on the state at the window's end.

    Stationary covariances: ``E[y theta(e)] = -sigma^2 beta^2 exp(-beta T)``,
    ``E[y theta_dot(e)] = sigma^2 beta^2 (1 - exp(-beta T)(1 - beta T)) / T``, so
    ``y = A_theta theta(e) + A_rate theta_dot(e) + nu`` with ``nu`` uncorrelated with the
    state. (The rate gain tends to ``+2 beta``, not the forward model's ``-2 beta``:
    conditioned on the window's end, a high rate means it has just risen.)

    Returns
    -------
    A_theta, A_rate, var_nu : ndarray, shape (m, 3)
    """
    T = np.asarray(T)[:, None]
    x = beta * T
    a_th = -beta**2 * np.exp(-x)
    a_rate = (1.0 - np.exp(-x) * (1.0 - x)) / T
    var_nu = (gm2_rate_increment_var(sigma, beta, T[:, 0])
              - sigma**2 * a_th**2 - (sigma * beta * a_rate) ** 2)
    return a_th, a_rate, np.maximum(var_nu, 0.0)


def match_noise(priors, flexure, model, T, vibration=None, master_vibration=None,
                master_groups=()):
    """The :class:`MatchNoise` of a filter: priors, flexure as noise (``model`` not
    ``"flexure"``) or as states, filter period T [s], the vibrations and the master-error
    groups carried as states."""
    as_noise = flexure is not None and model != "flexure"
    as_states = model == "flexure"
    zero = np.zeros(3)
    return MatchNoise(
        sigma_pos_m=priors.sigma_pos_master_white_m, sigma_v_mps=priors.sigma_v_master_white,
        sigma_att_rad=priors.sigma_att_master_white, sigma_rate_rad_s=priors.sigma_rate,
        sigma_f_mps2=priors.sigma_f,
        arw=float(np.hypot(priors.arw, priors.master_arw)),
        vrw=float(np.hypot(priors.vrw, priors.master_vrw)),
        flex_var_rad2=flexure.white_equivalent_var(T) if as_noise else zero,
        flex_rate_var=flexure.rate_var if as_noise else zero,
        master_arw=priors.master_arw,
        flex_sigma_rad=flexure.sigma_rad if as_noise else zero,
        flex_beta=flexure.beta if as_noise else zero,
        state_flex_sigma_rad=flexure.sigma_rad if as_states else zero,
        state_flex_beta=flexure.beta if as_states else zero,
        vibration=vibration, master_vibration=master_vibration,
        master=master_noise(priors, master_groups))
