"""IMU error models and grade presets.

An :class:`ImuGrade` holds 1-sigma statistics of a sensor class; a call to
:meth:`ImuGrade.draw` picks one instrument's constant errors (an
:class:`ImuErrors`), and :func:`corrupt` applies those errors plus the random
processes (angle / velocity random walk, first-order Gauss-Markov bias
instability, rate / acceleration random walk, quantisation) to error-free
increments. The measurement model per axis set is::

    dtheta_meas = Q[(I + S_g + M_g) dtheta + (b_g + b_gm(t) + b_grw(t)) dt + n_arw]
    dv_meas     = Q[(I + S_a + M_a) dv     + (b_a + b_am(t) + b_arw(t)) dt + n_vrw]

with S diagonal scale-factor errors, M off-diagonal non-orthogonality /
mounting errors, and Q a pulse quantiser with carried residual (its error
does not accumulate). Everything is seeded by a ``numpy.random.Generator``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace

import numpy as np
from scipy.linalg.lapack import dtbtrs

from sinsalign.units import ARCSEC, DPH, UG



@dataclass(frozen=True)
class ImuGrade:
    """1-sigma error statistics of an IMU class (per axis).

    Attributes are in the units their names state: ``_dph`` deg/h,
    ``_deg_rth`` deg/sqrt(h), ``_dph_rth`` deg/h/sqrt(h), ``_ug`` micro-g,
    ``_ug_rthz`` micro-g/sqrt(Hz), ``_ug_rts`` micro-g/sqrt(s),
    ``_ppm`` parts per million, ``_arcsec`` arc-seconds, ``_s`` seconds,
    ``_rad`` radians per pulse, ``_mps`` m/s per pulse (0 means no quantiser).
    """

    name: str
    gyro_bias_dph: float
    gyro_bias_instability_dph: float
    gyro_bias_corr_s: float
    arw_deg_rth: float
    rrw_dph_rth: float
    gyro_scale_ppm: float
    gyro_misalign_arcsec: float
    accel_bias_ug: float
    accel_bias_instability_ug: float
    accel_bias_corr_s: float
    vrw_ug_rthz: float
    accel_rw_ug_rts: float
    accel_scale_ppm: float
    accel_misalign_arcsec: float
    gyro_quant_rad: float
    accel_quant_mps: float

    def __post_init__(self):
        for f in fields(self):
            if f.name == "name":
                continue
            value = getattr(self, f.name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"IMU grade field {f.name} must be finite and >= 0, got {value}")
        for name in ("gyro_bias_corr_s", "accel_bias_corr_s"):
            if getattr(self, name) <= 0:
                raise ValueError(f"IMU grade field {name} must be > 0")

    # SI views used by the filters.
    @property
    def gyro_bias_rad_s(self):
        return self.gyro_bias_dph * DPH

    @property
    def accel_bias_mps2(self):
        return self.accel_bias_ug * UG

    @property
    def arw_rad_rts(self):
        """Angle random walk [rad/sqrt(s)] (white rate noise PSD sqrt)."""
        return np.radians(self.arw_deg_rth) / 60.0

    @property
    def vrw_mps_rts(self):
        """Velocity random walk [(m/s)/sqrt(s)] (white specific-force noise PSD sqrt)."""
        return self.vrw_ug_rthz * UG

    @property
    def gyro_instability_rad_s(self):
        return self.gyro_bias_instability_dph * DPH

    @property
    def accel_instability_mps2(self):
        return self.accel_bias_instability_ug * UG

    @property
    def gyro_instability_rw(self):
        """Density of the random walk that stands for the gyro bias instability in a filter
        [rad/s/sqrt(s)]: ``sigma sqrt(2 / tau)``, the Gauss-Markov growth over times short
        against its correlation time tau."""
        return self.gyro_instability_rad_s * np.sqrt(2.0 / self.gyro_bias_corr_s)

    @property
    def accel_instability_rw(self):
        """As :attr:`gyro_instability_rw`, for the accelerometers [m/s^2/sqrt(s)]."""
        return self.accel_instability_mps2 * np.sqrt(2.0 / self.accel_bias_corr_s)

    def bias_sigmas(self, gyro_input_rad_s=0.0, accel_input_mps2=0.0):
        """1-sigma of the constant biases a filter carries, gyro [rad/s] and accel [m/s^2].

        The turn-on bias and the bias instability, plus the scale-factor and
        non-orthogonality errors as the biases ``(S + M) |input|`` they make under a constant
        input, for filters without scale states (the static filter: the Earth rate and g).
        With zero inputs, bias and instability alone.
        """
        def one(bias, instability, scale_ppm, misalign_arcsec, u):
            return float(np.linalg.norm([bias, instability, scale_ppm * 1e-6 * u,
                                         misalign_arcsec * ARCSEC * u]))
        return (one(self.gyro_bias_rad_s, self.gyro_instability_rad_s, self.gyro_scale_ppm,
                    self.gyro_misalign_arcsec, gyro_input_rad_s),
                one(self.accel_bias_mps2, self.accel_instability_mps2, self.accel_scale_ppm,
                    self.accel_misalign_arcsec, accel_input_mps2))

    def scaled(self, **changes):
        """A copy with some fields changed (e.g. ``scaled(gyro_bias_dph=1.0)``)."""
        return replace(self, **changes)

    def draw(self, rng):
        """One instrument's constant errors, drawn from this grade's statistics."""
        def misalign(sigma_arcsec):
            M = rng.normal(0.0, sigma_arcsec * ARCSEC, (3, 3))
            np.fill_diagonal(M, 0.0)
            return M

        return ImuErrors(
            gyro_bias=rng.normal(0.0, self.gyro_bias_rad_s, 3),
            accel_bias=rng.normal(0.0, self.accel_bias_mps2, 3),
            gyro_scale=rng.normal(0.0, self.gyro_scale_ppm * 1e-6, 3),
            accel_scale=rng.normal(0.0, self.accel_scale_ppm * 1e-6, 3),
            gyro_misalign=misalign(self.gyro_misalign_arcsec),
            accel_misalign=misalign(self.accel_misalign_arcsec),
        )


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
        grw = np.cumsum(rng.normal(0.0, 1.0, (n, 3)) * sqdt, axis=0) * (grade.rrw_dph_rth * DPH / 60.0)
        arw_a = np.cumsum(rng.normal(0.0, 1.0, (n, 3)) * sqdt, axis=0) * (grade.accel_rw_ug_rts * UG)
        g_out += (gm + grw) * dt[:, None] + rng.normal(0.0, 1.0, (n, 3)) * sqdt * grade.arw_rad_rts
        a_out += (am + arw_a) * dt[:, None] + rng.normal(0.0, 1.0, (n, 3)) * sqdt * grade.vrw_mps_rts
    if not noise:
        return g_out, a_out
    return _quantise(g_out, grade.gyro_quant_rad), _quantise(a_out, grade.accel_quant_mps)


GRADES = {
    "navigation": ImuGrade(
        name="navigation",
        gyro_bias_dph=0.01, gyro_bias_instability_dph=0.002, gyro_bias_corr_s=600.0,
        arw_deg_rth=0.001, rrw_dph_rth=0.0, gyro_scale_ppm=5.0, gyro_misalign_arcsec=2.0,
        accel_bias_ug=50.0, accel_bias_instability_ug=5.0, accel_bias_corr_s=600.0,
        vrw_ug_rthz=10.0, accel_rw_ug_rts=0.0, accel_scale_ppm=20.0,
        accel_misalign_arcsec=2.0, gyro_quant_rad=1e-7, accel_quant_mps=1e-5,
    ),
    "tactical": ImuGrade(
        name="tactical",
        gyro_bias_dph=10.0, gyro_bias_instability_dph=1.0, gyro_bias_corr_s=300.0,
        arw_deg_rth=0.1, rrw_dph_rth=0.0, gyro_scale_ppm=100.0, gyro_misalign_arcsec=20.0,
        accel_bias_ug=1000.0, accel_bias_instability_ug=50.0, accel_bias_corr_s=300.0,
        vrw_ug_rthz=100.0, accel_rw_ug_rts=0.0, accel_scale_ppm=300.0,
        accel_misalign_arcsec=20.0, gyro_quant_rad=1e-6, accel_quant_mps=1e-4,
    ),
    "mems": ImuGrade(
        name="mems",
        gyro_bias_dph=50.0, gyro_bias_instability_dph=10.0, gyro_bias_corr_s=100.0,
        arw_deg_rth=0.3, rrw_dph_rth=0.0, gyro_scale_ppm=1000.0, gyro_misalign_arcsec=100.0,
        accel_bias_ug=5000.0, accel_bias_instability_ug=200.0, accel_bias_corr_s=100.0,
        vrw_ug_rthz=200.0, accel_rw_ug_rts=0.0, accel_scale_ppm=1000.0,
        accel_misalign_arcsec=100.0, gyro_quant_rad=0.0, accel_quant_mps=0.0,
    ),
}


def get_grade(name):
    """The preset called ``name``; a clear error for an unknown one."""
    try:
        return GRADES[name]
    except KeyError:
        raise ValueError(f"unknown IMU grade {name!r}; use one of {', '.join(GRADES)}") from None
