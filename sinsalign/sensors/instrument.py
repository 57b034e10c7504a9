"""One instrument's errors and their application to error-free increments.

Public names
------------
ImuErrors
    One instrument's constant errors (biases, scale factors, non-orthogonality).
corrupt
    Apply them, and the random processes of a grade, to error-free increments.

Notes
-----
:meth:`sinsalign.sensors.ImuGrade.draw` picks one instrument's constant errors;
:func:`corrupt` applies those errors plus the random processes (angle / velocity
random walk, first-order Gauss-Markov bias instability, rate / acceleration
random walk, quantisation). The measurement model per axis set is::

    dtheta_meas = Q[(I + S_g + M_g) dtheta + (b_g + b_gm(t) + b_grw(t)) dt + n_arw]
    dv_meas     = Q[(I + S_a + M_a) dv     + (b_a + b_am(t) + b_arw(t)) dt + n_vrw]

with S diagonal scale-factor errors, M off-diagonal non-orthogonality /
mounting errors, and Q a pulse quantiser with carried residual (its error
does not accumulate). Everything is seeded by a ``numpy.random.Generator``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _zero3():
    return np.zeros(3)


def _zero33():
    return np.zeros((3, 3))


@dataclass(frozen=True)
class ImuErrors:
    """One instrument's constant errors (b-frame, SI).

    Attributes
    ----------
    gyro_bias : ndarray, shape (3,)
        Constant gyro bias [rad/s].
    accel_bias : ndarray, shape (3,)
        Constant accelerometer bias [m/s^2].
    gyro_scale, accel_scale : ndarray, shape (3,)
        Scale-factor errors [-].
    gyro_misalign, accel_misalign : ndarray, shape (3, 3)
        Non-orthogonality / mounting errors, zero diagonal [rad].
    """

    gyro_bias: np.ndarray = field(default_factory=_zero3)
    accel_bias: np.ndarray = field(default_factory=_zero3)
    gyro_scale: np.ndarray = field(default_factory=_zero3)
    accel_scale: np.ndarray = field(default_factory=_zero3)
    gyro_misalign: np.ndarray = field(default_factory=_zero33)
    accel_misalign: np.ndarray = field(default_factory=_zero33)

    @classmethod
    def biases_only(cls, gyro_bias, accel_bias):
        return cls(gyro_bias=np.asarray(gyro_bias, dtype=float),
                   accel_bias=np.asarray(accel_bias, dtype=float))

    @property
    def gyro_matrix(self):
        return np.diag(self.gyro_scale) + self.gyro_misalign

    @property
    def accel_matrix(self):
        return np.diag(self.accel_scale) + self.accel_misalign

    def effective_bias(self, omega_ib_b, f_b):
        """Equivalent constant biases on a static base: b + (S + M) @ input.

        Scale-factor and non-orthogonality errors acting on a constant input
        (Earth rate, gravity) are indistinguishable from a bias there; this is
        what the physical limit of a static alignment depends on.
        """
        return (self.gyro_bias + self.gyro_matrix @ np.asarray(omega_ib_b, dtype=float),
                self.accel_bias + self.accel_matrix @ np.asarray(f_b, dtype=float))


def _gauss_markov(rng, n, dt, sigma, tau):
    """First-order Gauss-Markov sequences (n, 3) with stationary sigma, started stationary."""
    # Imported here: scipy.linalg costs 0.1 s, and a scenario (which imports this module
    # for its grades) is loaded before fly forks its JSBSim child, which does not need it.
    from scipy.linalg.lapack import dtbtrs

    if sigma == 0.0:
        return np.zeros((n, 3))
    a = np.exp(-dt / tau)
    w = rng.normal(0.0, 1.0, (n, 3)) * (sigma * np.sqrt(1.0 - a**2))[:, None]
    w[0] = rng.normal(0.0, sigma, 3)
    # b_k = a_k b_{k-1} + w_k: a unit lower-bidiagonal system, forward substitution
    # (LAPACK tbtrs; scipy.signal's lfilter would cost half a second of import).
    ab = np.vstack([np.ones(n), np.append(-a[1:], 0.0)])
    return dtbtrs(ab, w, uplo="L")[0]


def _quantise(x, quantum):
    """Pulse outputs with carried residual: quantise the running sum, then difference."""
    if quantum == 0.0:
        return x
    total = np.round(np.cumsum(x, axis=0) / quantum) * quantum
    return np.diff(total, axis=0, prepend=np.zeros((1, 3)))


def corrupt(t, dtheta, dv, errors, grade, rng, noise=True, t0=None):
    """Apply an instrument's errors to error-free increments.

    Parameters
    ----------
    t : ndarray, shape (n,)
        End time of each increment interval [s].
    dtheta, dv : ndarray, shape (n, 3)
        Error-free angle [rad] and velocity [m/s] increments.
    errors : ImuErrors
        The instrument's constant errors.
    grade : ImuGrade
        Statistics of the random processes (ARW, VRW, bias instability,
        random walks, quantisation).
    rng : numpy.random.Generator
        Source of every random number drawn here.
    noise : bool
        False applies only the constant errors of ``errors`` (no random
        processes, no quantiser).
    t0 : float, optional
        Start time of the first interval; by default one interval before t[0].

    Returns
    -------
    dtheta, dv : ndarray, shape (n, 3)
    """
    t = np.asarray(t, dtype=float)
    dtheta = np.asarray(dtheta, dtype=float)
    dv = np.asarray(dv, dtype=float)
    if t0 is None:
        t0 = t[0] - (t[1] - t[0]) if len(t) > 1 else t[0] - 1.0
    dt = np.diff(t, prepend=t0)
    if np.any(dt <= 0):
        raise ValueError("IMU time stamps must increase")
    n = len(t)
    g_out = dtheta + dtheta @ errors.gyro_matrix.T + errors.gyro_bias * dt[:, None]
    a_out = dv + dv @ errors.accel_matrix.T + errors.accel_bias * dt[:, None]
    if noise:
        sqdt = np.sqrt(dt)[:, None]
        gm = _gauss_markov(rng, n, dt, grade.gyro_instability_rad_s, grade.gyro_bias_corr_s)
        am = _gauss_markov(rng, n, dt, grade.accel_instability_mps2, grade.accel_bias_corr_s)
        # Random walks of the bias: cumulative white noise of PSD K^2.
        grw = np.cumsum(rng.normal(0.0, 1.0, (n, 3)) * sqdt, axis=0) * grade.rrw_rad_s_rts
        arw_a = np.cumsum(rng.normal(0.0, 1.0, (n, 3)) * sqdt, axis=0) * grade.accel_rw_mps2_rts
        g_out += (gm + grw) * dt[:, None] + rng.normal(0.0, 1.0, (n, 3)) * sqdt * grade.arw_rad_rts
        a_out += (am + arw_a) * dt[:, None] + rng.normal(0.0, 1.0, (n, 3)) * sqdt * grade.vrw_mps_rts
    if not noise:
        return g_out, a_out
    return _quantise(g_out, grade.gyro_quant_rad), _quantise(a_out, grade.accel_quant_mps)
