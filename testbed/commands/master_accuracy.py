"""The master INS's error model handed to the transfer filter: given, default, or a fly run's.

``--master-accuracy POS_M,VEL_MPS,ATT_ARCSEC [--master-error-tau-s T]`` for plain files
(:func:`master_accuracy`); a fly run's free-inertial master INS's own statistics over its
record (:func:`fly_master_accuracy`); and that master INS's true attitude error, the truth of
the computed-frame mu (:func:`master_psi`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sinsalign.errors import InputError
from sinsalign.sensors import get_grade
from sinsalign.transfer import TransferPriors
from sinsalign.transfer.master_error import free_inertial_sigmas
from sinsalign.units import ARCMIN, ARCSEC


@dataclass(frozen=True)
class MasterAccuracy:
    """The master's error model handed to the filter (1 sigma, SI, ENU).

    Attributes
    ----------
    sigma_pos_m : float
        Horizontal position error [m].
    sigma_v_mps, sigma_att_rad : ndarray, shape (3,)
        Velocity [m/s] and attitude [rad] errors.
    tau_s : float
        Correlation time [s] (inf: random constants; 0: the white model).
    source : str
        ``"default"``, ``"--master-accuracy"`` or ``"fly run master INS"``.
    white : tuple of float, optional
        The white part of R (position [m], velocity [m/s], attitude [rad]); None: the
        default's, or the accuracy itself where that is smaller (an exact master stays exact).
    """

    sigma_pos_m: float
    sigma_v_mps: np.ndarray
    sigma_att_rad: np.ndarray
    tau_s: float
    source: str
    white: tuple | None = None

    def prior_fields(self):
        """The :class:`TransferPriors` fields."""
        out = dict(sigma_pos_master_m=self.sigma_pos_m, sigma_v_master=self.sigma_v_mps,
                   sigma_att_master=self.sigma_att_rad, master_error_tau_s=self.tau_s)
        if self.white is not None:
            return dict(out, sigma_pos_master_white_m=self.white[0],
                        sigma_v_master_white=self.white[1], sigma_att_master_white=self.white[2])
        d = TransferPriors.__dataclass_fields__
        return dict(out,
                    sigma_pos_master_white_m=_white(d["sigma_pos_master_white_m"].default,
                                                    self.sigma_pos_m, _MIN_WHITE_POS_M),
                    sigma_v_master_white=_white(d["sigma_v_master_white"].default,
                                                np.max(self.sigma_v_mps), _MIN_WHITE_V_MPS),
                    sigma_att_master_white=_white(d["sigma_att_master_white"].default,
                                                  np.max(self.sigma_att_rad), 0.0))


#: The white part of R of fly runs (position [m], velocity [m/s], attitude [rad]): the
#: filter's former master noise, 1 m, 2 cm/s, 0.5 arcmin. It is no master error (that is in
#: the states) but the cover of what the filter does not model on a JSBSim flight: the
#: window-averaging approximations of long filter periods in wing rock (without it a 1 s
#: period over half a rock cycle claims 0.07 arcmin for a 0.4 arcmin error, NEES 275) and
#: the vibration left over.
FLY_WHITE = (1.0, 0.02, 0.5 * ARCMIN)


#: Floors of the white output noise (R must stay positive): 1 mm, 0.1 mm/s.
_MIN_WHITE_POS_M, _MIN_WHITE_V_MPS = 1e-3, 1e-4


def _white(default, accuracy, floor):
    return float(max(min(default, accuracy), floor))


def master_accuracy(values, tau_s=None):
    """:class:`MasterAccuracy` of ``--master-accuracy POS_M,VEL_MPS,ATT_ARCSEC`` and
    ``--master-error-tau-s`` (None: the filter's default, 1200 s).

    Raises
    ------
    InputError
        For other than three finite numbers >= 0 or a negative / NaN correlation time.
    """
    v = np.asarray(values, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)) or np.any(v < 0):
        raise InputError(f"--master-accuracy must be three numbers >= 0 POS_M,VEL_MPS,"
                         f"ATT_ARCSEC, got {np.asarray(values, dtype=float).tolist()}")
    tau = TransferPriors.__dataclass_fields__["master_error_tau_s"].default \
        if tau_s is None else float(tau_s)
    if not tau >= 0:
        raise InputError(f"--master-error-tau-s must be >= 0 s (inf: constant errors, 0: "
                         f"white), got {tau_s}")
    return MasterAccuracy(float(v[0]), np.full(3, v[1]), np.full(3, v[2] * ARCSEC), tau,
                          "--master-accuracy")


def white_master_accuracy():
    """The former white-noise model of the master's error: :data:`FLY_WHITE` per filter
    period and no error states (``tau_s = 0``) -- it averages the master's error out."""
    return MasterAccuracy(0.0, np.zeros(3), np.zeros(3), 0.0, "white (former model)", FLY_WHITE)


def as_white(accuracy):
    """The same master statistics in the white-noise model (``tau_s = 0``, no error states,
    their variance in R per filter period, no other white cover): what the former model
    claims when told the master's true accuracy."""
    return MasterAccuracy(accuracy.sigma_pos_m, accuracy.sigma_v_mps, accuracy.sigma_att_rad,
                          0.0, f"{accuracy.source}, as white noise",
                          (_MIN_WHITE_POS_M, _MIN_WHITE_V_MPS, 0.0))


def fly_master_accuracy(grade_name, imu_errors, nav_master, master_imu):
    """The error model of a fly run's free-inertial master INS over its record.

    Its initial errors (:class:`testbed.synth.master_ins.InitialErrorSigmas`) and the
    grade's biases, instabilities, random walks and scale / non-orthogonality errors (under
    the master IMU's largest net rotation ``|sum dtheta|``), propagated through the
    navigation error model over the record
    (:func:`sinsalign.transfer.master_error.free_inertial_sigmas`):
    sigma the largest std over the record, tau the record's length -- a Gauss-Markov process
    that from any epoch may wander by ``2 sigma^2 l / tau`` over a lag l covers the drift
    ``(rate l)^2`` of the real error for every lag within the record. Without IMU errors the
    master INS starts exact on exact increments: zero sigmas.
    """
    from testbed.synth.master_ins import InitialErrorSigmas

    duration = float(nav_master.t[-1] - nav_master.t[0])
    if not imu_errors:
        return MasterAccuracy(0.0, np.zeros(3), np.zeros(3), duration, "fly run master INS",
                              FLY_WHITE)
    init = InitialErrorSigmas()
    rotation = float(np.max(np.linalg.norm(np.cumsum(master_imu.dtheta, axis=0), axis=1)))
    att, vel, pos = free_inertial_sigmas(
        get_grade(grade_name), np.asarray(init.attitude_arcsec) * ARCSEC, init.velocity_mps,
        init.position_m, duration, nav_master.lat[0], nav_master.h[0], nav_master.v_n[0],
        rotation)
    return MasterAccuracy(pos, vel, att, duration, "fly run master INS", FLY_WHITE)


def master_psi(nav_master, truth_master, t):
    """The master INS's attitude error [rad] ENU at times t (interpolated per axis)."""
    from testbed.synth.master_ins import nav_errors

    phi = nav_errors(nav_master, truth_master)["phi_rad"]
    return np.column_stack([np.interp(t, truth_master.t, phi[:, i]) for i in range(3)])
