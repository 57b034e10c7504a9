"""Transfer alignment (sinsalign.transfer) on the synthetic flights of conftest.py."""

import json

import numpy as np
import pytest

from conftest import (H0, LAT0, LEVER, LIGHT_FLEX, MASTER_IS_TRUTH, MU, TACTICAL, WEAVE, align,
                      assert_honest, inside_3_sigma, make_run, master_flight, priors, slave_truth)
from sinsalign import earth
from sinsalign.errors import InputError
from sinsalign.io import ImuRecord
from sinsalign.rotations import apply_misalignment, dcm_to_euler, euler_to_dcm, rotvec_to_dcm
from sinsalign.strapdown import NavSolution, increments_from_trajectory
from sinsalign.transfer import SCHEMES, parse_scheme, transfer_align
from sinsalign.transfer.attitude import euler_jacobian
from sinsalign.transfer.reference import sample_rates, slave_reference
from sinsalign.units import ARCMIN


# --- measurement models ----------------------------------------------------------------

def test_scheme_names_parse_and_unknown_is_rejected():
    assert SCHEMES == ("position", "velocity", "angular-rate", "acceleration", "attitude",
                       "attitude-matrix", "velocity+attitude", "velocity+angular-rate",
                       "velocity+attitude-matrix")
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


def test_monte_carlo_rigid_wing_errors_inside_filter_sigma():
    """Told the truth about its references (the master navigation is the truth here), the
    filter's NEES lies in the chi-square 95 % band of 20 runs."""
    results = [align(make_run(seed, **WEAVE), priors=priors(**MASTER_IS_TRUTH))
               for seed in range(20)]
    assert inside_3_sigma(results) >= 0.95
    assert_honest(results)


@pytest.fixture(scope="module")
def light_flex_runs():
    return [make_run(100 + seed, flexure=LIGHT_FLEX, **WEAVE) for seed in range(20)]


def test_monte_carlo_flexure_as_noise_inside_filter_sigma(light_flex_runs):
    results = [align(run, model="mu", flexure=LIGHT_FLEX) for run in light_flex_runs]
    assert inside_3_sigma(results) >= 0.95
    assert_honest(results)


def test_monte_carlo_flexure_as_states_inside_filter_sigma(light_flex_runs):
    """mu and the final flexure angle: >= 95 % of the errors inside 3 sigma."""
    results = [align(run, model="flexure", flexure=LIGHT_FLEX) for run in light_flex_runs]
    assert inside_3_sigma(results) >= 0.95
    theta = np.array([np.abs(r.theta_error[-1]) / r.sigma_theta[-1] for r in results])
    assert np.mean(theta < 3.0) >= 0.95


def test_level_flight_without_manoeuvre_yaw_axis_poorly_observable():
    """No rotation: velocity holds the tilt only down to nabla / g, and nothing separates
    phi_U from mu_z; the filter's sigma must say so (and still cover the error: >= 95 % of
    20 runs' errors inside 3 sigma)."""
    results = [align(make_run(seed, roll_amp_deg=0.0)) for seed in range(1, 21)]
    assert inside_3_sigma(results) >= 0.95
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
    assert inside_3_sigma([align(run, **options) for run in weave_runs]) >= 0.95


@pytest.mark.parametrize("scheme", ["position", "velocity"])
def test_nav_model_reads_mu_off_the_aligned_slave(weave_run, scheme):
    nav_res = align(weave_run, scheme, model="nav")
    mu_res = align(weave_run, scheme, model="mu")
    # 14 + the master's attitude (3, the lever arm) and position (2) or velocity (3) errors
    assert len(nav_res.sigma0) == 14 + 3 + {"position": 2, "velocity": 3}[scheme]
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


def test_summary_duration_is_the_record_length():
    """A 24.0 s record at 100 Hz: its first interval starts 10 ms before the first stamp,
    so the summary's duration is 24.0 s, not the span of the filter epochs (23.9 s)."""
    slave, master, nav, truth = make_run(0, duration_s=24.0)
    res = align((slave, master, nav, truth), filter_period_s=0.1)
    assert res.t0 == pytest.approx(slave.t0)
    assert res.summary()["duration_s"] == pytest.approx(24.0, abs=1e-9)
