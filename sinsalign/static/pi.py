"""Static-base fine alignment by parameter identification (course notes 7.2 (1)-(2)).

Public names
------------
align
    Identify the misalignment of a coarse attitude from a static record.
PiResult
    Its result.
static_velocity
    Mechanise a static record at a fixed, known site.
recursive_least_squares
    The notes' RLS with the adaptive noise variance.

Notes
-----
The IMU is mechanised from a coarse attitude ``C_bn0`` at the known, fixed
site (the notes' ``omega_in = omega_ie``, ``d(omega_in) = 0``). With the misalignment
convention of docs/conventions.md the attitude error obeys ``phi' = -omega_ie^n x phi - eps_n``,
i.e. ``phi = phi0 + x``, ``x' = A x + u``, ``u = A phi0 - eps_n``, and to second order
in t::

    phi_E = phi_E0 + u_E t + t^2/2 Omega (u_N sin L - u_U cos L)
    phi_N = phi_N0 + u_N t - t^2/2 Omega sin L u_E
    phi_U = phi_U0 + u_U t + t^2/2 Omega cos L u_E

The horizontal velocity follows ``dV_E' = -g phi_N + nabla_E``, ``dV_N' = +g phi_E + nabla_N``
(the notes' PI slide has the sign of g phi_E wrong in ``f_N``; its ``dV`` lines are right), so
``dV_i(t) = a1 t + a2 t^2 + a3 t^3`` with::

    a1E = nabla_E - g phi_N0    a2E = -g u_N / 2    a3E = g Omega sin L u_E / 6
    a1N = nabla_N + g phi_E0    a2N = +g u_E / 2    a3N = g Omega (u_N sin L - u_U cos L) / 6

(the notes write ``- a2`` in the regression; here the coefficient carries its sign).
Each channel is fitted by recursive least squares with the notes' adaptive
noise variance, and::

    phi_E0 = a1N / g,  phi_N0 = -a1E / g,
    u_E = 2 a2N / g,   u_N = -2 a2E / g,
    u_U = -6 a3N / (g Omega cos L) - 2 a2E tan L / g,
    phi_U0 = phi_N0 tan L - (u_E + eps_E) / (Omega cos L)   with eps_E taken as 0.

One departure from the slides: the last relation is applied mid-record,
``phi_U(T/2) = tan L phi_N(T/2) - (phi_E'(T/2) + eps_E) / (Omega cos L)`` with
``phi_E' = (2 a2N + 6 a3N t) / g``, and carried to t0 and to the last sample with
``phi_U' = Omega cos L phi_E`` (eps_U, unobservable, taken as 0). The slope of the
fitted polynomial is best determined mid-record; read at t0, as the slides do, the
heading noise is more than twice as large (measured: 237 vs 102 arcsec rms,
navigation grade, 300 s, 30 seeds). ``u_U`` rests on the tiny t^3 term and is poorly
determined in minutes; it is reported, not used.

The sigma. The RLS covariance ``Lambda (H^T H)^-1`` assumes white residuals; the velocity
residual is a random walk (the VRW) plus an integrated random walk (the tilt the ARW
drives), so it claims far too little (0.06 arcmin of heading where the error is
arcminutes). The reported covariance is instead the sandwich of the fit's linear map
over those noises (:func:`sinsalign.static.noise.fit_covariance`), with their densities
measured in the record itself (:func:`sinsalign.static.noise.increment_noise`: the
sensors' own random walks and white parts; the accelerometer bias drift from the grade), plus,
given a grade, the covariance of the static
limit its biases set (:func:`sinsalign.static.accuracy.limit_covariance`: the
unobservable east gyro bias, ``-eps_E / (Omega cos L)`` of heading). Where that puts the
heading sigma beyond :data:`~sinsalign.static.accuracy.HEADING_SIGMA_MAX_RAD` (a tactical
gyro: tens of degrees), the heading has no bound: variance inf. On a base that sways the
gyros' measured walk holds the sway too (the mechanisation follows real motion, so it is
not error): the sigma is then an upper bound. On the recorded laser-gyro van file it is
40 arcmin of heading noise (3.4 with the grade's ARW) where coarse, PI and the Kalman
filter agree within 0.2 arcmin.

Limits, honestly: ``nabla_E, nabla_N`` and ``eps_E`` are not separable from the
misalignment, so the corrected attitude keeps the same floor as a Kalman
filter, ``phi_E = -nabla_N / g``, ``phi_N = nabla_E / g``,
``phi_U = tan L nabla_E / g - eps_E / (Omega cos L)``. The covariance returned is the
RLS fit covariance: it ignores the bias floor above and treats the residuals as
white; angle random walk makes them an integrated random walk, so it is optimistic.
A least-squares fit that weights every sample alike also leaves more heading noise
than the Kalman filter, which models the random walk (about 1.8 x the
``ARW / (Omega cos L sqrt(T))`` limit, measured).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sinsalign import earth
from sinsalign.errors import InputError
from sinsalign.io import ImuRecord
from sinsalign.static.accuracy import HEADING_SIGMA_MAX_RAD, heading_determinable, limit_covariance, without_heading
from sinsalign.static.coarse import check_site
from sinsalign.static.noise import fit_covariance, increment_noise
from sinsalign.rotations import dcm_to_euler, orthonormalize, rotvec_to_dcm
from sinsalign.strapdown import Rz, body_frame_integrals
from sinsalign.units import ARCMIN

#: Most identifications of one record (re-linearisation passes).
MAX_PASSES = 4
#: Tilt a north gyro bias may build up over the record before it is compensated [rad].
RELINEARISE_TILT_RAD = ARCMIN


@dataclass(frozen=True)
class PiResult:
    """A parameter-identification fine alignment.

    Attributes
    ----------
    C_bn0, C_bn : ndarray, shape (3, 3)
        Corrected attitude at the record start ``t0`` and at the last sample ``t``.
    t0, t : float
        Start of the first increment interval and time of the last sample [s].
    phi0 : ndarray, shape (3,)
        Identified misalignment [E, N, U] of the input attitude at t0 [rad].
    phi : ndarray, shape (3,)
        Identified misalignment of the mechanised attitude at the last sample [rad].
    u : ndarray, shape (3,)
        Identified ``u = A phi0 - eps_n`` [rad/s].
    cov : ndarray, shape (6, 6)
        Noise covariance of ``[phi0, u]`` (about the static limit).
    cov_phi : ndarray, shape (3, 3)
        Covariance of ``phi`` against the truth: the noise part and, with a grade,
        the static limit's; heading variance inf where heading is not determinable.
    cov_phi_noise : ndarray, shape (3, 3)
        The noise part of ``cov_phi``: the deviation of ``phi`` from the static limit.
    heading_determinable : bool
        False when the grade's limit puts heading beyond the small-angle regime.
    walk_mps_rts, white_mps : ndarray, shape (2,)
        Velocity random walk and white velocity noise of the E and N channels, measured
        in the accelerometers [(m/s)/sqrt(s)], [m/s].
    arw_rad_rts : float
        Angle random walk measured in the gyros [rad/sqrt(s)].
    coef : ndarray, shape (2, 3)
        ``[a1, a2, a3]`` of the E and N channels [m/s^2, m/s^3, m/s^4].
    noise_var : ndarray, shape (2,)
        Final adaptive residual variance of the E and N channels [(m/s)^2].
    """

    C_bn0: np.ndarray
    C_bn: np.ndarray
    t0: float
    t: float
    phi0: np.ndarray
    phi: np.ndarray
    u: np.ndarray
    cov: np.ndarray
    cov_phi: np.ndarray
    coef: np.ndarray
    noise_var: np.ndarray
    cov_phi_noise: np.ndarray
    heading_determinable: bool
    walk_mps_rts: np.ndarray
    white_mps: np.ndarray
    arw_rad_rts: float

    @property
    def euler(self):
        """Pitch, roll, yaw [rad] at the last sample."""
        return tuple(float(a) for a in dcm_to_euler(self.C_bn))


def static_velocity(imu, lat, lon, h, C_bn0, gravity="j2"):
    """Mechanise increments at a fixed, known site from an initial attitude.

    The attitude is integrated exactly as in :func:`~sinsalign.strapdown.strapdown`
    (coning-corrected prefix product in the Earth-fixed-at-t0 inertial frame);
    the velocity is the integral of ``C_bn f_b + g_n`` in the site's n-frame. The
    position is held: no Schuler feedback and no Coriolis term on a base known
    to be still, which is the model the identification assumes.

    Parameters
    ----------
    imu : ImuRecord
        The static record.
    lat, lon, h : float
        Site [rad, rad, m].
    C_bn0 : ndarray, shape (3, 3)
        Attitude at the record start t0.
    gravity : {"j2", "somigliana"}
        Gravity model.

    Returns
    -------
    tau : ndarray, shape (n + 1,)
        Time since t0 [s].
    V_n : ndarray, shape (n + 1, 3)
        Velocity in ENU, zero at t0 [m/s] (the velocity error, the base being still).
    C_bn : ndarray, shape (3, 3)
        Mechanised attitude at the last sample.
    """
    tau = np.concatenate([[0.0], imu.t - imu.t0])
    C_b0b, dV_b0 = body_frame_integrals(imu.dtheta, imu.dv)
    C_ne = earth.C_ne(lat, lon)
    C_bi0 = C_ne @ C_bn0
    # The n-frame turns against e0 at the Earth rate; rotating each interval's
    # increment at its midpoint keeps the error O((Omega dt)^2).
    tau_mid = 0.5 * (tau[:-1] + tau[1:])
    dV_n = np.einsum("ij,kjl,lm,km->ki", C_ne.T, Rz(-earth.OMEGA_IE * tau_mid), C_bi0, dV_b0)
    g_n = earth.gravity_n(lat, lon, h, gravity)
    V_n = np.concatenate([np.zeros((1, 3)), np.cumsum(dV_n, axis=0)]) + np.outer(tau, g_n)
    C_bn = C_ne.T @ Rz(-earth.OMEGA_IE * tau[-1]) @ C_bi0 @ C_b0b[-1]
    return tau, V_n, C_bn


def recursive_least_squares(H, y, p0=1e6):
    """RLS over several channels sharing one regressor, with the notes' noise estimate.

    The gain is the notes' unit-weight form ``K = P H^T / (1 + H P H^T)``, so the
    estimate equals batch least squares; the adaptive residual variance
    ``Lambda(k+1) = Lambda(k) + (e(k)^2 - Lambda(k)) / (k + 1)``, with the prior residual
    ``e(k) = y(k) - H(k) theta(k)``, scales the covariance. (Putting Lambda into the
    gain, the notes' second form, weights each sample by 1 / Lambda at its time:
    the first samples, fitted while Lambda is still tiny, then dominate, and the
    heading noise nearly doubles -- measured 191 vs 102 arcsec rms.)

    Parameters
    ----------
    H : ndarray, shape (m, p)
        Regressor rows.
    y : ndarray, shape (m, q)
        Measurements of q channels.
    p0 : float
        Initial unit-weight parameter variance (a diffuse prior).

    Returns
    -------
    theta : ndarray, shape (q, p)
    P : ndarray, shape (q, p, p)
        Parameter covariance ``Lambda * (H^T H)^-1`` per channel.
    lam : ndarray, shape (q,)
        Final residual variance estimate.
    """
    m, p = H.shape
    theta = np.zeros((y.shape[1], p))
    P = p0 * np.eye(p)
    lam = np.zeros(y.shape[1])
    for k in range(m):
        h = H[k]
        e = y[k] - theta @ h
        lam += (e * e - lam) / (k + 1)
        Ph = P @ h
        K = Ph / (1.0 + Ph @ h)
        theta += np.outer(e, K)
        P = P - np.outer(K, Ph)
        P = 0.5 * (P + P.T)
    return theta, lam[:, None, None] * P, lam


def _identification_maps(lat, g, t_mid, t_end):
    """Linear maps from ``[a1E, a2E, a3E, a1N, a2N, a3N]`` to ``[phi0, u]`` and to ``phi(t_end)``.

    Heading comes from the slope of phi_E, best determined mid-record (at t0, as
    the slides read it, the slope of a fitted quadratic is two to three times
    noisier); it is carried to t0 and to the end with ``phi_U' = Omega cos L phi_E``.
    """
    W, cl, tl = earth.OMEGA_IE, np.cos(lat), np.tan(lat)
    z = np.zeros(3)

    def east(row):
        return np.concatenate([row, z])

    def north(row):
        return np.concatenate([z, row])

    def slope(t):  # d(dV)/dt
        return np.array([1.0, 2.0 * t, 3.0 * t**2])

    def velocity(t):
        return np.array([t, t**2, t**3])

    def phi_E(t):
        return north(slope(t)) / g

    def phi_N(t):
        return -east(slope(t)) / g

    phi_U_mid = tl * phi_N(t_mid) - north(np.array([0.0, 2.0, 6.0 * t_mid])) / (g * W * cl)
    phi_U0 = phi_U_mid - W * cl * north(velocity(t_mid)) / g
    phi_U_end = phi_U_mid + W * cl * north(velocity(t_end) - velocity(t_mid)) / g
    u_E = north(np.array([0.0, 2.0, 0.0])) / g
    u_N = -east(np.array([0.0, 2.0, 0.0])) / g
    u_U = -north(np.array([0.0, 0.0, 6.0])) / (g * W * cl) + tl * u_N
    J0 = np.array([phi_E(0.0), phi_N(0.0), phi_U0, u_E, u_N, u_U])
    JT = np.array([phi_E(t_end), phi_N(t_end), phi_U_end])
    return J0, JT


def align(imu, lat, lon, h, C_bn0, gravity="j2", fit_rate_hz=10.0, grade=None):
    """Fine alignment of a static record by parameter identification.

    Parameters
    ----------
    imu : ImuRecord
        The static record: angle [rad] and velocity [m/s] increments, b-frame (RFU).
    lat, lon, h : float
        Site [rad, rad, m].
    C_bn0 : array_like, shape (3, 3)
        Coarse attitude at the record start t0 (e.g. ``coarse.double_vector(...).C_bn0``).
    gravity : {"j2", "somigliana"}
        Gravity model.
    fit_rate_hz : float
        Rate at which the velocity is fed to the RLS. Successive samples of the
        velocity are strongly correlated (it is an integral), so feeding every
        IMU sample adds no information, only run time and false confidence.
    grade : ImuGrade, optional
        The IMU's class (:class:`sinsalign.sensors.ImuGrade`): its bias sigmas under the
        static inputs set the limit part of ``cov_phi``. Without it ``cov_phi`` is the
        noise part only.

    Returns
    -------
    PiResult

    Raises
    ------
    InputError
        A bad site (:func:`~sinsalign.static.coarse.check_site`) or a record too
        short for the fit.
    ValueError
        ``C_bn0`` not a rotation matrix, or a non-positive ``fit_rate_hz``.
    """
    if not isinstance(imu, ImuRecord):
        raise TypeError(f"imu must be a sinsalign.io.ImuRecord, got {type(imu).__name__}")
    C_bn0 = np.asarray(C_bn0, dtype=float)
    if C_bn0.shape != (3, 3) or not np.all(np.isfinite(C_bn0)):
        raise ValueError(f"C_bn0 must be a finite (3, 3) matrix, got shape {C_bn0.shape}")
    if not (np.allclose(C_bn0 @ C_bn0.T, np.eye(3), atol=1e-6) and np.linalg.det(C_bn0) > 0):
        raise ValueError("C_bn0 is not a rotation matrix")
    check_site(lat, lon, h)
    if not (np.isfinite(fit_rate_hz) and fit_rate_hz > 0):
        raise ValueError(f"fit_rate_hz must be positive, got {fit_rate_hz}")
    # Re-linearise. A start whose heading is off by degrees, or a gyro whose north bias
    # tilts the mechanisation by tens of arcminutes within the record (a tactical grade's
    # 10 deg/h), puts the record outside the small-angle, cubic model. Identify again from
    # the corrected start, with the increments compensated for the identified north gyro
    # bias (eps_n = A phi0 - u; the east one is unobservable, the up one rests on the
    # t^3 term): the mechanisation then stays inside the model.
    W, sl, cl = earth.OMEGA_IE, np.sin(lat), np.cos(lat)
    A = np.array([[0.0, W * sl, -W * cl], [-W * sl, 0.0, 0.0], [W * cl, 0.0, 0.0]])
    eps_n, work = np.zeros(3), imu
    for _ in range(MAX_PASSES):
        res = _identify(work, lat, lon, h, C_bn0, gravity, fit_rate_hz, grade)
        eps_hat = np.array([0.0, (A @ res.phi0 - res.u)[1], 0.0])
        if (abs(res.phi0[2]) <= HEADING_SIGMA_MAX_RAD
                and abs(eps_hat[1]) * (res.t - res.t0) <= RELINEARISE_TILT_RAD):
            break
        eps_n, C_bn0 = eps_n + eps_hat, res.C_bn0
        work = ImuRecord(imu.t, imu.dtheta - np.outer(imu.dt, C_bn0.T @ eps_n), imu.dv)
    return res


def _identify(imu, lat, lon, h, C_bn0, gravity, fit_rate_hz, grade):
    """One identification from the start attitude ``C_bn0`` (see :func:`align`)."""
    tau, V_n, C_bn_mech = static_velocity(imu, lat, lon, h, C_bn0, gravity)
    step = max(1, int(round(1.0 / (fit_rate_hz * np.median(np.diff(tau))))))
    idx = np.arange(step, len(tau), step)
    if len(idx) < 10:
        raise InputError(f"record too short for identification: {len(idx)} fit samples "
                         f"at {fit_rate_hz:g} Hz, at least 10 needed")
    T = tau[idx[-1]]
    s = tau[idx] / T
    # Regress on normalised time: the columns t, t^2, t^3 differ by 1e5 over minutes.
    H = np.column_stack([s, s**2, s**3])
    y = V_n[idx, :2]
    b, _, lam = recursive_least_squares(H, y)
    D = np.diag([1.0 / T, 1.0 / T**2, 1.0 / T**3])
    coef = b @ D
    g = float(np.linalg.norm(earth.gravity_n(lat, lon, h, gravity)))
    A = D @ np.linalg.solve(H.T @ H, H.T)
    q_gyro, _, q_accel, s2_accel = increment_noise(imu)
    arw = np.sqrt(q_gyro)
    walk, white = np.full(2, q_accel), np.full(2, s2_accel)
    # The velocity integrates the tilt the ARW walks and, with a grade, the accelerometer
    # bias's drift (its instability, as a random walk): integrated random walks, which a
    # fit of minutes cannot see at its short lags, but which bend the quadratic term that
    # heading is read from (1 arcmin for a navigation grade's 5 ug in 300 s).
    iwalk = (g * arw) ** 2 + (0.0 if grade is None else grade.accel_instability_rw**2)
    P_coef = np.zeros((6, 6))
    for c in range(2):
        P_coef[3 * c:3 * c + 3, 3 * c:3 * c + 3] = fit_covariance(
            A, tau[idx], walk[c], iwalk, white[c])

    J0, JT = _identification_maps(lat, g, 0.5 * T, tau[-1])
    x0 = J0 @ coef.ravel()
    phi_T = JT @ coef.ravel()
    C0 = orthonormalize(rotvec_to_dcm(x0[:3]) @ C_bn0)
    C_T = orthonormalize(rotvec_to_dcm(phi_T) @ C_bn_mech)
    t_end = float(imu.t[-1])
    # The attitude walks on after the mid-record identification: ARW^2 (T - T/2) per axis.
    cov_noise = JT @ P_coef @ JT.T + np.eye(3) * arw**2 * 0.5 * T
    cov_phi, determinable = cov_noise, True
    if grade is not None:
        sigma_eps, sigma_nabla = grade.bias_sigmas(earth.OMEGA_IE, g)
        cov_phi = cov_noise + limit_covariance(lat, C_T, sigma_eps, sigma_nabla, g)
        determinable = heading_determinable(cov_phi)
        if not determinable:
            cov_phi = without_heading(cov_phi)
    return PiResult(C0, C_T, t_end - float(tau[-1]), t_end,
                    x0[:3], phi_T, x0[3:], J0 @ P_coef @ J0.T, cov_phi,
                    coef.reshape(2, 3), lam, cov_noise, determinable, np.sqrt(walk),
                    np.sqrt(white), arw)
