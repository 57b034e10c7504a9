"""The transfer filter's sensor, reference and flexure models (1 sigma, SI)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sinsalign.gauss_markov import BETA_PER_TAU
from sinsalign.kalman import check_priors, per_axis
from sinsalign.units import ARCMIN, ARCSEC


@dataclass(frozen=True)
class FlexureModel:
    """Second-order Gauss-Markov flexure per master-body axis.

    Attributes
    ----------
    sigma_rad : ndarray, shape (3,)
        Stationary std of the flexure angle [rad].
    tau_s : ndarray, shape (3,)
        Correlation time [s] (``beta = BETA_PER_TAU / tau``).
    span_factor : float
        k of the slave's displacement by the flexure, ``d = k (theta x r)`` (r the
        lever arm): the tip deflection over tip slope times span. The default 0.75
        is a uniformly loaded cantilever, the testbed's assumption
        (``testbed.truth.flexure.SPAN_FACTOR``); 1 is a rigid rotation of the lever arm,
        0 leaves the displacement out.
    """

    sigma_rad: np.ndarray
    tau_s: np.ndarray
    span_factor: float = 0.75

    def __post_init__(self):
        for name in ("sigma_rad", "tau_s"):
            value = np.broadcast_to(np.asarray(getattr(self, name), dtype=float), (3,)).copy()
            if not np.all(np.isfinite(value)) or np.any(value < 0):
                raise ValueError(f"FlexureModel.{name} must be finite and >= 0")
            object.__setattr__(self, name, value)
        if np.any(self.tau_s == 0):
            raise ValueError("FlexureModel.tau_s must be > 0")
        if not (np.isfinite(self.span_factor) and self.span_factor >= 0):
            raise ValueError("FlexureModel.span_factor must be finite and >= 0")
        object.__setattr__(self, "span_factor", float(self.span_factor))

    @property
    def beta(self):
        """Damping rate [1/s], shape (3,)."""
        return BETA_PER_TAU / self.tau_s

    @property
    def rate_var(self):
        """Stationary variance of theta_dot [rad^2/s^2], shape (3,)."""
        return (self.beta * self.sigma_rad) ** 2

    def white_equivalent_var(self, T):
        """Variance of white noise with theta's zero-frequency PSD, per period T [rad^2]."""
        return self.sigma_rad**2 * np.maximum(1.0, 4.0 / (self.beta * T))


@dataclass(frozen=True)
class TransferPriors:
    """The filter's sensor and reference model (1 sigma, SI).

    Attributes
    ----------
    sigma_mu0 : ndarray, shape (3,)
        Prior mounting misalignment [rad].
    sigma_eps0, sigma_nabla0 : float
        Slave gyro [rad/s] and accelerometer [m/s^2] bias per axis.
    arw, vrw : float
        Slave random walks [rad/sqrt(s)], [(m/s)/sqrt(s)].
    eps_rw, nabla_rw : float
        Slave bias drift densities [rad/s/sqrt(s)], [m/s^2/sqrt(s)].
    master_arw, master_vrw : float
        Master random walks (noise of the rate / specific-force references).
    sigma_att_master : ndarray, shape (3,)
        Master attitude error [rad] per ENU axis (a scalar applies to every axis):
        stationary std of its first-order Gauss-Markov model
        (:mod:`sinsalign.transfer.master_error`).
    sigma_v_master : ndarray, shape (3,)
        Master velocity error [m/s] per ENU axis, likewise.
    sigma_pos_master_m : float
        Master horizontal position error [m], likewise.
    master_error_tau_s : float
        Correlation time of the three [s]: ``inf`` random constants, 0 the white model
        (the whole error white in R per filter period: averages out, over-confident on long
        records; kept to compare). The default, 1200 s, is about a quarter of the Schuler
        period (84.4 min), the time scale on which a navigation-grade master's error changes.
    sigma_att_master_white, sigma_v_master_white, sigma_pos_master_white_m : float
        The master's white output noise (attitude [rad], velocity [m/s], position [m]),
        which alone goes into R as white; velocity and position ones > 0.
    sigma_rate, sigma_f : float
        Extra rate [rad/s] / specific-force [m/s^2] noise (unmodelled vibration).
    sigma_gyro_scale, sigma_accel_scale : float
        Slave scale-factor errors [-] (diagonal of ``K = S + M``).
    sigma_gyro_misalign, sigma_accel_misalign : float
        Slave non-orthogonality errors [rad] (each off-diagonal element of ``K``).
        Any of the four non-zero makes ``sensor_errors="auto"`` carry the scale states.
    """

    sigma_mu0: np.ndarray
    sigma_eps0: float
    sigma_nabla0: float
    arw: float
    vrw: float
    eps_rw: float = 0.0
    nabla_rw: float = 0.0
    master_arw: float = 0.0
    master_vrw: float = 0.0
    sigma_att_master: np.ndarray = 0.5 * ARCMIN
    sigma_v_master: np.ndarray = 0.02
    sigma_pos_master_m: float = 1.0
    master_error_tau_s: float = 1200.0
    sigma_att_master_white: float = 0.02 * ARCMIN
    sigma_v_master_white: float = 0.005
    sigma_pos_master_white_m: float = 0.1
    sigma_rate: float = 0.0
    sigma_f: float = 0.0
    sigma_gyro_scale: float = 0.0
    sigma_gyro_misalign: float = 0.0
    sigma_accel_scale: float = 0.0
    sigma_accel_misalign: float = 0.0

    def __post_init__(self):
        for name in ("sigma_mu0", "sigma_att_master", "sigma_v_master"):
            object.__setattr__(self, name, per_axis(getattr(self, name)))
        check_priors("transfer priors", self.sigma_mu0, self.sigma_eps0, self.sigma_nabla0,
                     self.arw, self.vrw, self.eps_rw, self.nabla_rw, self.master_arw,
                     self.master_vrw, self.sigma_att_master, self.sigma_v_master,
                     self.sigma_pos_master_m, self.sigma_att_master_white,
                     self.sigma_v_master_white, self.sigma_pos_master_white_m,
                     self.sigma_rate, self.sigma_f, self._scale_sigmas)
        if np.any(self.sigma_mu0 == 0) or self.sigma_v_master_white == 0 \
                or self.sigma_pos_master_white_m == 0:
            raise ValueError("sigma_mu0, sigma_v_master_white and sigma_pos_master_white_m "
                             "must be > 0")
        if not (self.master_error_tau_s >= 0):     # also rejects NaN; inf allowed
            raise ValueError("master_error_tau_s must be >= 0 (inf: random constants)")

    @property
    def _scale_sigmas(self):
        return (self.sigma_gyro_scale, self.sigma_gyro_misalign, self.sigma_accel_scale,
                self.sigma_accel_misalign)

    @property
    def has_scale_errors(self):
        """True if any scale-factor / non-orthogonality sigma is non-zero."""
        return any(v > 0 for v in self._scale_sigmas)

    def scale_variances(self):
        """Prior variances of the 18 scale states (row-major gyro K, then accelerometer K)."""
        def block(scale, misalign):
            return np.where(np.eye(3, dtype=bool), scale**2, misalign**2).ravel()
        return np.concatenate([block(self.sigma_gyro_scale, self.sigma_gyro_misalign),
                               block(self.sigma_accel_scale, self.sigma_accel_misalign)])

    @classmethod
    def from_grade(cls, slave, master=None, sigma_mu0_arcmin=60.0, **changes):
        """Priors for a slave (and master) :class:`~sinsalign.sensors.ImuGrade`.

        The bias sigma combines turn-on bias and instability; the instability
        (Gauss-Markov, correlation time tau) becomes a random walk of density
        ``sigma sqrt(2 / tau)``; the scale-factor and non-orthogonality sigmas are
        the grade's. ``changes`` override any other field.
        """
        sigma_eps0, sigma_nabla0 = slave.bias_sigmas()
        fields = dict(
            sigma_mu0=np.full(3, sigma_mu0_arcmin * ARCMIN),
            sigma_eps0=sigma_eps0,
            sigma_nabla0=sigma_nabla0,
            arw=slave.arw_rad_rts, vrw=slave.vrw_mps_rts,
            eps_rw=slave.gyro_instability_rw,
            nabla_rw=slave.accel_instability_rw,
            master_arw=0.0 if master is None else master.arw_rad_rts,
            master_vrw=0.0 if master is None else master.vrw_mps_rts,
            sigma_gyro_scale=slave.gyro_scale_ppm * 1e-6,
            sigma_gyro_misalign=slave.gyro_misalign_arcsec * ARCSEC,
            sigma_accel_scale=slave.accel_scale_ppm * 1e-6,
            sigma_accel_misalign=slave.accel_misalign_arcsec * ARCSEC,
        )
        fields.update(changes)
        return cls(**fields)
