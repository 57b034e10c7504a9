"""Transfer alignment of a slave SINS from a master INS (course notes 7.4).

One error-state Kalman filter serves every matching scheme of
:mod:`sinsalign.matching`; the state models are

``"nav"`` (14)
    the notes' ``[phi(3), dV(3), dL, dlambda, eps_b(3), nabla_b(3)]`` -- slave
    misalignment phi (ENU), velocity and horizontal position errors, slave gyro
    and accelerometer errors (slave-body axes). Only position / velocity
    matching; the mounting misalignment is read off the aligned slave attitude,
    ``mu = log(C_mn^T C_sn)``.
``"mu"`` (17)
    + the residual mounting misalignment ``d_mu`` (master-body axes, constant).
    A given :class:`FlexureModel` is then treated as time-correlated
    measurement noise: R grows by its white-equivalent variance
    ``S_theta(0) / T = 4 sigma^2 / (beta T)`` (at least ``sigma^2``) and, for
    rate matching, by the variance of the flexure rate; position and velocity R
    grow likewise by the slave's flexure displacement ``d = k (theta x r)`` and by
    its rate (the variance of its window mean, :func:`sinsalign.matching.mean_gm2_rate_var`).
``"flexure"`` (23)
    + the flexure angle and rate ``theta, theta_dot`` per axis, the
    second-order Gauss-Markov model ``theta'' = -beta^2 theta - 2 beta theta' + w``,
    ``beta = 2.146 / tau``, PSD of w ``4 beta^3 sigma^2`` (stationary std sigma).
    The displacement ``d`` enters the position rows through theta and the velocity
    rows through theta and theta_dot (:func:`sinsalign.matching.displacement_jacobians`).

Each model optionally (``sensor_errors="bias+scale"``, or ``"auto"`` with non-zero
scale priors) appends 18 constant states: the slave gyros' and accelerometers'
scale-factor / non-orthogonality matrices ``K = S + M`` (row-major, slave-body
axes), driving ``phi' += -C_sn K_g omega_ib^s`` and ``dv' += C_sn K_a f^s`` (F
from the step means of ``C_sn kron(I, u^T)`` over the compensated increments u),
with the rate / specific-force matching rows ``+ K omega`` / ``+ K f``. A common
rotation of both triads' non-orthogonality looks exactly like a change of mu,
so mu's sigma cannot fall below the prior of that rotation (~10-15 arcsec for a
20 arcsec grade). Without these states a fast-rotating slave (1.1 rad/s wing
rock) leaves mu biased by ~0.3 arcmin while the filter claims ~0.05 arcmin.

Dynamics: :func:`sinsalign.errormodel.nav_error_F` without the height error
(rows and columns of ``dh`` dropped), ``phi' += -C_sn eps``,
``dv' += C_sn nabla``, random-walk biases, constant mu.

Initialisation: the slave starts from the master's attitude (``C_sm_hat = I``),
its lever-arm-compensated velocity and position. Its initial misalignment is
then ``phi_0 = C_mn (mu + theta_0) + phi_master``, so P0 carries the
correlation ``P[phi, mu] = C_mn P_mu`` (and likewise for theta); its velocity
error ``dv_0 = -C_mn (omega x d_0 + d_dot_0)`` carries the displacement rate
(``P[dv, theta_dot]``; the initial displacement itself, millimetres, is left out of
the position prior).

Closed loop in segments (as :mod:`sinsalign.fine_kf`): the slave increments
are mechanised by :func:`sinsalign.strapdown.strapdown` over ``segment_s``; the
filter runs over the segment's filter steps (Phi, Q and H built for all of them
at once); at the segment's end phi, dv, dL, dlambda are fed back into the
slave's state, the bias, K and mu estimates are accumulated (the next segment's
increments are compensated, ``(I + K_hat)^-1 (d - b_hat dt)``, its measurements use
``C_sm_hat``)
and those states zeroed; theta is not fed back. Both attitude-like errors
are left (reference-axis) perturbations -- ``C_sn = exp([phi x]) C_sn_hat``,
``C_sm = exp([d_mu x]) C_sm_hat`` -- so a feedback keeps the unobservable
direction of a rotation about a fixed axis (``phi = s C_mn e``, ``d_mu = s e``)
the same in the new error coordinates and P needs no reset transformation.
(An additive ``mu_hat + d_mu`` would turn that direction by ``mu_hat / 2``
at each feedback, and the filter would make up information about it: tested.)
The slave height is reset to
the master's lever-arm-compensated height at every segment start, which holds
the (unstable, unmodelled) vertical position channel.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from sinsalign import earth, kalman
from sinsalign.transfer import matching
from sinsalign.errormodel import nav_error_F
from sinsalign.io import ImuRecord
from sinsalign.errors import InputError
from sinsalign.units import ARCMIN, ARCSEC, DPH, UG
from sinsalign.rotations import dcm_to_rotvec, misalignment, rotvec_to_dcm
from sinsalign.strapdown import NavSolution, strapdown
from sinsalign.vibration import Vibration

MODELS = ("nav", "mu", "flexure")
SENSOR_ERRORS = ("auto", "bias", "bias+scale")
MEASUREMENTS = ("average", "sample")
#: beta * tau of the second-order Gauss-Markov flexure model (1/e correlation at lag tau).
BETA_PER_TAU = 2.146
FILTER_PERIOD_RANGE_S = (0.01, 2.0)
MRAD = 1e-3

PHI, DV, POS, EPS, NABLA = slice(0, 3), slice(3, 6), slice(6, 8), slice(8, 11), slice(11, 14)
MU, THETA, THETA_DOT = slice(14, 17), slice(17, 20), slice(20, 23)
STATE_NAMES = ("phi_E", "phi_N", "phi_U", "dv_E", "dv_N", "dv_U", "dL", "dlambda",
               "eps_x", "eps_y", "eps_z", "nabla_x", "nabla_y", "nabla_z",
               "mu_x", "mu_y", "mu_z", "theta_x", "theta_y", "theta_z",
               "theta_dot_x", "theta_dot_y", "theta_dot_z")
N_STATES = {"nav": 14, "mu": 17, "flexure": 23}
#: The 18 scale-factor / non-orthogonality states appended by ``sensor_errors="bias+scale"``:
#: row-major ``K = S + M`` of the slave gyros (kg) and accelerometers (ka), slave-body axes.
SCALE_STATE_NAMES = tuple(f"{s}_{i}{j}" for s in ("kg", "ka") for i in "xyz" for j in "xyz")
N_SCALE = len(SCALE_STATE_NAMES)


class _Layout(NamedTuple):
    """Which states a run carries: the model's, plus the scale states if ``scale``."""

    model: str
    scale: bool

    @property
    def n_base(self):
        return N_STATES[self.model]

    @property
    def n(self):
        return self.n_base + N_SCALE * self.scale

    @property
    def has_mu(self):
        return self.model != "nav"

    @property
    def has_flex(self):
        return self.model == "flexure"

    @property
    def KG(self):
        return slice(self.n_base, self.n_base + 9)

    @property
    def KA(self):
        return slice(self.n_base + 9, self.n_base + 18)
#: Largest |F T| (infinity norm) handed to the series discretisation.
_SERIES_NORM = 0.5


@dataclass(frozen=True)
class FlexureModel:
    """Second-order Gauss-Markov flexure per master-body axis.

    Attributes
    ----------
    sigma_rad : ndarray, shape (3,)
        Stationary std of the flexure angle [rad].
    tau_s : ndarray, shape (3,)
        Correlation time [s] (``beta = 2.146 / tau``).
    span_factor : float
        k of the slave's displacement by the flexure, ``d = k (theta x r)`` (r the
        lever arm): the tip deflection over tip slope times span. The default 0.75
        is a uniformly loaded cantilever, the testbed's assumption
        (``testbed.flexure.SPAN_FACTOR``); 1 is a rigid rotation of the lever arm,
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
    sigma_att_master : float
        Master attitude error per axis [rad].
    sigma_v_master : float
        Master velocity error (plus lever-arm compensation error) [m/s].
    sigma_pos_master_m : float
        Master position error [m].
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
    sigma_att_master: float = 0.5 * ARCMIN
    sigma_v_master: float = 0.02
    sigma_pos_master_m: float = 1.0
    sigma_rate: float = 0.0
    sigma_f: float = 0.0
    sigma_gyro_scale: float = 0.0
    sigma_gyro_misalign: float = 0.0
    sigma_accel_scale: float = 0.0
    sigma_accel_misalign: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "sigma_mu0", np.broadcast_to(
            np.asarray(self.sigma_mu0, dtype=float), (3,)).copy())
        values = np.concatenate([self.sigma_mu0, [
            self.sigma_eps0, self.sigma_nabla0, self.arw, self.vrw, self.eps_rw, self.nabla_rw,
            self.master_arw, self.master_vrw, self.sigma_att_master, self.sigma_v_master,
            self.sigma_pos_master_m, self.sigma_rate, self.sigma_f, *self._scale_sigmas]])
        if not np.all(np.isfinite(values)) or np.any(values < 0):
            raise ValueError("transfer priors must be finite and >= 0")
        if np.any(self.sigma_mu0 == 0) or self.sigma_v_master == 0 or self.sigma_pos_master_m == 0:
            raise ValueError("sigma_mu0, sigma_v_master and sigma_pos_master_m must be > 0")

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
    """

    mu: np.ndarray
    t: np.ndarray | None = None
    theta: np.ndarray | None = None
    C_sn: np.ndarray | None = None


@dataclass
class TransferResult:
    """Result of :func:`transfer_align`: histories at every filter epoch ``t`` (m,).

    Attributes
    ----------
    scheme, model, measurement : str
    filter_period_s : float
        Filter period actually used (a whole number of IMU intervals) [s].
    t : ndarray, shape (m,)
    mu, sigma_mu : ndarray, shape (m, 3)
        Mounting misalignment estimate and its sigma [rad], master-body axes.
    phi, sigma_phi : ndarray, shape (m, 3)
        The slave's misalignment estimated at each epoch (before feedback) [rad], ENU.
    gyro_bias, sigma_gyro_bias : ndarray, shape (m, 3)
        Slave gyro bias [rad/s].
    accel_bias, sigma_accel_bias : ndarray, shape (m, 3)
        Slave accelerometer bias [m/s^2].
    theta, sigma_theta : ndarray, shape (m, 3) or None
        Flexure angle [rad] (model ``"flexure"`` only).
    C_sn : ndarray, shape (m, 3, 3)
        Corrected slave attitude.
    nis : ndarray, shape (m,)
        Normalised innovation squared.
    sigma0 : ndarray, shape (n_states,)
        Initial sigma of every state.
    P : ndarray, shape (n_states, n_states)
        Final covariance.
    truth : TransferTruth or None
    sensor_errors : {"bias", "bias+scale"}
        The slave sensor-error states carried (``"auto"`` resolved).
    gyro_matrix, accel_matrix : ndarray, shape (m, 3, 3) or None
        Slave ``K = S + M`` estimates (scale factors on the diagonal), ``"bias+scale"`` only.
    sigma_gyro_matrix, sigma_accel_matrix : ndarray, shape (m, 3, 3) or None
        Their sigmas.
    """

    scheme: str
    model: str
    measurement: str
    filter_period_s: float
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
    C_sn: np.ndarray
    nis: np.ndarray
    sigma0: np.ndarray
    P: np.ndarray
    truth: TransferTruth | None = None
    sensor_errors: str = "bias"
    gyro_matrix: np.ndarray | None = None
    sigma_gyro_matrix: np.ndarray | None = None
    accel_matrix: np.ndarray | None = None
    sigma_accel_matrix: np.ndarray | None = None

    @property
    def state_names(self):
        names = STATE_NAMES[:N_STATES[self.model]]
        return names + SCALE_STATE_NAMES if self.sensor_errors == "bias+scale" else names

    def _truth_at_epochs(self, values):
        k = np.clip(np.searchsorted(self.truth.t, self.t - 1e-9), 0, len(self.truth.t) - 1)
        return values[k]

    @property
    def mu_error(self):
        """Estimate minus truth of mu [rad], shape (m, 3), or None without truth."""
        return None if self.truth is None else self.mu - self.truth.mu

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
        return _settling_time(self.t, value <= threshold_rad)

    def converged(self, ratio=0.2):
        """Per state: True if its sigma fell below ``ratio`` times its initial sigma."""
        sigma = np.sqrt(np.diag(self.P))
        return {name: bool(s <= ratio * s0)
                for name, s, s0 in zip(self.state_names, sigma, self.sigma0)}

    def summary(self):
        """DESIGN.md summary keys (arc-minutes, deg/h, micro-g; lists for JSON).

        ``mu_arcmin`` / ``sigma_mu_arcmin``: the constant mounting misalignment
        at the last epoch, master-body [x, y, z]; ``phi_arcmin`` /
        ``sigma_phi_arcmin``: the slave's misalignment [E, N, U] estimated at the
        last epoch (what the last feedback corrects); ``theta_flex_arcmin``: the
        flexure angle (model ``"flexure"``); ``t_1mrad_s``, ``t_1arcmin_s``: when
        each mu axis's 1-sigma got below the threshold for good (None: never);
        ``converged``: per state, see :meth:`converged`; with ``"bias+scale"``
        ``gyro_scale_ppm``, ``gyro_misalign_arcsec`` and the accelerometer's (and
        their ``sigma_``). With truth also the
        errors ``mu_error_arcmin``, ``phi_error_arcmin`` (corrected slave attitude),
        ``theta_flex_error_arcmin`` and the error-based times ``t_1*_error_s``.
        """
        out = {
            "scheme": self.scheme, "model": self.model, "measurement": self.measurement,
            "filter_period_s": self.filter_period_s, "duration_s": float(self.t[-1] - self.t[0]),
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
        if self.theta is not None:
            out["theta_flex_arcmin"] = _list(self.theta[-1] / ARCMIN)
            out["sigma_theta_flex_arcmin"] = _list(self.sigma_theta[-1] / ARCMIN)
        if self.gyro_matrix is not None:
            out.update(_scale_summary("gyro", self.gyro_matrix[-1], self.sigma_gyro_matrix[-1]))
            out.update(_scale_summary("accel", self.accel_matrix[-1],
                                      self.sigma_accel_matrix[-1]))
        if self.truth is not None:
            out["mu_error_arcmin"] = _list(self.mu_error[-1] / ARCMIN)
            out["t_1mrad_error_s"] = _list(self.time_to_reach(MRAD, "error"))
            out["t_1arcmin_error_s"] = _list(self.time_to_reach(ARCMIN, "error"))
            if self.phi_error is not None:
                out["phi_error_arcmin"] = _list(self.phi_error[-1] / ARCMIN)
            if self.theta_error is not None:
                out["theta_flex_error_arcmin"] = _list(self.theta_error[-1] / ARCMIN)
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


def _settling_time(t, ok):
    """First t after which ok (m, 3) holds to the end; NaN where it fails at the end."""
    m = len(t)
    bad = ~ok
    last_bad = np.where(bad.any(axis=0), m - 1 - np.argmax(bad[::-1], axis=0), -1)
    out = np.full(ok.shape[1], np.nan)
    good = last_bad < m - 1
    out[good] = t[last_bad[good] + 1]
    return out


# --- inputs ----------------------------------------------------------------------------

def _nav_at(nav, ts):
    """Master navigation at times ts: positions and velocity linear, attitude geodesic."""
    t = np.asarray(nav.t, dtype=float)
    if len(t) == len(ts) and np.allclose(t, ts, rtol=0.0, atol=1e-9):
        return nav
    if t[0] > ts[0] + 1e-9 or t[-1] < ts[-1] - 1e-9:
        raise InputError(f"master navigation covers [{t[0]:g}, {t[-1]:g}] s, "
                         f"not the slave record [{ts[0]:g}, {ts[-1]:g}] s")
    k = np.clip(np.searchsorted(t, ts, side="right") - 1, 0, len(t) - 2)
    w = np.clip((ts - t[k]) / (t[k + 1] - t[k]), 0.0, 1.0)
    lin = [np.interp(ts, t, x) for x in (nav.lat, nav.lon, nav.h)]
    v_n = np.column_stack([np.interp(ts, t, nav.v_n[:, i]) for i in range(3)])
    rel = dcm_to_rotvec(np.swapaxes(nav.C_bn[k], -1, -2) @ nav.C_bn[k + 1])
    C = nav.C_bn[k] @ rotvec_to_dcm(w[:, None] * rel)
    return NavSolution(ts, *lin, v_n, C)


def _check_imu(imu, what):
    if not isinstance(imu, ImuRecord):
        raise ValueError(f"{what} must be an ImuRecord")
    if len(imu) < 2 or not np.all(np.diff(imu.t) > 0):
        raise InputError(f"{what}: needs >= 2 samples with increasing time stamps")
    if not (np.all(np.isfinite(imu.dtheta)) and np.all(np.isfinite(imu.dv))):
        raise InputError(f"{what}: increments contain NaN or inf")


def _check_inputs(slave_imu, master_imu, master_nav, lever_arm_m, scheme, model, flexure,
                  filter_period_s, measurement):
    _check_imu(slave_imu, "slave IMU")
    _check_imu(master_imu, "master IMU")
    if len(master_imu) != len(slave_imu) or not np.allclose(
            master_imu.t, slave_imu.t, rtol=0.0, atol=1e-6):
        raise InputError("master and slave IMU time stamps differ (resample one onto the other)")
    if not isinstance(master_nav, NavSolution):
        raise ValueError("master_nav must be a NavSolution")
    r = np.asarray(lever_arm_m, dtype=float)
    if r.shape != (3,) or not np.all(np.isfinite(r)):
        raise ValueError(f"lever arm must be 3 finite numbers [m], got {lever_arm_m!r}")
    components = matching.parse_scheme(scheme)
    if model not in MODELS:
        raise ValueError(f"unknown state model {model!r}; use one of {', '.join(MODELS)}")
    if model == "nav" and matching.NEEDS_MU.intersection(components):
        raise ValueError(f"scheme {scheme!r} needs the mounting misalignment: use model 'mu' "
                         "or 'flexure'")
    if model == "flexure" and flexure is None:
        raise ValueError("model 'flexure' needs a FlexureModel")
    if flexure is not None and not isinstance(flexure, FlexureModel):
        raise ValueError("flexure must be a FlexureModel or None")
    if measurement not in MEASUREMENTS:
        raise ValueError(f"measurement must be one of {', '.join(MEASUREMENTS)}, "
                         f"got {measurement!r}")
    dt_imu = float(np.median(slave_imu.dt))
    lo, hi = FILTER_PERIOD_RANGE_S
    if not (np.isfinite(filter_period_s) and lo <= filter_period_s <= hi):
        raise ValueError(f"filter period must be within [{lo}, {hi}] s, got {filter_period_s}")
    if filter_period_s < 0.999 * dt_imu:
        raise ValueError(f"filter period {filter_period_s} s is shorter than the IMU "
                         f"interval {dt_imu:g} s")
    return r, components, dt_imu, max(1, int(round(filter_period_s / dt_imu)))


# --- reference and model ---------------------------------------------------------------

def _sample_rates(dtheta, dt):
    """Angular rate at the samples 0..n from the interval-mean rates.

    Inside, the fourth-order interface value of cell averages
    ``(-r[k-2] + 7 r[k-1] + 7 r[k] - r[k+1]) / 12`` (exact for cubics on a
    uniform grid; the plain mean of the two neighbours is off by
    ``(omega dt)^2 / 6``, a 3e-3 m/s^2 lever-arm error in 0.5 Hz wing rock),
    and the one-sided stencils of the same order at and next to the ends
    (a low-order end value spoils the last sampled specific-force measurement).
    """
    r = dtheta / dt[:, None]
    if len(r) < 4:
        raise InputError("IMU records need at least 4 samples")
    w = np.empty((len(r) + 1, 3))
    w[2:-2] = (-r[:-3] + 7.0 * r[1:-2] + 7.0 * r[2:-1] - r[3:]) / 12.0
    w[:2] = _END_STENCIL @ r[:4]
    w[-2:] = (_END_STENCIL @ r[::-1][:4])[::-1]
    return w


#: One-sided fourth-order values at the first two cell interfaces from four cell averages.
_END_STENCIL = np.array([[25.0, -23.0, 13.0, -3.0], [3.0, 13.0, -5.0, 1.0]]) / 12.0


def _reference(nav_m, omega_m, r):
    """The slave's position, velocity and master attitude in the slave's n-frame, at the samples.

    Returns lat, lon, h, v_n (n+1, 3) and C_mn (n+1, 3, 3). The slave's local
    ENU frame is turned against the master's by ``theta_n = omega_en(d_n)``
    (the transport-rate formula with the offset ``d_n = C_mn r`` for the
    velocity), so vectors are re-expressed by ``exp(-[theta_n x])``: 1e-4 m/s
    at 200 m/s with a 5 m lever arm.
    """
    d_n = nav_m.C_bn @ r
    R_M, R_N = earth.radii(nav_m.lat)
    lat = nav_m.lat + d_n[:, 1] / (R_M + nav_m.h)
    lon = nav_m.lon + d_n[:, 0] / ((R_N + nav_m.h) * np.cos(nav_m.lat))
    h = nav_m.h + d_n[:, 2]
    C_nm = np.swapaxes(nav_m.C_bn, -1, -2)
    omega_em = omega_m - np.einsum("kij,kj->ki", C_nm, earth.omega_ie_n(nav_m.lat))
    v = nav_m.v_n + np.einsum("kij,kj->ki", nav_m.C_bn, np.cross(omega_em, r))
    C_ns_nm = rotvec_to_dcm(-earth.omega_en_n(nav_m.lat, nav_m.h, d_n))
    return lat, lon, h, np.einsum("kij,kj->ki", C_ns_nm, v), C_ns_nm @ nav_m.C_bn


def _step_sums(q, bounds):
    """Sum of per-interval q over each filter step (intervals bounds[j]..bounds[j+1]-1)."""
    cum = np.concatenate([np.zeros((1,) + q.shape[1:]), np.cumsum(q, axis=0)])
    return cum[bounds[1:]] - cum[bounds[:-1]]


def _step_means(q, bounds):
    """Trapezoidal mean of per-sample q over each filter step."""
    n = np.diff(bounds).reshape((-1,) + (1,) * (q.ndim - 1))
    return _step_sums(0.5 * (q[1:] + q[:-1]), bounds) / n


def _scale_coupling(C_bn, u, bounds, T):
    """Step means (m, 3, 9) of ``C_bn kron(I, u_b^T)`` from per-interval increments u (n, 3)."""
    per_interval = np.einsum("kai,kj->kaij", C_bn[:-1], u).reshape(len(u), 3, 9)
    return _step_sums(per_interval, bounds) / T[:, None, None]


def _state_F(nav, dth, dv, bounds, layout, flexure):
    """F (m, N, N) of every filter step from the slave mechanisation's step means.

    Returns F and the step lengths T (m,) [s]; dth, dv (n, 3) are the increments used.
    """
    T = _step_sums(np.diff(nav.t), bounds)
    C_sn = _step_means(nav.C_bn, bounds)
    f_n = _step_sums(np.einsum("kij,kj->ki", nav.C_bn[:-1], dv), bounds) / T[:, None]
    F9 = nav_error_F(_step_means(nav.lat, bounds), _step_means(nav.h, bounds),
                     _step_means(nav.v_n, bounds), f_n)
    F = np.zeros((len(T), layout.n, layout.n))
    F[:, :8, :8] = F9[:, :8, :8]
    F[:, PHI, EPS] = -C_sn
    F[:, DV, NABLA] = C_sn
    if layout.has_flex:
        F[:, THETA, THETA_DOT] = np.eye(3)
        F[:, THETA_DOT, THETA] = -np.diag(flexure.beta**2)
        F[:, THETA_DOT, THETA_DOT] = -np.diag(2.0 * flexure.beta)
    if layout.scale:
        F[:, PHI, layout.KG] = -_scale_coupling(nav.C_bn, dth, bounds, T)
        F[:, DV, layout.KA] = _scale_coupling(nav.C_bn, dv, bounds, T)
    return F, T


def _GQG(priors, layout, flexure):
    q = np.zeros(layout.n)
    q[PHI], q[DV] = priors.arw**2, priors.vrw**2
    q[EPS], q[NABLA] = priors.eps_rw**2, priors.nabla_rw**2
    if layout.has_flex:
        q[THETA_DOT] = 4.0 * flexure.beta**3 * flexure.sigma_rad**2
    return np.diag(q)


def _discretize(F, GQG, T):
    """Series discretisation after scaling T down by 2^s, then s squarings."""
    norm = np.max(np.sum(np.abs(F), axis=-1), axis=-1) * T
    s = int(max(0, np.ceil(np.log2(np.max(norm) / _SERIES_NORM))))
    Phi, Q = kalman.discretize(F, GQG, T / 2**s)
    for _ in range(s):
        Q = Phi @ Q @ np.swapaxes(Phi, -1, -2) + Q
        Phi = Phi @ Phi
    return Phi, Q


def _P0(priors, layout, flexure, C, lat_h, geometry):
    """Initial covariance with phi_0 = C_mn (mu + theta_0) + phi_master.

    C is the master attitude C_mn, lat_h the slave's latitude and height and geometry
    the master rate and the lever arm ``(omega, r)`` at the start.
    """
    lat, h = lat_h
    P_mu = np.diag(priors.sigma_mu0**2)
    P_th = np.zeros((3, 3)) if flexure is None else np.diag(flexure.sigma_rad**2)
    P = np.zeros((layout.n, layout.n))
    P[PHI, PHI] = C @ (P_mu + P_th) @ C.T + np.eye(3) * priors.sigma_att_master**2
    P[DV, DV] = np.eye(3) * priors.sigma_v_master**2
    R_M, R_N = earth.radii(lat)
    P[6, 6] = (priors.sigma_pos_master_m / (R_M + h)) ** 2
    P[7, 7] = (priors.sigma_pos_master_m / ((R_N + h) * np.cos(lat))) ** 2
    P[EPS, EPS] = np.eye(3) * priors.sigma_eps0**2
    P[NABLA, NABLA] = np.eye(3) * priors.sigma_nabla0**2
    if layout.has_mu:
        P[MU, MU] = P_mu
        P[PHI, MU] = C @ P_mu
        P[MU, PHI] = P[PHI, MU].T
    if layout.has_flex:
        P[THETA, THETA] = P_th
        P[THETA_DOT, THETA_DOT] = np.diag(flexure.rate_var)
        P[PHI, THETA] = C @ P_th
        P[THETA, PHI] = P[PHI, THETA].T
    if flexure is not None:
        _displacement_P0(P, layout, flexure, C, geometry)
    if layout.scale:
        k = np.arange(layout.n_base, layout.n)
        P[k, k] = priors.scale_variances()
    return P


def _displacement_P0(P, layout, flexure, C, geometry):
    """Add ``dv_0 = -(G_theta theta_0 + G_theta_dot theta_dot_0)`` to P (in place).

    theta_0 is also in phi_0 (``C_mn theta_0``), hence ``P[phi, dv]``.
    """
    _, G, G_dot = matching.displacement_jacobians(C, *geometry, flexure.span_factor)
    P_th, P_thd = np.diag(flexure.sigma_rad**2), np.diag(flexure.rate_var)
    P[DV, DV] += G @ P_th @ G.T + G_dot @ P_thd @ G_dot.T
    P[PHI, DV] -= C @ P_th @ G.T
    P[DV, PHI] = P[PHI, DV].T
    if layout.has_flex:
        P[DV, THETA], P[DV, THETA_DOT] = -G @ P_th, -G_dot @ P_thd
        P[THETA, DV], P[THETA_DOT, DV] = P[DV, THETA].T, P[DV, THETA_DOT].T


def _noise(priors, flexure, model, T, vibration=None, master_vibration=None):
    as_noise = flexure is not None and model != "flexure"
    as_states = model == "flexure"
    zero = np.zeros(3)
    return matching.MatchNoise(
        sigma_pos_m=priors.sigma_pos_master_m, sigma_v_mps=priors.sigma_v_master,
        sigma_att_rad=priors.sigma_att_master, sigma_rate_rad_s=priors.sigma_rate,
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
        vibration=vibration, master_vibration=master_vibration)


def _group_columns(layout):
    """State columns of each measurement-block group the layout carries."""
    cols = {"phi": [PHI], "dv": [DV], "pos": [POS], "eps": [EPS], "nabla": [NABLA]}
    if layout.has_mu:
        cols["a"] = [MU, THETA] if layout.has_flex else [MU]
    if layout.has_flex:
        cols["theta"], cols["theta_dot"] = [THETA], [THETA_DOT]
        cols["theta_epoch"], cols["theta_dot_epoch"] = [THETA], [THETA_DOT]
    if layout.scale:
        cols["kg"], cols["ka"] = [layout.KG], [layout.KA]
    return cols


def _assemble(measurements, layout, F, C_sm_hat):
    """Stack components into z (m, p), H (m, p, N) with the lag correction, R (m, p, p).

    The matching models give the ``a`` blocks for the slave-axis perturbation
    ``da`` of ``C_sm = C_sm_hat exp([da x])``; the states ``d_mu`` (and theta)
    are master-axis (left) perturbations, ``C_sm = exp([(d_mu + theta) x]) C_sm_hat``,
    so ``da = C_ms_hat (d_mu + theta)``. Blocks of states the layout does not carry
    are dropped. Groups named ``*_epoch`` refer to the state at the filter epoch itself
    and skip the lag correction.
    """
    C_ms = C_sm_hat.T
    z = np.concatenate([mm.z for mm in measurements], axis=1)
    m, p = z.shape
    H = np.zeros((m, p, layout.n))
    H_epoch = np.zeros((m, p, layout.n))
    R = np.zeros((m, p, p))
    lag = np.zeros((m, p))
    columns = _group_columns(layout)
    row = 0
    for mm in measurements:
        k = mm.z.shape[1]
        rows = slice(row, row + k)
        for group, block in mm.blocks.items():
            if group == "a":
                block = block @ C_ms
            target = H_epoch if group.endswith("_epoch") else H
            for cols in columns.get(group, ()):
                target[:, rows, cols] += block
        R[:, rows, rows] = mm.R
        lag[:, rows] = mm.lag[:, None]
        row += k
    H = H - lag[:, :, None] * (H @ F) + H_epoch
    return z, H, R


# --- the filter ------------------------------------------------------------------------

class _Data(NamedTuple):
    """The whole record at the slave samples 0..n."""

    ts: np.ndarray             # sample times (n+1,)
    slave: ImuRecord
    master: ImuRecord
    nav_m: NavSolution         # master navigation at ts
    ref: tuple                 # lat, lon, h, v_n, C_mn in the slave's n-frame (see _reference)
    omega_m: np.ndarray        # master inertial rate at ts (n+1, 3)


class _Context(NamedTuple):
    layout: _Layout
    GQG: np.ndarray
    noise: matching.MatchNoise
    components: tuple
    sample_mode: bool
    gravity: str
    lever_arm: np.ndarray
    flexure: FlexureModel | None


class _SlaveState(NamedTuple):
    nav0: NavSolution          # slave state at the segment start
    eps: np.ndarray            # accumulated gyro bias estimate [rad/s]
    nabla: np.ndarray          # accumulated accelerometer bias estimate [m/s^2]
    C_sm_hat: np.ndarray       # mounting estimate, exp([mu_hat x])
    K_g: np.ndarray            # accumulated gyro S + M estimate (3, 3)
    K_a: np.ndarray            # accumulated accelerometer S + M estimate (3, 3)


def _measurements(data, ctx, nav, a, b, local, F, dth, dvc, C_sm_hat):
    """z, H, R of every filter step of the segment of samples a..b."""
    w1 = local[1:]
    w0 = w1 - 1 if ctx.sample_mode else local[:-1]
    s = slice(a, b + 1)
    ref = data.ref
    seg = matching.SegmentData(
        nav.lat, nav.lon, nav.v_n, nav.C_bn, ref[0][s], ref[1][s], ref[2][s], ref[3][s],
        ref[4][s], data.omega_m[s], dth, dvc, data.master.dtheta[a:b],
        data.master.dv[a:b], np.diff(data.ts[s]), C_sm_hat, ctx.lever_arm,
        0.0 if ctx.flexure is None else ctx.flexure.span_factor)
    return _assemble([matching.MODELS[c](seg, w0, w1, ctx.noise) for c in ctx.components],
                     ctx.layout, F, C_sm_hat)


def _compensate(d, dt, bias, K):
    """Increments with the estimated bias and ``K = S + M`` removed: ``(I + K)^-1 (d - b dt)``."""
    return np.linalg.solve(np.eye(3) + K, (d - np.outer(dt, bias)).T).T


def _fed_back(x, layout):
    """The error state after feedback: only the flexure states are kept."""
    out = np.zeros_like(x)
    if layout.has_flex:
        out[THETA], out[THETA_DOT] = x[THETA], x[THETA_DOT]
    return out


def _segment(a, b, bounds, data, ctx, state, x, P):
    """Mechanise samples a..b, filter their steps; histories and the fed-back state."""
    ts, layout = data.ts, ctx.layout
    dt = np.diff(ts[a:b + 1])
    dth = _compensate(data.slave.dtheta[a:b], dt, state.eps, state.K_g)
    dvc = _compensate(data.slave.dv[a:b], dt, state.nabla, state.K_a)
    nav = strapdown(ts[a + 1:b + 1], dth, dvc, state.nav0, gravity=ctx.gravity,
                    chunk_s=2.0 * (ts[b] - ts[a]) + 1.0)
    local = bounds - a
    F, T = _state_F(nav, dth, dvc, local, layout, ctx.flexure)
    Phi, Q = _discretize(F, ctx.GQG, T)
    z, H, R = _measurements(data, ctx, nav, a, b, local, F, dth, dvc, state.C_sm_hat)
    m = len(T)
    xs, var, nis = np.empty((m, layout.n)), np.empty((m, layout.n)), np.empty(m)
    P_phi = np.empty((m, 3, 3))
    for k in range(m):
        x, P = kalman.predict(x, P, Phi[k], Q[k])
        x, P, inn = kalman.update(x, P, z[k], H[k], R[k])
        xs[k], var[k], nis[k], P_phi[k] = x, np.diag(P), inn.nis, P[PHI, PHI]
    C_fb = rotvec_to_dcm(xs[:, PHI]) @ nav.C_bn[local[1:]]
    hist = (ts[bounds[1:]], xs, var, P_phi, C_fb, nis, np.broadcast_to(state.eps, (m, 3)),
            np.broadcast_to(state.nabla, (m, 3)), np.broadcast_to(state.C_sm_hat, (m, 3, 3)),
            np.broadcast_to(state.K_g, (m, 3, 3)), np.broadcast_to(state.K_a, (m, 3, 3)))
    scale = layout.scale
    new = _SlaveState(
        NavSolution(ts[b], nav.lat[-1] - x[6], nav.lon[-1] - x[7], data.ref[2][b],
                    nav.v_n[-1] - x[DV], C_fb[-1]),
        state.eps + x[EPS], state.nabla + x[NABLA],
        rotvec_to_dcm(x[MU]) @ state.C_sm_hat if layout.has_mu else state.C_sm_hat,
        state.K_g + x[layout.KG].reshape(3, 3) if scale else state.K_g,
        state.K_a + x[layout.KA].reshape(3, 3) if scale else state.K_a)
    return new, _fed_back(x, layout), P, hist


def _epoch_bounds(n, n_per, n_seg):
    """Sample indices of the filter epochs, and of the segments' ends among them."""
    bounds = np.arange(0, n + 1, n_per)
    if bounds[-1] != n:
        bounds = np.append(bounds, n)
    return bounds, list(range(0, len(bounds) - 1, n_seg)) + [len(bounds) - 1]


def _scale_result(xs, sig, K_g, K_a, layout):
    """Histories of the slave K estimates and sigmas (m, 3, 3), or Nones."""
    if not layout.scale:
        return dict.fromkeys(("gyro_matrix", "sigma_gyro_matrix", "accel_matrix",
                              "sigma_accel_matrix"))
    m = len(xs)
    return dict(gyro_matrix=K_g + xs[:, layout.KG].reshape(m, 3, 3),
                sigma_gyro_matrix=sig[:, layout.KG].reshape(m, 3, 3),
                accel_matrix=K_a + xs[:, layout.KA].reshape(m, 3, 3),
                sigma_accel_matrix=sig[:, layout.KA].reshape(m, 3, 3))


def _result(hist, ctx, data, P, sigma0, priors):
    t, xs, var, P_phi, C_fb, nis, eps, nabla, C_sm, K_g, K_a = (np.concatenate(h)
                                                                 for h in zip(*hist))
    sig = np.sqrt(var)
    layout = ctx.layout
    if layout.has_mu:
        mu, sigma_mu = dcm_to_rotvec(rotvec_to_dcm(xs[:, MU]) @ C_sm), sig[:, MU]
    else:
        # mu read off the aligned slave: log(C_mn^T C_sn), error C_nm dphi (+ master error).
        k = np.searchsorted(data.ts, t - 1e-9)
        C_nm = np.swapaxes(data.ref[4][k], -1, -2)
        mu = dcm_to_rotvec(C_nm @ C_fb)
        P_mu = C_nm @ P_phi @ np.swapaxes(C_nm, -1, -2)
        sigma_mu = np.sqrt(np.diagonal(P_mu, axis1=1, axis2=2) + priors.sigma_att_master**2)
    flex = layout.has_flex
    return dict(t=t, mu=mu, sigma_mu=sigma_mu, phi=xs[:, PHI], sigma_phi=sig[:, PHI],
                gyro_bias=eps + xs[:, EPS], sigma_gyro_bias=sig[:, EPS],
                accel_bias=nabla + xs[:, NABLA], sigma_accel_bias=sig[:, NABLA],
                theta=xs[:, THETA] if flex else None, sigma_theta=sig[:, THETA] if flex else None,
                C_sn=C_fb, nis=nis, sigma0=sigma0, P=P,
                sensor_errors="bias+scale" if layout.scale else "bias",
                **_scale_result(xs, sig, K_g, K_a, layout))


def _layout(model, sensor_errors, priors):
    if sensor_errors not in SENSOR_ERRORS:
        raise ValueError(f"sensor_errors must be one of {', '.join(SENSOR_ERRORS)}, "
                         f"got {sensor_errors!r}")
    if sensor_errors == "auto":
        return _Layout(model, priors.has_scale_errors)
    return _Layout(model, sensor_errors == "bias+scale")


def transfer_align(slave_imu, master_imu, master_nav, lever_arm_m, scheme, priors, *,
                   model="mu", flexure=None, filter_period_s=0.1, measurement="average",
                   segment_s=5.0, gravity="j2", truth=None, sensor_errors="auto",
                   vibration=None, master_vibration=None):
    """Transfer alignment of a slave SINS to a master INS.

    Parameters
    ----------
    slave_imu, master_imu : ImuRecord
        Increments of both IMUs on the same time stamps (slave- and master-body axes).
    master_nav : NavSolution
        Master navigation solution (or truth) covering the record; interpolated
        onto the IMU samples when sampled otherwise.
    lever_arm_m : array_like, shape (3,)
        Master IMU to slave IMU [m], master-body axes.
    scheme : str
        One of :data:`sinsalign.matching.SCHEMES`.
    priors : TransferPriors
    model : {"nav", "mu", "flexure"}
        State model (see the module notes).
    flexure : FlexureModel, optional
        Flexure statistics: states for ``model="flexure"``, measurement noise otherwise;
        its ``span_factor`` sets the slave's displacement ``d = k (theta x r)`` seen by
        position and velocity matching.
    filter_period_s : float
        Filter period, 0.01 to 2 s and not shorter than the IMU interval;
        rounded to a whole number of IMU intervals.
    measurement : {"average", "sample"}
        Measurements averaged over the filter period or sampled at its end.
    segment_s : float
        Length of the closed-loop feedback segments [s].
    gravity : {"j2", "somigliana"}
        Gravity model of the slave mechanisation.
    truth : TransferTruth, optional
        Known truth; the result then reports errors.
    sensor_errors : {"auto", "bias", "bias+scale"}
        Slave sensor-error states: the biases only, or also the 18 scale-factor /
        non-orthogonality states ``K = S + M`` of both triads (``phi' += -C_sn K_g
        omega_ib^s``, ``dv' += C_sn K_a f^s``; constant, priors from
        ``priors.sigma_*_scale`` / ``sigma_*_misalign``). ``"auto"`` carries them
        when any of those priors is non-zero (as :meth:`TransferPriors.from_grade`
        sets them): without them the filter is over-confident whenever the slave
        rotates fast (under 1.1 rad/s wing rock a 20 arcsec gyro non-orthogonality
        looks like a mounting misalignment).
    vibration : sinsalign.vibration.Vibration, optional
        The slave's vibration relative to the master (e.g. wing modes): its window-mean
        acceleration, rate, angle and velocity go into the R of the specific-force,
        rate, attitude and velocity rows. None: no vibration (the previous behaviour).
    master_vibration : sinsalign.vibration.Vibration, optional
        Airframe vibration shared by both IMUs (e.g. the engine's at the master): it
        cancels except through the sampled lever-arm term of specific-force matching,
        whose error goes into R.

    Returns
    -------
    TransferResult
    """
    r, components, dt_imu, n_per = _check_inputs(
        slave_imu, master_imu, master_nav, lever_arm_m, scheme, model, flexure,
        filter_period_s, measurement)
    if not isinstance(priors, TransferPriors):
        raise ValueError("priors must be a TransferPriors")
    for name, v in (("vibration", vibration), ("master_vibration", master_vibration)):
        if v is not None and not isinstance(v, Vibration):
            raise ValueError(f"{name} must be a sinsalign.vibration.Vibration or None")
    if not (np.isfinite(segment_s) and segment_s >= n_per * dt_imu):
        raise ValueError("segment_s must be >= the filter period")
    ts = np.concatenate([[slave_imu.t0], slave_imu.t])
    nav_m = _nav_at(master_nav, ts)
    omega_m = _sample_rates(master_imu.dtheta, np.diff(ts))
    ref = _reference(nav_m, omega_m, r)
    data = _Data(ts, slave_imu, master_imu, nav_m, ref, omega_m)
    layout = _layout(model, sensor_errors, priors)
    T_filter = n_per * dt_imu
    ctx = _Context(layout, _GQG(priors, layout, flexure),
                   _noise(priors, flexure, model, T_filter, vibration, master_vibration),
                   components,
                   measurement == "sample", gravity, r, flexure)
    P = _P0(priors, layout, flexure, ref[4][0], (ref[0][0], ref[2][0]), (omega_m[0], r))
    sigma0 = np.sqrt(np.diag(P))
    state = _SlaveState(NavSolution(ts[0], ref[0][0], ref[1][0], ref[2][0], ref[3][0],
                                    ref[4][0]), np.zeros(3), np.zeros(3), np.eye(3),
                         np.zeros((3, 3)), np.zeros((3, 3)))
    bounds, seg_ends = _epoch_bounds(len(slave_imu), n_per,
                                     max(1, int(round(segment_s / T_filter))))
    x = np.zeros(layout.n)
    hist = []
    for i, j in zip(seg_ends[:-1], seg_ends[1:]):
        state, x, P, h = _segment(bounds[i], bounds[j], bounds[i:j + 1], data, ctx, state, x, P)
        hist.append(h)
    fields = _result(hist, ctx, data, P, sigma0, priors)
    return TransferResult(scheme=scheme, model=model, measurement=measurement,
                          filter_period_s=T_filter, truth=truth, **fields)
