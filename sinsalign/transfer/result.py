"""Result of transfer alignment: the known truth of a simulated run and the filter's histories."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sinsalign.convergence import time_within
from sinsalign.rotations import dcm_to_rotvec, misalignment, rotvec_to_dcm
from sinsalign.transfer.consistency import Consistency
from sinsalign.transfer.states import Layout
from sinsalign.units import ARCMIN, ARCSEC, DPH, MRAD, UG


@dataclass(frozen=True)
class TransferTruth:
    """Known truth of a simulated run, for error statistics.

    Attributes
    ----------
    mu : ndarray, shape (3,)
        Mounting misalignment [rad].
    t : ndarray, shape (k,), optional
        Times of the arrays below [s].
    theta : ndarray, shape (k, 3), optional
        Flexure angle [rad].
    C_sn : ndarray, shape (k, 3, 3), optional
        True slave attitude.
    psi_master : ndarray, shape (k, 3), optional
        The master INS's attitude error [rad] ENU, ``C_mn_hat = exp(-[psi x]) C_mn``
        (:func:`sinsalign.rotations.misalignment` of its solution against its truth): what
        the mounting against the master's computed frame is compared with.
    """

    mu: np.ndarray
    t: np.ndarray | None = None
    theta: np.ndarray | None = None
    C_sn: np.ndarray | None = None
    psi_master: np.ndarray | None = None


@dataclass
class TransferResult:
    """Result of :func:`transfer_align`: histories at every filter epoch ``t`` (m,).

    Attributes
    ----------
    scheme, model, measurement : str
    filter_period_s : float
        Filter period actually used (a whole number of IMU intervals) [s].
    t0 : float
        Start of the aligned record: the start of its first IMU interval, one IMU
        interval before its first stamp [s].
    t : ndarray, shape (m,)
        Filter epochs [s]; the first is one filter period after ``t0``.
    mu, sigma_mu : ndarray, shape (m, 3)
        Mounting misalignment estimate and its sigma [rad], master-body axes, relative to
        the master's TRUE body frame.
    phi, sigma_phi : ndarray, shape (m, 3)
        The slave's misalignment estimated at each epoch (before feedback) [rad], ENU.
    gyro_bias, sigma_gyro_bias : ndarray, shape (m, 3)
        Slave gyro bias [rad/s].
    accel_bias, sigma_accel_bias : ndarray, shape (m, 3)
        Slave accelerometer bias [m/s^2].
    theta, sigma_theta : ndarray, shape (m, 3) or None
        Flexure angle [rad] (model ``"flexure"`` only).
    bending, sigma_bending : ndarray, shape (m, 3) or None
        The slave station's bending per load factor [rad/g], master-body axes
        (:mod:`sinsalign.transfer.bending`; only with a bending model).
    C_sn : ndarray, shape (m, 3, 3)
        Corrected slave attitude.
    nis : ndarray, shape (m,)
        Normalised innovation squared.
    sigma0 : ndarray, shape (n_states,)
        Initial sigma of every state.
    P : ndarray, shape (n_states, n_states)
        Final covariance.
    truth : TransferTruth or None
    P_mu : ndarray, shape (m, 3, 3) or None
        Covariance of mu at the epochs, where mu is a state (models ``"mu"``, ``"flexure"``).
    sensor_errors : {"bias", "bias+scale"}
        The slave sensor-error states carried (``"auto"`` resolved).
    gyro_matrix, accel_matrix : ndarray, shape (m, 3, 3) or None
        Slave ``K = S + M`` estimates (scale factors on the diagonal), ``"bias+scale"`` only.
    sigma_gyro_matrix, sigma_accel_matrix : ndarray, shape (m, 3, 3) or None
        Their sigmas.
    extras : tuple
        The optional state groups carried (:attr:`sinsalign.transfer.states.Layout.extras`).
    master_latency_s : float or None
        The bus latency given for a master without IMU [s] (None: master IMU used).
    latency_s, sigma_latency_s : float or None
        The estimated bus latency and its sigma [s] (None: not estimated).
    consistency : Consistency or None
        Whether the data follow the filter's model (innovation test and data checks).
    C_mn : ndarray, shape (m, 3, 3) or None
        The master's computed attitude at the epochs.
    mu_computed : ndarray, shape (m, 3) or None
        Mounting relative to the master's COMPUTED body frame, ``mu + C_nm psi_m`` [rad]
        (:mod:`sinsalign.transfer.master_error`).
    sigma_mu_computed : ndarray, shape (3,) or None
        Its sigma at the last epoch [rad].
    psi_master, sigma_psi_master : ndarray, shape (m, 3) or None
        The master's attitude error estimate and sigma [rad] ENU, where it is a state.
    master_error : dict or None
        The master-error model used: ``sigma_pos_m``, ``sigma_v_mps`` (ENU),
        ``sigma_att_arcsec`` (ENU), ``tau_s`` (None: infinite), ``states``.
    """

    scheme: str
    model: str
    measurement: str
    filter_period_s: float
    t0: float
    t: np.ndarray
    mu: np.ndarray
    sigma_mu: np.ndarray
    phi: np.ndarray
    sigma_phi: np.ndarray
    gyro_bias: np.ndarray
    sigma_gyro_bias: np.ndarray
    accel_bias: np.ndarray
    sigma_accel_bias: np.ndarray
    theta: np.ndarray | None
    sigma_theta: np.ndarray | None
    bending: np.ndarray | None
    sigma_bending: np.ndarray | None
    C_sn: np.ndarray
    nis: np.ndarray
    sigma0: np.ndarray
    P: np.ndarray
    truth: TransferTruth | None = None
    P_mu: np.ndarray | None = None
    sensor_errors: str = "bias"
    gyro_matrix: np.ndarray | None = None
    sigma_gyro_matrix: np.ndarray | None = None
    accel_matrix: np.ndarray | None = None
    sigma_accel_matrix: np.ndarray | None = None
    extras: tuple = ()
    master_latency_s: float | None = None
    latency_s: float | None = None
    sigma_latency_s: float | None = None
    consistency: Consistency | None = None
    C_mn: np.ndarray | None = None
    mu_computed: np.ndarray | None = None
    sigma_mu_computed: np.ndarray | None = None
    psi_master: np.ndarray | None = None
    sigma_psi_master: np.ndarray | None = None
    master_error: dict | None = None

    @property
    def state_names(self):
        """Name of every state carried."""
        return Layout(self.model, self.sensor_errors == "bias+scale", self.extras).names

    def _truth_at_epochs(self, values):
        k = np.clip(np.searchsorted(self.truth.t, self.t - 1e-9), 0, len(self.truth.t) - 1)
        return values[k]

    @property
    def nees_mu(self):
        """``e^T P_mu^-1 e`` of mu at every epoch (m,), chi-square with 3 degrees of freedom
        for an honest filter; None without truth or without mu states."""
        if self.truth is None or self.P_mu is None:
            return None
        e = self.mu_error
        return np.einsum("ki,ki->k", e, np.linalg.solve(self.P_mu, e[..., None])[..., 0])

    @property
    def mu_error(self):
        """Estimate minus truth of mu [rad], shape (m, 3), or None without truth."""
        return None if self.truth is None else self.mu - self.truth.mu

    @property
    def mu_computed_error(self):
        """``mu_computed`` minus its truth ``mu + C_nm psi_master`` [rad], (m, 3), where the
        truth carries the master's attitude error."""
        if (self.truth is None or self.truth.psi_master is None or self.mu_computed is None
                or self.C_mn is None):
            return None
        psi_b = np.einsum("kji,kj->ki", self.C_mn, self._truth_at_epochs(self.truth.psi_master))
        true_c = dcm_to_rotvec(rotvec_to_dcm(psi_b) @ rotvec_to_dcm(self.truth.mu))
        return self.mu_computed - true_c

    @property
    def theta_error(self):
        """Flexure estimate minus truth [rad], shape (m, 3), where both are known."""
        if self.theta is None or self.truth is None or self.truth.theta is None:
            return None
        return self.theta - self._truth_at_epochs(self.truth.theta)

    @property
    def phi_error(self):
        """Misalignment of the corrected slave attitude against truth [rad], (m, 3)."""
        if self.truth is None or self.truth.C_sn is None:
            return None
        return misalignment(self._truth_at_epochs(self.truth.C_sn), self.C_sn)

    def time_to_reach(self, threshold_rad, use="sigma"):
        """First time after which each mu axis stays within a threshold [s], shape (3,).

        Parameters
        ----------
        threshold_rad : float
            e.g. ``MRAD`` or ``ARCMIN``.
        use : {"sigma", "error"}
            Test the filter's 1-sigma, or the error against truth.

        Returns
        -------
        ndarray, shape (3,)
            NaN on an axis that is not within the threshold at the end.
        """
        if use == "sigma":
            value = self.sigma_mu
        elif use == "error":
            if self.truth is None:
                raise ValueError("time_to_reach(use='error') needs the truth")
            value = np.abs(self.mu_error)
        else:
            raise ValueError(f"use must be 'sigma' or 'error', got {use!r}")
        return time_within(self.t, value <= threshold_rad)

    def converged(self, ratio=0.2):
        """Per state: True if its sigma fell below ``ratio`` times its initial sigma."""
        sigma = np.sqrt(np.diag(self.P))
        return {name: bool(s <= ratio * s0)
                for name, s, s0 in zip(self.state_names, sigma, self.sigma0)}

    def summary(self):
        """The summary keys (conventions: docs/conventions.md): arc-minutes, deg/h, micro-g,
        lists for JSON.

        ``duration_s``: the aligned record's length, from ``t0`` to the last epoch.
        ``mu_arcmin`` / ``sigma_mu_arcmin``: the constant mounting misalignment
        at the last epoch, master-body [x, y, z]; ``phi_arcmin`` /
        ``sigma_phi_arcmin``: the slave's misalignment [E, N, U] estimated at the
        last epoch (what the last feedback corrects); ``theta_flex_arcmin``: the
        flexure angle (model ``"flexure"``); ``t_1mrad_s``, ``t_1arcmin_s``: when
        each mu axis's 1-sigma got below the threshold for good (None: never);
        ``converged``: per state, see :meth:`converged`; with ``"bias+scale"``
        ``gyro_scale_ppm``, ``gyro_misalign_arcsec`` and the accelerometer's (and
        their ``sigma_``); ``mu_computed_arcmin`` / ``sigma_mu_computed_arcmin``: the mounting
        against the master's computed body frame; ``master_error``: the master-error model
        (:attr:`master_error`). With truth also the
        errors ``mu_error_arcmin`` (against the master's TRUE body frame),
        ``mu_error_computed_arcmin`` (against its computed frame, where the truth carries
        the master's attitude error), ``phi_error_arcmin`` (corrected slave attitude),
        ``theta_flex_error_arcmin`` and the error-based times ``t_1*_error_s``.
        Without a master IMU ``master_latency_s`` (the given bus latency) and, when
        estimated, ``latency_s`` / ``sigma_latency_s``. With a bending model
        ``bending_mrad_per_g`` / ``sigma_bending_mrad_per_g``.
        ``consistent`` (and, when false, ``consistency_reason``) and the NIS window
        statistics: :meth:`Consistency.summary`.
        """
        out = {
            "scheme": self.scheme, "model": self.model, "measurement": self.measurement,
            "filter_period_s": self.filter_period_s, "duration_s": float(self.t[-1] - self.t0),
            "mu_arcmin": _list(self.mu[-1] / ARCMIN),
            "sigma_mu_arcmin": _list(self.sigma_mu[-1] / ARCMIN),
            "phi_arcmin": _list(self.phi[-1] / ARCMIN),
            "sigma_phi_arcmin": _list(self.sigma_phi[-1] / ARCMIN),
            "gyro_bias_dph": _list(self.gyro_bias[-1] / DPH),
            "accel_bias_ug": _list(self.accel_bias[-1] / UG),
            "t_1mrad_s": _list(self.time_to_reach(MRAD)),
            "t_1arcmin_s": _list(self.time_to_reach(ARCMIN)),
            "converged": self.converged(),
        }
        out.update(self._computed_summary())
        if self.consistency is not None:
            out.update(self.consistency.summary())
        if self.theta is not None:
            out["theta_flex_arcmin"] = _list(self.theta[-1] / ARCMIN)
            out["sigma_theta_flex_arcmin"] = _list(self.sigma_theta[-1] / ARCMIN)
        if self.bending is not None:
            out["bending_mrad_per_g"] = _list(self.bending[-1] / MRAD)
            out["sigma_bending_mrad_per_g"] = _list(self.sigma_bending[-1] / MRAD)
        if self.gyro_matrix is not None:
            out.update(_scale_summary("gyro", self.gyro_matrix[-1], self.sigma_gyro_matrix[-1]))
            out.update(_scale_summary("accel", self.accel_matrix[-1],
                                      self.sigma_accel_matrix[-1]))
        for key in ("master_latency_s", "latency_s", "sigma_latency_s"):
            if getattr(self, key) is not None:
                out[key] = float(getattr(self, key))
        if self.truth is not None:
            out["mu_error_arcmin"] = _list(self.mu_error[-1] / ARCMIN)
            out["t_1mrad_error_s"] = _list(self.time_to_reach(MRAD, "error"))
            out["t_1arcmin_error_s"] = _list(self.time_to_reach(ARCMIN, "error"))
            if self.phi_error is not None:
                out["phi_error_arcmin"] = _list(self.phi_error[-1] / ARCMIN)
            if self.theta_error is not None:
                out["theta_flex_error_arcmin"] = _list(self.theta_error[-1] / ARCMIN)
        return out


    def _computed_summary(self):
        """The computed-frame mu and the master-error model's summary keys."""
        out = {}
        if self.mu_computed is not None:
            out["mu_computed_arcmin"] = _list(self.mu_computed[-1] / ARCMIN)
            out["sigma_mu_computed_arcmin"] = _list(self.sigma_mu_computed / ARCMIN)
        if self.mu_computed_error is not None:
            out["mu_error_computed_arcmin"] = _list(self.mu_computed_error[-1] / ARCMIN)
        if self.master_error is not None:
            out["master_error"] = dict(self.master_error)
        return out


def _scale_summary(sensor, K, sigma):
    """Scale factors [ppm] (diagonal) and non-orthogonality [arcsec] (row-major xy, xz,
    yx, yz, zx, zy) of one sensor triad's K, with sigmas."""
    off = ~np.eye(3, dtype=bool)
    return {f"{sensor}_scale_ppm": _list(np.diag(K) * 1e6),
            f"sigma_{sensor}_scale_ppm": _list(np.diag(sigma) * 1e6),
            f"{sensor}_misalign_arcsec": _list(K[off] / ARCSEC),
            f"sigma_{sensor}_misalign_arcsec": _list(sigma[off] / ARCSEC)}


def _list(a):
    return [None if not np.isfinite(v) else float(v) for v in np.asarray(a, dtype=float)]
