"""The static-base filter's sensor model: priors, process and measurement noise.

The one definition of the 12-state static filter's ``P0``, ``G Qc G^T``, ``H``
and ``R``; the Kalman filter (:func:`sinsalign.static.kf.fine_align`) and the
observability analyses (:mod:`sinsalign.static.observability`) both take it.

Public names
------------
AlignmentPriors
    Initial 1-sigma values and noise densities (SI), with ``from_grade``.
MEASUREMENT_H
    The velocity measurement ``z = dv``, shape (3, 12).
SIGMA_Z_FLOOR_MPS
    Floor of the velocity measurement noise [m/s].
FILTER_PERIOD_S
    The static filter's default period [s].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sinsalign import earth
from sinsalign.kalman import check_priors, per_axis
from sinsalign.units import ARCMIN

#: The static filter's default period [s]: ten IMU samples at 100 Hz.
FILTER_PERIOD_S = 0.1
#: Measurement-noise floor [m/s]: the mechanisation's rounding, far below any sensor's noise;
#: it keeps S invertible when a noise-free record meets a noise-free sensor model.
SIGMA_Z_FLOOR_MPS = 1e-7
#: On a base fixed to the Earth the mechanised velocity *is* the velocity error.
MEASUREMENT_H = np.hstack([np.eye(3), np.zeros((3, 9))])


@dataclass(frozen=True)
class AlignmentPriors:
    """The static filter's sensor model: initial 1-sigma values and noise densities (SI).

    Attributes
    ----------
    sigma_phi0 : ndarray, shape (3,)
        Initial misalignment sigma [rad] (the coarse alignment's accuracy).
    sigma_dv0 : float
        Initial velocity-error sigma [m/s].
    sigma_eps0, sigma_nabla0 : float
        Gyro [rad/s] and accelerometer [m/s^2] bias sigma per axis.
    arw, vrw : float
        Angle [rad/sqrt(s)] and velocity [(m/s)/sqrt(s)] random walk.
    eps_rw, nabla_rw : float
        Bias drift densities [rad/s/sqrt(s)], [m/s^2/sqrt(s)].
    sigma_z : float or array_like, shape (3,)
        Velocity measurement noise [m/s], per ENU axis or one for all: quantisation, base
        sway. (The VRW is process noise: the mechanised velocity integrates it.)

    Raises
    ------
    ValueError
        A negative or non-finite value, or a zero ``sigma_phi0``.
    """

    sigma_phi0: np.ndarray
    sigma_dv0: float
    sigma_eps0: float
    sigma_nabla0: float
    arw: float
    vrw: float
    eps_rw: float = 0.0
    nabla_rw: float = 0.0
    sigma_z: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "sigma_phi0", per_axis(self.sigma_phi0))
        object.__setattr__(self, "sigma_z", per_axis(self.sigma_z))
        check_priors("alignment priors", self.sigma_phi0, self.sigma_dv0, self.sigma_eps0,
                     self.sigma_nabla0, self.arw, self.vrw, self.eps_rw, self.nabla_rw,
                     self.sigma_z)
        if np.any(self.sigma_phi0 == 0):
            raise ValueError("sigma_phi0 must be > 0 on every axis")

    @classmethod
    def from_grade(cls, grade, sigma_phi0_arcmin=(3.0, 3.0, 10.0), sigma_dv0_mps=1e-3,
                   sway_velocity_mps=0.0, accel_quant_mps=None):
        """Priors matching an IMU grade (:class:`sinsalign.sensors.ImuGrade`).

        The bias sigmas are :meth:`~sinsalign.sensors.ImuGrade.bias_sigmas` under the
        static inputs (the Earth rate for the gyros, g for the accelerometers): the
        filter has no scale states, and on a static base the scale-factor and
        non-orthogonality errors act as constant biases. The instability enters as
        the random walks :attr:`~sinsalign.sensors.ImuGrade.gyro_instability_rw` and
        :attr:`~sinsalign.sensors.ImuGrade.accel_instability_rw`.

        Parameters
        ----------
        grade : ImuGrade
        sigma_phi0_arcmin : array_like, shape (3,)
            Accuracy of the coarse alignment [arcmin].
        sigma_dv0_mps : float
            Initial velocity uncertainty [m/s].
        sway_velocity_mps : float
            Velocity disturbance of the base (wind, people boarding) [m/s].
        accel_quant_mps : float, optional
            The record's velocity quantum [m/s], where it is known (a record of integer
            counts); the grade's by default.

        Returns
        -------
        AlignmentPriors
        """
        quant = grade.accel_quant_mps if accel_quant_mps is None else accel_quant_mps
        sigma_eps0, sigma_nabla0 = grade.bias_sigmas(earth.OMEGA_IE,
                                                     float(earth.gravity_somigliana(0.0, 0.0)))
        return cls(
            sigma_phi0=np.asarray(sigma_phi0_arcmin, dtype=float) * ARCMIN,
            sigma_dv0=sigma_dv0_mps,
            sigma_eps0=sigma_eps0,
            sigma_nabla0=sigma_nabla0,
            arw=grade.arw_rad_rts,
            vrw=grade.vrw_mps_rts,
            eps_rw=grade.gyro_instability_rw,
            nabla_rw=grade.accel_instability_rw,
            # A pulse quantiser with carried residual: a uniform, non-accumulating error.
            sigma_z=float(np.hypot(quant / np.sqrt(12.0), sway_velocity_mps)),
        )

    def sigma0(self):
        """Initial 1-sigma of [dv, phi, eps_b, nabla_b], shape (12,) [SI]."""
        return np.concatenate([np.full(3, self.sigma_dv0), self.sigma_phi0,
                               np.full(3, self.sigma_eps0), np.full(3, self.sigma_nabla0)])

    def P0(self):
        """Initial covariance, shape (12, 12)."""
        return np.diag(self.sigma0() ** 2)

    def GQG(self):
        """Continuous process noise ``G Qc G^T``, shape (12, 12).

        The noise is the same on every sensor axis, so ``C_bn q I C_bn^T = q I``:
        it does not depend on the attitude.
        """
        q = np.repeat([self.vrw, self.arw, self.eps_rw, self.nabla_rw], 3) ** 2
        return np.diag(q)

    def R(self):
        """Velocity measurement noise covariance, shape (3, 3) [m^2/s^2], with the floor."""
        return np.diag(self.sigma_z**2 + SIGMA_Z_FLOOR_MPS**2)
