"""Transfer alignment (sinsalign.transfer) on the synthetic flights of conftest.py."""

import json

import numpy as np
import pytest
from scipy.stats import chi2

from conftest import (H0, LAT0, LEVER, LIGHT_FLEX, MASTER_IS_TRUTH, MU, NAVIGATION, TACTICAL,
                      WEAVE, align, gm2_flexure, make_run, master_flight, priors, slave_truth)
from sinsalign import earth
from sinsalign.errors import InputError
from sinsalign.io import ImuRecord
from sinsalign.rotations import apply_misalignment, dcm_to_euler, euler_to_dcm, rotvec_to_dcm
from sinsalign.strapdown import NavSolution, increments_from_trajectory
from sinsalign.transfer import (SCALE_STATE_NAMES, SCHEMES, FlexureModel, TransferPriors,
                                parse_scheme, transfer_align)
from sinsalign.transfer.acceleration import lever_arm_rate_noise
from sinsalign.transfer.attitude import euler_jacobian
from sinsalign.transfer.noise import mean_gm2_rate_var
from sinsalign.transfer.position_velocity import displacement_jacobians
from sinsalign.transfer.reference import sample_rates, slave_reference
from sinsalign.transfer.states import MU as MU_STATES
from sinsalign.transfer.windows import SegmentData
from sinsalign.units import ARCMIN


# --- measurement models ----------------------------------------------------------------

def test_scheme_names_parse_and_unknown_is_rejected():
    assert SCHEMES == ("position", "velocity", "angular-rate", "acceleration",
                                "attitude", "attitude-matrix", "velocity+attitude",
                                "velocity+angular-rate", "velocity+attitude-matrix")
    assert parse_scheme("velocity+attitude-matrix") == ("velocity", "attitude-matrix")
    with pytest.raises(ValueError, match=r"unknown matching scheme 'attitude\+velocity'") as e:
        parse_scheme("attitude+velocity")
    assert "\n" not in str(e.value)


def test_euler_jacobian_matches_finite_differences():
    rng = np.random.default_rng(1)
    for pitch, roll, yaw in np.radians([[10, -30, 100], [-60, 170, -20], [0, 0, 0]]):
        C = euler_to_dcm(pitch, roll, yaw)
        e = rng.normal(0.0, 1e-6, 3)
        d = np.array(dcm_to_euler(apply_misalignment(C, e))) - np.array([pitch, roll, yaw])
        np.testing.assert_allclose(d, -euler_jacobian(C) @ e, rtol=0, atol=1e-11)
    # conventions (docs/conventions.md): an estimated yaw larger by d gives phi_U = -d.
    assert euler_jacobian(np.eye(3))[2] @ np.array([0, 0, -1.0]) == -1.0


def test_sample_rates_exact_for_cubic_rate():
    t = np.linspace(0.0, 1.0, 11)
    rate = lambda x: 1.0 + 2.0 * x - 3.0 * x**2 + 0.7 * x**3
    angle = lambda x: x + x**2 - x**3 + 0.175 * x**4
    dtheta = np.repeat((angle(t[1:]) - angle(t[:-1]))[:, None], 3, axis=1)
    np.testing.assert_allclose(sample_rates(dtheta, np.diff(t))[:, 0], rate(t), atol=1e-13)


def test_lever_arm_reference_reproduces_the_slave_truth():
    """p_s = p_m + C_mn r and v_s = v_m + C_mn (omega_em^m x r), omega from the master gyros."""
    master, w_nm = master_flight(10.0, **WEAVE)
    slave = slave_truth(master, w_nm, np.zeros((len(master), 3)))
    t, dtheta, _ = increments_from_trajectory(master)
    lat, lon, h, v, C_mn = slave_reference(master, sample_rates(dtheta, np.diff(master.t)), LEVER)
    R_M, R_N = earth.radii(LAT0)
    assert np.max(np.abs(lat - slave.lat)) * R_M < 1e-4                   # m
    assert np.max(np.abs(lon - slave.lon)) * R_N * np.cos(LAT0) < 1e-4
    assert np.max(np.abs(h - slave.h)) < 1e-4
    # m/s, of 5.5 m/s: the rate's fourth-order stencil inside, one-sided ones at the ends.
    assert np.max(np.abs(v - slave.v_n)[2:-2]) < 2e-6
    assert np.max(np.abs(v - slave.v_n)) < 3e-5
    assert np.max(np.abs(slave.v_n - master.v_n)) > 5.0
    C_sn_rigid = C_mn @ rotvec_to_dcm(MU)
    np.testing.assert_allclose(C_sn_rigid, slave.C_bn, rtol=0, atol=1e-9)


# --- inputs ----------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, message", [
    (dict(filter_period_s=0.005), "within"),
    (dict(filter_period_s=2.5), "within"),
    (dict(measurement="median"), "measurement must be one of"),
    (dict(model="full"), "unknown state model"),
    (dict(model="flexure"), "needs a FlexureModel"),
    (dict(model="nav"), "needs the mounting misalignment"),
    (dict(scheme="attitude+velocity"), "unknown matching scheme"),
    (dict(sensor_errors="scale"), "sensor_errors must be one of"),
])
def test_bad_options_are_rejected(weave_run, kwargs, message):
    scheme = kwargs.pop("scheme", "velocity+attitude")
    with pytest.raises(ValueError, match=message) as e:
        align(weave_run, scheme, **kwargs)
    assert "\n" not in str(e.value)


def test_filter_period_shorter_than_imu_interval_is_rejected():
    slave, master, nav, truth = make_run(0, duration_s=2.0)
    t = slave.t[1::2]
    coarse = ImuRecord(t, slave.dtheta.reshape(-1, 2, 3).sum(1), slave.dv.reshape(-1, 2, 3).sum(1))
    coarse_m = ImuRecord(t, master.dtheta.reshape(-1, 2, 3).sum(1),
                         master.dv.reshape(-1, 2, 3).sum(1))
    with pytest.raises(ValueError, match="shorter than the IMU interval 0.02 s"):
        transfer_align(coarse, coarse_m, nav, LEVER, "velocity", priors(), filter_period_s=0.01)


def test_mismatched_imu_stamps_and_short_master_nav_are_input_errors(weave_run):
    slave, master, nav, _ = weave_run
    shifted = ImuRecord(master.t + 0.003, master.dtheta, master.dv)
    with pytest.raises(InputError, match="time stamps differ"):
        transfer_align(slave, shifted, nav, LEVER, "velocity", priors())
    short = NavSolution(nav.t[:500], nav.lat[:500], nav.lon[:500], nav.h[:500],
                        nav.v_n[:500], nav.C_bn[:500])
    with pytest.raises(InputError, match="master navigation covers"):
        transfer_align(slave, master, short, LEVER, "velocity", priors())


# --- accuracy --------------------------------------------------------------------------

def test_error_free_sensors_reach_the_algorithm_floor():
    res = align(make_run(0, slave_errors="none", **WEAVE))
    assert np.max(np.abs(res.mu_error[-1])) < 0.03 * ARCMIN
    assert np.max(np.abs(res.phi_error[-1])) < 0.03 * ARCMIN


def test_velocity_attitude_rigid_wing_within_half_arcmin_after_20s(weave_run):
    res = align(weave_run, filter_period_s=0.1)
    assert res.t[-1] == pytest.approx(20.0)
    err = res.mu_error[-1]
    assert np.all(np.abs(err) < 0.5 * ARCMIN), err / ARCMIN
    assert np.all(np.abs(res.phi_error[-1]) < 0.5 * ARCMIN)
    s = res.summary()
    assert all(s["converged"][f"mu_{a}"] for a in "xyz")
    assert np.all(np.array(s["t_1arcmin_s"]) < 5.0)


@pytest.mark.parametrize("model", ["flexure", "mu"])
def test_light_flexure_within_3_arcmin(model):
    """sigma 2.5 arcmin, tau 0.5 s: as states, or as correlated measurement noise."""
    res = align(make_run(4, flexure=LIGHT_FLEX, **WEAVE), model=model, flexure=LIGHT_FLEX)
    err = res.mu_error[-1]
    assert np.all(np.abs(err) < 3.0 * ARCMIN), err / ARCMIN
    assert ("theta_flex_arcmin" in res.summary()) == (model == "flexure")


def _inside_3_sigma(results):
    """Fraction of the final mu errors (every axis of every run) inside 3 sigma."""
    ratio = np.array([np.abs(r.mu_error[-1]) / r.sigma_mu[-1] for r in results])
    return np.mean(ratio < 3.0)


def _nees_in_chi2_band(results):
    """Mean NEES per axis of the final mu (full 3 x 3 covariance) and its chi-square 95 % band.

    An honest filter's ``e^T P^-1 e`` summed over k runs is chi-square with 3k degrees of
    freedom; the band is that of its mean per degree of freedom.
    """
    nees = [r.mu_error[-1] @ np.linalg.solve(r.P[MU_STATES, MU_STATES], r.mu_error[-1])
            for r in results]
    dof = 3 * len(results)
    lo, hi = chi2.ppf([0.025, 0.975], dof) / dof
    return float(np.sum(nees) / dof), (lo, hi)


def _assert_honest(results):
    value, (lo, hi) = _nees_in_chi2_band(results)
    assert lo <= value <= hi, (value, lo, hi)


def test_monte_carlo_rigid_wing_errors_inside_filter_sigma():
    """Told the truth about its references (the master navigation is the truth here), the
    filter's NEES lies in the chi-square 95 % band of 20 runs."""
    results = [align(make_run(seed, **WEAVE), priors=priors(**MASTER_IS_TRUTH))
               for seed in range(20)]
    assert _inside_3_sigma(results) >= 0.95
    _assert_honest(results)


@pytest.fixture(scope="module")
def light_flex_runs():
    return [make_run(100 + seed, flexure=LIGHT_FLEX, **WEAVE) for seed in range(20)]


def test_monte_carlo_flexure_as_noise_inside_filter_sigma(light_flex_runs):
    results = [align(run, model="mu", flexure=LIGHT_FLEX) for run in light_flex_runs]
    assert _inside_3_sigma(results) >= 0.95
    _assert_honest(results)


def test_monte_carlo_flexure_as_states_inside_filter_sigma(light_flex_runs):
    """mu and the final flexure angle: >= 95 % of the errors inside 3 sigma."""
    results = [align(run, model="flexure", flexure=LIGHT_FLEX) for run in light_flex_runs]
    assert _inside_3_sigma(results) >= 0.95
    theta = np.array([np.abs(r.theta_error[-1]) / r.sigma_theta[-1] for r in results])
    assert np.mean(theta < 3.0) >= 0.95


def test_level_flight_without_manoeuvre_yaw_axis_poorly_observable():
    """No rotation: velocity holds the tilt only down to nabla / g, and nothing separates
    phi_U from mu_z; the filter's sigma must say so (and still cover the error: >= 95 % of
    20 runs' errors inside 3 sigma)."""
    results = [align(make_run(seed, roll_amp_deg=0.0)) for seed in range(1, 21)]
    assert _inside_3_sigma(results) >= 0.95
    res = results[0]
    sigma = res.sigma_mu[-1]
    g = float(earth.gravity_somigliana(LAT0, H0))
    limit = np.hypot(TACTICAL.accel_bias_mps2, TACTICAL.accel_instability_mps2) / g
    np.testing.assert_allclose(sigma[:2], limit, rtol=0.05)
    assert sigma[2] > 20.0 * ARCMIN
    assert not res.converged()["mu_z"]
    manoeuvre = align(make_run(1, **WEAVE))
    assert sigma[2] > 100.0 * manoeuvre.sigma_mu[-1, 2]


@pytest.mark.parametrize("scheme", SCHEMES)
def test_every_scheme_runs_and_observes_mu(weave_run, scheme):
    res = align(weave_run, scheme)
    assert np.min(res.sigma_mu[-1]) < 0.2 * 60.0 * ARCMIN     # at least one axis is observed
    assert np.isfinite(res.nis).all()


@pytest.fixture(scope="module")
def weave_runs():
    return [make_run(seed, **WEAVE) for seed in range(20)]


COVERAGE_CASES = ([dict(scheme=s) for s in SCHEMES]
                  + [dict(scheme=s, model="nav") for s in ("position", "velocity")]
                  + [dict(filter_period_s=p, measurement=m) for p in (0.05, 0.5, 2.0)
                     for m in ("average", "sample")])


@pytest.mark.slow
@pytest.mark.parametrize("options", COVERAGE_CASES,
                         ids=["-".join(map(str, c.values())) for c in COVERAGE_CASES])
def test_sigma_covers_the_error_over_seeds(weave_runs, options):
    """Every scheme, the nav model, every filter period and measurement forming: >= 95 % of
    the final mu errors of 20 runs inside 3 sigma."""
    assert _inside_3_sigma([align(run, **options) for run in weave_runs]) >= 0.95


@pytest.mark.parametrize("scheme", ["position", "velocity"])
def test_nav_model_reads_mu_off_the_aligned_slave(weave_run, scheme):
    nav_res = align(weave_run, scheme, model="nav")
    mu_res = align(weave_run, scheme, model="mu")
    assert len(nav_res.sigma0) == 14
    # The mu model ties the attitude at every epoch to one constant mu, so it knows at
    # least as much; the nav model reads mu off the current attitude (with its drift).
    nav_sigma, mu_sigma = nav_res.sigma_mu[-1], mu_res.sigma_mu[-1]
    assert np.all(mu_sigma <= 1.02 * nav_sigma)
    assert np.all(nav_sigma < 1.5 * mu_sigma)


@pytest.mark.parametrize("measurement", ["average", "sample"])
@pytest.mark.parametrize("period", [0.05, 0.5, 2.0])
def test_filter_period_and_measurement_forming(weave_run, period, measurement):
    res = align(weave_run, "velocity+attitude", filter_period_s=period, measurement=measurement)
    assert res.filter_period_s == pytest.approx(period)
    assert np.diff(res.t) == pytest.approx(period)


def test_summary_has_the_design_keys_and_is_json(weave_run):
    s = align(weave_run, model="flexure", flexure=LIGHT_FLEX).summary()
    for key in ("mu_arcmin", "sigma_mu_arcmin", "phi_arcmin", "theta_flex_arcmin",
                "mu_error_arcmin", "t_1mrad_s", "t_1arcmin_s", "converged"):
        assert key in s
    assert len(s["mu_arcmin"]) == 3
    np.testing.assert_allclose(s["mu_arcmin"], MU / ARCMIN, atol=3.0)
    json.dumps(s)


# --- flexure displacement of the slave --------------------------------------------------

def test_flexure_displacement_jacobians_reproduce_the_displaced_slave_truth():
    """The slave at p_m + C_mn (r + d), d = k (theta x r), moving at
    v_m + C_mn (omega x (r + d) + d_dot): the rigid reference misses exactly
    ``G_pos theta`` and ``G theta + G_dot theta_dot`` (sign and size)."""
    flex = FlexureModel(np.full(3, 10.0 * ARCMIN), np.full(3, 0.5))
    master, w_nm = master_flight(10.0, **WEAVE)
    theta, theta_dot = gm2_flexure(master.t, flex, np.random.default_rng(7))
    slave = slave_truth(master, w_nm, theta, theta_dot, flex.span_factor)
    _, dtheta, _ = increments_from_trajectory(master)
    omega = sample_rates(dtheta, np.diff(master.t))
    lat, lon, h, v, C_mn = slave_reference(master, omega, LEVER)
    G_pos, G, G_dot = displacement_jacobians(C_mn, omega, LEVER, flex.span_factor)
    dv = np.einsum("kij,kj->ki", G, theta) + np.einsum("kij,kj->ki", G_dot, theta_dot)
    assert np.sqrt(np.mean(dv**2)) > 0.03                                  # m/s
    # rigid reference: 3e-5 m/s (rate stencils), second order in theta: 1e-5 m/s
    assert np.max(np.abs(slave.v_n - v - dv)) < 5e-5
    R_M, R_N = earth.radii(LAT0)
    d_ne = np.column_stack([(slave.lon - lon) * R_N * np.cos(LAT0), (slave.lat - lat) * R_M])
    d_pos = np.einsum("kij,kj->ki", G_pos, theta)
    assert np.sqrt(np.mean(d_pos[:, :2] ** 2)) > 5e-3                    # m
    assert np.max(np.abs(d_ne - d_pos[:, :2])) < 1e-4
    assert np.max(np.abs(slave.h - h - d_pos[:, 2])) < 1e-4


def test_mean_gm2_rate_var_limits():
    """One sample: (beta sigma)^2; a long window of fine samples: the continuous
    ``2 (sigma^2 - R_theta(T)) / T^2``, R_theta(T) = sigma^2 exp(-beta T)(1 + beta T)."""
    sigma, beta = np.array([1.0, 2.0, 3.0]) * 1e-3, np.array([4.0, 1.0, 0.2])
    one = mean_gm2_rate_var(sigma, beta, np.array([1]), np.array([0.01]))
    np.testing.assert_allclose(one[0], (beta * sigma) ** 2, rtol=1e-12)
    n, dt = np.array([2000]), np.array([5e-4])
    T = n[0] * dt[0]
    cont = 2.0 * sigma**2 * (1.0 - np.exp(-beta * T) * (1.0 + beta * T)) / T**2
    got = mean_gm2_rate_var(sigma, beta, n, dt)[0]
    np.testing.assert_allclose(got, cont, rtol=2e-3)


def test_span_factor_is_validated():
    with pytest.raises(ValueError, match="span_factor"):
        FlexureModel(np.full(3, ARCMIN), np.full(3, 0.5), span_factor=-0.1)


@pytest.fixture(scope="module")
def displaced_runs():
    return [make_run(300 + seed, flexure=LIGHT_FLEX, **WEAVE) for seed in range(20)]


def _nis_per_row(results, rows=6):
    return np.mean([np.mean(r.nis[50:]) for r in results]) / rows


def test_displacement_left_out_makes_tight_velocity_matching_over_confident(displaced_runs):
    """Light flexure (2.5', 0.5 s) moves the slave by ~0.01 m/s; with a master good to
    0.002 m/s, a filter without the displacement (span_factor 0) sees NIS ~8 per row."""
    tight = priors(sigma_v_master=0.002)
    rigid = FlexureModel(LIGHT_FLEX.sigma_rad, LIGHT_FLEX.tau_s, span_factor=0.0)
    results = [align(run, model="mu", flexure=rigid, priors=tight) for run in displaced_runs]
    assert _nis_per_row(results) > 4.0


@pytest.mark.parametrize("model", ["mu", "flexure"])
def test_displacement_in_the_model_keeps_tight_velocity_matching_honest(displaced_runs, model):
    """With the displacement (R for "mu", H on theta / theta_dot for "flexure") the NIS
    per row stays at or below 1 (R holds the 0.002 m/s master error the truth does not
    have), >= 95 % of mu errors lie inside 3 sigma and the NEES is in its chi-square band;
    the flexure states then observe the roll-axis mu through the displacement rate."""
    results = [align(run, model=model, flexure=LIGHT_FLEX, priors=priors(sigma_v_master=0.002))
               for run in displaced_runs]
    assert _nis_per_row(results) <= 1.0
    assert _inside_3_sigma(results) >= 0.95
    _assert_honest(results)
    if model == "flexure":
        assert np.mean([r.sigma_mu[-1, 1] for r in results]) < 0.3 * ARCMIN


# --- slave scale-factor / non-orthogonality errors ----------------------------------------

def test_lever_arm_rate_noise_matches_monte_carlo():
    """R of (omega_end - omega_start) x r / T from master gyro white noise, through the stencil."""
    rng = np.random.default_rng(2)
    n, dt, arw, r = 4000, 0.01, 1e-3, np.array([5.0, -1.0, 0.5])
    seg = SegmentData(*([None] * 10), None, None, None, None, np.full(n, dt), None, r)
    for lag in (1, 2, 3, 10):
        w1 = np.arange(lag + 4, n - 4, lag)
        w0 = w1 - lag
        samples = []
        for _ in range(100):
            omega = sample_rates(rng.normal(0.0, arw * np.sqrt(dt), (n, 3)), np.full(n, dt))
            samples.append(np.cross(omega[w1] - omega[w0], r) / (lag * dt))
        cov = np.cov(np.concatenate(samples).T)
        model = lever_arm_rate_noise(seg, w0[:1], w1[:1], arw)[0]
        np.testing.assert_allclose(cov, model, rtol=0, atol=0.05 * np.max(model))


def test_scale_states_estimate_the_slave_scale_factors():
    """Noise-free slaves with only S + M errors (20 draws): >= 95 % of the K elements and of
    the mu errors inside 3 sigma; the roll-axis gyro (1.1 rad/s wing rock) and the x
    accelerometer (g sin(roll)) observed to better than a fifth of their priors."""
    ratios, results = [], []
    for seed in range(20):
        drawn = TACTICAL.draw(np.random.default_rng(seed))      # make_run's draw (no flexure)
        res = align(make_run(seed, slave_errors="scale", **WEAVE), priors=priors(scale_errors=True))
        for K, K_hat, sigma in ((drawn.gyro_matrix, res.gyro_matrix[-1], res.sigma_gyro_matrix[-1]),
                                (drawn.accel_matrix, res.accel_matrix[-1],
                                 res.sigma_accel_matrix[-1])):
            ratios.append(np.abs(K_hat - K) / sigma)
        assert res.sigma_gyro_matrix[-1, 1, 1] < 0.2 * TACTICAL.gyro_scale_ppm * 1e-6
        assert res.sigma_accel_matrix[-1, 0, 0] < 0.2 * TACTICAL.accel_scale_ppm * 1e-6
        results.append(res)
    assert np.mean(np.array(ratios) < 3.0) >= 0.95
    assert _inside_3_sigma(results) >= 0.95
    assert res.sensor_errors == "bias+scale" and len(res.sigma0) == 17 + 18
    assert res.state_names[17:] == SCALE_STATE_NAMES
    s = res.summary()
    assert len(s["gyro_scale_ppm"]) == 3 and len(s["accel_misalign_arcsec"]) == 6
    json.dumps(s)


def test_auto_sensor_errors_follow_the_priors(weave_run):
    assert align(weave_run).sensor_errors == "bias"                      # zero scale priors
    assert len(align(weave_run, model="nav", scheme="velocity").sigma0) == 14
    graded = TransferPriors.from_grade(TACTICAL, NAVIGATION)
    assert graded.sigma_gyro_scale == pytest.approx(100e-6)
    assert graded.sigma_accel_misalign == pytest.approx(20.0 * ARCMIN / 60.0)
    res = align(weave_run, model="flexure", flexure=LIGHT_FLEX, priors=priors(scale_errors=True))
    assert res.sensor_errors == "bias+scale" and len(res.sigma0) == 23 + 18


def test_full_tactical_error_set_inside_sigma():
    """Bias, 100 ppm / 20 arcsec gyros, 300 ppm / 20 arcsec accelerometers, instability.

    With the scale states the final mu errors sit inside 3 sigma, their NEES in its
    chi-square band, at under 0.3 arcmin rms per axis -- a floor set by the common rotation
    of both triads' non-orthogonality, which no measurement separates from mu. Bias states
    alone are over-confident: fewer than 80 % of the errors inside 3 sigma.
    """
    runs = [make_run(seed, slave_errors="all", **WEAVE) for seed in range(20)]
    full = [align(run, priors=priors(scale_errors=True, **MASTER_IS_TRUTH)) for run in runs]
    assert _inside_3_sigma(full) >= 0.95
    _assert_honest(full)
    rms_error = np.sqrt(np.mean([r.mu_error[-1] ** 2 for r in full], axis=0))
    assert np.all(rms_error < 0.3 * ARCMIN), rms_error / ARCMIN
    bias_only = _inside_3_sigma([align(run, priors=priors(scale_errors=True, **MASTER_IS_TRUTH),
                                       sensor_errors="bias") for run in runs])
    assert bias_only < 0.8
