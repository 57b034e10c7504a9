"""Synthetic flights for the transfer-alignment tests: master truth, slave truth, IMU records.

The master truth is built by hand: 200 m/s level flight at 10 km, optional
wing rock (roll 20 deg sin(2 pi 0.5 t)) and heading weave (yaw 10 deg
sin(2 pi 0.1 t), the velocity turning with it). The slave truth follows from the
conventions (docs/conventions.md): position ``p_m + C_mn r`` (exact, through ECEF),
velocity ``v_m + C_mn (omega_em^m x r)``, attitude ``C_mn exp([(mu + theta) x])`` with
r = [5, 0, 0] m, mu = [10, 20, 30] arcmin and optionally a second-order
Gauss-Markov flexure theta, which also displaces the slave by
``d = k (theta x r)`` (k the model's span factor, the testbed's 0.75): position
``p_m + C_mn (r + d)``, velocity ``v_m + C_mn (omega_em^m x (r + d) + d_dot)``.
Error-free increments come from ``increments_from_trajectory``; the slave is
corrupted with a tactical IMU's biases (10 deg/h, 1000 ug) and random processes (or
its full error set, scale factors and non-orthogonality included), the master with a
navigation IMU; the master navigation is the truth, or (``master_error``) the truth with
first-order Gauss-Markov attitude, velocity and horizontal position errors
(:func:`gm1_master_nav`).
"""

import numpy as np
import pytest
from scipy.stats import chi2

from scipy.signal import lfilter

from sinsalign import earth, kalman, sensors
from sinsalign.io import ImuRecord
from sinsalign.rotations import apply_misalignment, euler_to_dcm, rotvec_to_dcm
from sinsalign.strapdown import NavSolution, increments_from_trajectory
from sinsalign.transfer import FlexureModel, TransferPriors, TransferTruth, transfer_align
from sinsalign.transfer.states import MU as MU_STATE
from sinsalign.units import ARCMIN

LAT0, LON0, H0 = np.radians(34.0), np.radians(108.0), 10000.0
MU = np.array([10.0, 20.0, 30.0]) * ARCMIN
LEVER = np.array([5.0, 0.0, 0.0])
RATE_HZ = 100.0
TACTICAL, NAVIGATION = sensors.GRADES["tactical"], sensors.GRADES["navigation"]
WEAVE = dict(yaw_amp_deg=10.0)            # wing rock + heading weave
LIGHT_FLEX = FlexureModel(np.full(3, 2.5 * ARCMIN), np.full(3, 0.5))


def master_flight(duration_s, roll_amp_deg=20.0, roll_hz=0.5, yaw_amp_deg=0.0, yaw_hz=0.1,
                  speed=200.0):
    """Master truth and its body rate omega_nm^m (analytic)."""
    t = np.arange(int(round(duration_s * RATE_HZ)) + 1) / RATE_HZ
    wr, wy = 2 * np.pi * roll_hz, 2 * np.pi * yaw_hz
    ar, ay = np.radians(roll_amp_deg), np.radians(yaw_amp_deg)
    roll, roll_dot = ar * np.sin(wr * t), ar * wr * np.cos(wr * t)
    yaw, yaw_dot = ay * np.sin(wy * t), ay * wy * np.cos(wy * t)
    zero = np.zeros_like(t)
    C = euler_to_dcm(zero, roll, yaw)
    v = np.column_stack([-speed * np.sin(yaw), speed * np.cos(yaw), zero])
    R_M, R_N = earth.radii(LAT0)
    cum = lambda q: np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1]) * np.diff(t))])
    lat = LAT0 + cum(v[:, 1]) / (R_M + H0)
    lon = LON0 + cum(v[:, 0]) / ((R_N + H0) * np.cos(LAT0))
    # omega_nb^n = Rz e_x pitch' + Rz e_y roll' + e_z yaw' (pitch = 0), then to body axes.
    w_n = np.column_stack([-np.sin(yaw) * roll_dot, np.cos(yaw) * roll_dot, yaw_dot])
    return NavSolution(t, lat, lon, np.full_like(t, H0), v, C), np.einsum("kji,kj->ki", C, w_n)


def gm2_flexure(t, model, rng):
    """theta'' + 2 beta theta' + beta^2 theta = w per axis, exact steps, started stationary.

    Returns theta and theta_dot, shape (k, 3) each.
    """
    out = np.zeros((len(t), 3, 2))
    for i, (sigma, beta) in enumerate(zip(model.sigma_rad, model.beta)):
        F = np.array([[0.0, 1.0], [-beta**2, -2.0 * beta]])
        Phi, Q = kalman.van_loan(F, np.diag([0.0, 4.0 * beta**3 * sigma**2]), t[1] - t[0])
        L = np.linalg.cholesky(Q)
        x = rng.normal(0.0, [sigma, beta * sigma])
        w = rng.standard_normal((len(t), 2)) @ L.T
        for k in range(len(t)):
            out[k, i] = x
            x = Phi @ x + w[k]
    return out[..., 0], out[..., 1]


def slave_truth(master, w_nm_b, theta, theta_dot=None, span_factor=0.0):
    """Slave trajectory: lever arm (master body) plus the displacement
    ``d = k (theta x r)``, C_sm = exp([(mu + theta) x])."""
    theta_dot = np.zeros_like(theta) if theta_dot is None else theta_dot
    rho = LEVER + span_factor * np.cross(theta, LEVER)
    C_ne_m = earth.C_ne(master.lat, master.lon)
    r_e = (earth.geodetic_to_ecef(master.lat, master.lon, master.h)
           + np.einsum("kij,kj->ki", C_ne_m @ master.C_bn, rho))
    lat, lon, h = earth.ecef_to_geodetic(r_e)
    C_nm = np.swapaxes(master.C_bn, -1, -2)
    w_em = w_nm_b + np.einsum("kij,kj->ki", C_nm,
                              earth.omega_en_n(master.lat, master.h, master.v_n))
    rho_dot = np.cross(w_em, rho) + span_factor * np.cross(theta_dot, LEVER)
    v_e = np.einsum("kij,kj->ki", C_ne_m,
                    master.v_n + np.einsum("kij,kj->ki", master.C_bn, rho_dot))
    C_en_s = np.swapaxes(earth.C_ne(lat, lon), -1, -2)
    C_sn = C_en_s @ C_ne_m @ master.C_bn @ rotvec_to_dcm(MU + theta)
    return NavSolution(master.t, lat, lon, h, np.einsum("kij,kj->ki", C_en_s, v_e), C_sn)


def gm1(t, sigma, tau_s, rng, k):
    """k first-order Gauss-Markov series of std sigma (k,), correlation time tau_s, exact
    steps, started stationary; shape (len(t), k)."""
    a = np.exp(-(t[1] - t[0]) / tau_s)
    w = rng.standard_normal((len(t), k))
    w[1:] *= np.sqrt(1.0 - a**2)
    return lfilter([1.0], [1.0, -a], w, axis=0) * sigma


def gm1_master_nav(master, dv_m, master_error, rng):
    """The master navigation with Gauss-Markov errors and the attitude error psi (k, 3).

    ``master_error = (sigma_att_rad, sigma_v_mps, sigma_pos_m, tau_s[, tilt])``:
    ``C_mn_hat = exp(-[psi x]) C_mn``; ``v + dv`` with dv a Gauss-Markov part (an aided
    master's) plus, with ``tilt`` (a free-inertial INS's), its tilt's
    ``integral of [f x] psi`` (f the specific force of the error-free master increments
    ``dv_m``); position moved by ``dr`` [E, N] metres.
    """
    sigma_att, sigma_v, sigma_pos, tau = master_error[:4]
    tilt = len(master_error) > 4 and master_error[4]
    psi = gm1(master.t, np.full(3, sigma_att), tau, rng, 3)
    f_n = np.einsum("kij,kj->ki", 0.5 * (master.C_bn[:-1] + master.C_bn[1:]), dv_m)
    tilt_dv = np.vstack([np.zeros(3), np.cumsum(np.cross(f_n, psi[:-1]), axis=0)])
    dv = tilt * tilt_dv + gm1(master.t, np.full(3, sigma_v), tau, rng, 3)
    dr = gm1(master.t, np.full(2, sigma_pos), tau, rng, 2)
    R_M, R_N = earth.radii(master.lat)
    nav = NavSolution(master.t, master.lat + dr[:, 1] / (R_M + master.h),
                      master.lon + dr[:, 0] / ((R_N + master.h) * np.cos(master.lat)),
                      master.h, master.v_n + dv, apply_misalignment(master.C_bn, psi))
    return nav, psi


def make_run(seed, duration_s=20.0, flexure=None, slave_errors="bias", master_error=None,
             **flight):
    """Slave IMU, master IMU, master navigation and truth of one synthetic flight.

    slave_errors: "bias" (constant biases + random processes of the tactical
    grade), "none" (error-free), "all" (also scale factors and misalignments) or
    "scale" (only the drawn scale factors and misalignments, no noise).
    master_error: None (the master navigation is the truth) or the
    ``(sigma_att_rad, sigma_v_mps, sigma_pos_m, tau_s)`` of :func:`gm1_master_nav`.
    """
    rng = np.random.default_rng(seed)
    master, w_nm = master_flight(duration_s, **flight)
    theta = theta_dot = np.zeros((len(master), 3))
    if flexure is not None:
        theta, theta_dot = gm2_flexure(master.t, flexure, rng)
    slave = slave_truth(master, w_nm, theta, theta_dot,
                        0.0 if flexure is None else flexure.span_factor)
    t, dth_m, dv_m = increments_from_trajectory(master)
    dv_m_clean = dv_m
    _, dth_s, dv_s = increments_from_trajectory(slave)
    errors = TACTICAL.draw(rng)
    if slave_errors == "bias":
        errors = sensors.ImuErrors.biases_only(errors.gyro_bias, errors.accel_bias)
    if slave_errors == "scale":
        errors = sensors.ImuErrors(gyro_scale=errors.gyro_scale, accel_scale=errors.accel_scale,
                                   gyro_misalign=errors.gyro_misalign,
                                   accel_misalign=errors.accel_misalign)
    if slave_errors != "none":
        dth_s, dv_s = sensors.corrupt(t, dth_s, dv_s, errors, TACTICAL, rng,
                                      noise=slave_errors != "scale", t0=0.0)
    dth_m, dv_m = sensors.corrupt(t, dth_m, dv_m, NAVIGATION.draw(rng), NAVIGATION, rng, t0=0.0)
    psi = None
    if master_error is not None:             # drawn last: the other draws stay the same
        master, psi = gm1_master_nav(master, dv_m_clean, master_error, rng)
    truth = TransferTruth(MU, master.t, theta, slave.C_bn, psi)
    return ImuRecord(t, dth_s, dv_s), ImuRecord(t, dth_m, dv_m), master, truth


#: Master errors far below the slave's (0.01 arcmin, 1 mm/s, white and correlated alike): the
#: master navigation of these flights is the truth, so a filter told these is told the truth
#: about its references.
MASTER_IS_TRUTH = dict(sigma_att_master=0.01 * ARCMIN, sigma_v_master=0.001,
                       sigma_att_master_white=0.01 * ARCMIN, sigma_v_master_white=0.001)
#: Priors telling the filter the slave has no scale-factor / non-orthogonality errors.
NO_SCALE_ERRORS = dict(sigma_gyro_scale=0.0, sigma_gyro_misalign=0.0, sigma_accel_scale=0.0,
                       sigma_accel_misalign=0.0)


def priors(scale_errors=False, **changes):
    """Tactical slave, navigation master; the master is the truth, so small master errors.

    The correlated master error (Gauss-Markov states) is that of :data:`MASTER_IS_TRUTH`; the
    white part in R, 0.1 arcmin and 1 cm/s, also covers the filter's own approximations at
    long filter periods. Without ``scale_errors`` (the ``"bias"`` runs) the scale priors are
    zero, so ``sensor_errors="auto"`` keeps the bias-only state model.
    """
    fields = dict(MASTER_IS_TRUTH, sigma_att_master_white=0.1 * ARCMIN, sigma_v_master_white=0.01)
    if not scale_errors:
        fields.update(NO_SCALE_ERRORS)
    fields.update(changes)
    return TransferPriors.from_grade(TACTICAL, NAVIGATION, sigma_mu0_arcmin=60.0, **fields)


def align(run, scheme="velocity+attitude", **kwargs):
    slave, master, nav, truth = run
    return transfer_align(slave, master, nav, LEVER, scheme, kwargs.pop("priors", priors()),
                          truth=truth, **kwargs)


@pytest.fixture(scope="module")
def weave_run():
    return make_run(3, **WEAVE)


def inside_3_sigma(results):
    """Fraction of the final mu errors (every axis of every run) inside 3 sigma."""
    ratio = np.array([np.abs(r.mu_error[-1]) / r.sigma_mu[-1] for r in results])
    return np.mean(ratio < 3.0)


def nees_in_chi2_band(results):
    """Mean NEES per axis of the final mu (full 3 x 3 covariance) and its chi-square 95 % band.

    An honest filter's ``e^T P^-1 e`` summed over k runs is chi-square with 3k degrees of
    freedom; the band is that of its mean per degree of freedom.
    """
    nees = [r.mu_error[-1] @ np.linalg.solve(r.P[MU_STATE, MU_STATE], r.mu_error[-1])
            for r in results]
    dof = 3 * len(results)
    lo, hi = chi2.ppf([0.025, 0.975], dof) / dof
    return float(np.sum(nees) / dof), (lo, hi)


def assert_honest(results):
    value, (lo, hi) = nees_in_chi2_band(results)
    assert lo <= value <= hi, (value, lo, hi)
