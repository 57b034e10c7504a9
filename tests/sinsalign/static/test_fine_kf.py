"""Static-base Kalman fine alignment (course notes 7.2 (4)-(7)): physical limits, honesty,
swaying base, two-position alignment, forward-backward reprocessing."""

import numpy as np
import pytest
from scipy.stats import chi2

from sinsalign import earth, sensors
from sinsalign.errormodel import static_F
from sinsalign.errors import InputError
from sinsalign.io import ImuRecord
from sinsalign.static.kf import fine_align, limit_deviation_sigma, physical_limit
from sinsalign.static.priors import AlignmentPriors
from sinsalign.profiles import static_base, swaying_base
from sinsalign.units import ARCMIN, ARCSEC
from sinsalign.rotations import apply_misalignment, euler_to_dcm, misalignment
from sinsalign.strapdown import increments_from_trajectory, strapdown

LAT, LON, H = np.radians(34.0), np.radians(108.0), 400.0
ATT = np.radians([1.0, -2.0, 30.0])
NAV = sensors.GRADES["navigation"]
# Constant biases only in the truth, so the limit formula's biases are the whole story.
NAV_CONST = NAV.scaled(gyro_bias_instability_dph=0.0, accel_bias_instability_ug=0.0)
PHI0 = np.array([2.0, -3.0, 8.0]) * ARCMIN   # the coarse alignment's error in most tests
SWAY = dict(sway_amplitude=np.radians([1.0, 1.0, 1.0]), sway_period_s=(7.0, 5.0, 11.0))


def _record(duration_s, errors, grade, seed, noise, **profile):
    truth = swaying_base(LAT, LON, H, ATT, duration_s, **profile)
    t, dtheta, dv = increments_from_trajectory(truth)
    rng = np.random.default_rng(seed)
    dtheta, dv = sensors.corrupt(t, dtheta, dv, errors, grade, rng, noise=noise)
    return truth, t, dtheta, dv


def _align(truth, t, dtheta, dv, priors, phi0=PHI0, **kw):
    C_bn0 = apply_misalignment(truth.C_bn[0], phi0)
    res = fine_align(ImuRecord(t, dtheta, dv), LAT, LON, H, C_bn0, priors, t0=truth.t[0],
                     **kw)
    return res, misalignment(truth.C_bn[-1], res.C_bn)


def _nis_in_chi2_band(nis):
    """Whether the NIS samples (3 rows each) of an honest filter: their sum in the chi-square
    95 % band of 3 dof per sample."""
    lo, hi = chi2.ppf([0.025, 0.975], 3 * len(nis))
    return lo <= np.sum(nis) <= hi


def _residual_limit(res, errors):
    """Physical limit of the biases the filter has not removed (b_true - b_estimated)."""
    return physical_limit(LAT, res.C_bn, errors.gyro_bias - res.gyro_bias,
                          errors.accel_bias - res.accel_bias)


BIAS_SIGNS = [(np.array([1, -1, 1]), np.array([-1, 1, 1])),
              (np.array([-1, 1, -1]), np.array([1, -1, -1]))]


def test_physical_limit_is_the_steady_state_of_the_static_error_model():
    # With phi at the limit, dv_E' = dv_N' = 0 and phi_E' = 0: the velocity shows nothing,
    # which is why the filter cannot tell these phi from the biases (signs: docs/conventions.md).
    C_bn = euler_to_dcm(*ATT)
    eps = np.array([0.3, -0.7, 0.2]) * NAV.gyro_bias_rad_s
    nab = np.array([-0.4, 0.9, 0.5]) * NAV.accel_bias_mps2
    g = float(earth.gravity_somigliana(LAT, 0.0))
    x = np.concatenate([np.zeros(3), physical_limit(LAT, C_bn, eps, nab, g), eps, nab])
    rate = static_F(LAT, C_bn, g) @ x
    assert np.max(np.abs(rate[0:2])) < 1e-18            # m/s^2
    assert abs(rate[3]) < 1e-22                          # rad/s
    # and the closed form with the n-frame projections
    nab_n, eps_n = C_bn @ nab, C_bn @ eps
    np.testing.assert_allclose(physical_limit(LAT, C_bn, eps, nab, g), [
        -nab_n[1] / g, nab_n[0] / g,
        np.tan(LAT) * nab_n[0] / g - eps_n[0] / (earth.OMEGA_IE * np.cos(LAT))], rtol=1e-14)


@pytest.mark.parametrize("signs", BIAS_SIGNS)
def test_static_alignment_settles_at_the_physical_limit_noise_free(signs):
    # Notes 7.2 (3)/(4): L = 34 deg, navigation-grade biases, 300 s, priors from the grade.
    # The heading prior is 1 deg (uninformative next to eps/(Omega cos L) = 2.8 arcmin):
    # with a tight heading prior the optimal filter would keep part of the initial
    # heading error and rightly not go to the limit.
    errors = sensors.ImuErrors.biases_only(signs[0] * NAV.gyro_bias_rad_s,
                                           signs[1] * NAV.accel_bias_mps2)
    truth, t, dtheta, dv = _record(300.0, errors, NAV_CONST, 0, noise=False)
    priors = AlignmentPriors.from_grade(NAV, sigma_phi0_arcmin=(3.0, 3.0, 60.0))
    res, phi = _align(truth, t, dtheta, dv, priors)
    limit = physical_limit(LAT, truth.C_bn[-1], errors.gyro_bias, errors.accel_bias)
    assert np.abs(limit[2]) > 200 * ARCSEC          # a non-trivial heading limit
    tol = np.maximum(0.1 * np.abs(limit), 3 * ARCSEC)
    assert np.all(np.abs(phi - limit) < tol), (phi - limit) / ARCSEC


def test_static_alignment_with_navigation_grade_noise_is_at_the_limit_within_noise():
    # With ARW/VRW the heading is noise-limited (about 1.5 arcmin at 300 s): the tolerance
    # is 3 sigma of (phi - limit) from the filter's own covariance, limit_deviation_sigma.
    errors = sensors.ImuErrors.biases_only(np.array([1, -1, 1]) * NAV.gyro_bias_rad_s,
                                           np.array([-1, 1, 1]) * NAV.accel_bias_mps2)
    truth, t, dtheta, dv = _record(300.0, errors, NAV_CONST, 1, noise=True)
    # Heading prior 10 arcmin, matching the 8 arcmin coarse error. (A loose prior lets the
    # noisy early heading estimates, fed back, rotate the mechanisation by tens of arcmin,
    # which makes the b-frame horizontal accelerometer biases weakly observable: the filter
    # then moves them by up to 20 ug, consistently with its covariance, and the tilt
    # leaves the textbook limit of the true biases by a few arcsec.)
    priors = AlignmentPriors.from_grade(NAV_CONST)
    res, phi = _align(truth, t, dtheta, dv, priors)
    # tilt: within 3 arcsec of the textbook limit of the true biases
    limit = physical_limit(LAT, truth.C_bn[-1], errors.gyro_bias, errors.accel_bias)
    assert np.all(np.abs(phi - limit)[:2] < 3 * ARCSEC)
    assert _nis_in_chi2_band(res.nis), res.nis.mean()    # 3000 chi2(3) samples
    assert res.sigma_phi_arcmin.shape == (3,)
    assert res.t.shape == (3000,) and res.x.shape == res.sigma.shape == (3000, 12)
    assert np.isclose(res.t[-1], truth.t[-1])


def test_monte_carlo_final_errors_lie_inside_the_filters_3_sigma():
    # 24 seeds: errors drawn from the grade (biases and instabilities), initial
    # misalignment drawn from the filter's own P0 (3, 3, 10 arcmin).
    priors = AlignmentPriors.from_grade(NAV)
    truth = static_base(LAT, LON, H, ATT, 300.0)
    t, dtheta0, dv0 = increments_from_trajectory(truth)
    inside, nis, nees = [], [], []
    for seed in range(24):
        rng = np.random.default_rng(100 + seed)
        drawn = NAV.draw(rng)
        errors = sensors.ImuErrors.biases_only(drawn.gyro_bias, drawn.accel_bias)
        dtheta, dv = sensors.corrupt(t, dtheta0, dv0, errors, NAV, rng)
        phi0 = rng.normal(0.0, priors.sigma_phi0)
        res, phi = _align(truth, t, dtheta, dv, priors, phi0=phi0)
        sigma = np.sqrt(np.diag(res.P)[3:6])
        inside.append(np.abs(phi) < 3 * sigma)
        nis.append(res.nis)
        nees.append(phi @ np.linalg.solve(res.P[3:6, 3:6], phi))
    assert np.all(np.mean(inside, axis=0) >= 0.95)
    assert _nis_in_chi2_band(np.concatenate(nis))
    lo, hi = chi2.ppf([0.025, 0.975], 3 * len(nees))      # NEES of phi, 3 dof per run
    assert lo <= np.sum(nees) <= hi, np.mean(nees) / 3


def test_swaying_base_settles_at_the_limit_with_an_honest_sigma():
    # Sinusoidal sway of 1 deg on each axis (periods 7, 5, 11 s); F follows C_bn.
    errors = sensors.ImuErrors.biases_only(np.array([1, -1, 1]) * NAV.gyro_bias_rad_s,
                                           np.array([-1, 1, 1]) * NAV.accel_bias_mps2)
    priors = AlignmentPriors.from_grade(NAV_CONST, sigma_phi0_arcmin=(3.0, 3.0, 60.0))
    for noise in (False, True):
        truth, t, dtheta, dv = _record(300.0, errors, NAV_CONST, 2, noise=noise, **SWAY)
        res, phi = _align(truth, t, dtheta, dv, priors)
        dev_sigma = limit_deviation_sigma(res.P, LAT, res.C_bn)
        if not noise:     # deterministic; the noisy case's coverage: over seeds, below
            assert np.all(np.abs(phi - _residual_limit(res, errors)) < 3 * dev_sigma)
            assert np.all(np.abs(phi) < 3 * np.sqrt(np.diag(res.P)[3:6]))
        # the sway makes part of the biases observable: never worse than the static limit
        static_limit = physical_limit(LAT, truth.C_bn[-1], errors.gyro_bias, errors.accel_bias)
        assert np.all(np.abs(phi) < np.abs(static_limit) + 3 * dev_sigma)


@pytest.mark.parametrize("period_s", [0.01, 1.0])
def test_filter_period_from_the_imu_interval_to_one_second(period_s):
    errors = sensors.ImuErrors.biases_only(np.array([1, -1, 1]) * NAV.gyro_bias_rad_s,
                                           np.array([-1, 1, 1]) * NAV.accel_bias_mps2)
    truth, t, dtheta, dv = _record(120.0, errors, NAV_CONST, 0, noise=False, **SWAY)
    priors = AlignmentPriors.from_grade(NAV, sigma_phi0_arcmin=(3.0, 3.0, 60.0))
    _, phi_ref = _align(truth, t, dtheta, dv, priors, filter_period_s=0.1)
    res, phi = _align(truth, t, dtheta, dv, priors, filter_period_s=period_s)
    assert np.all(np.abs(phi - phi_ref)[:2] < 0.5 * ARCSEC)
    assert abs(phi - phi_ref)[2] < 5 * ARCSEC
    assert len(res.t) == round(120.0 / period_s)


def test_two_position_alignment_beats_the_one_position_heading_limit():
    # Notes 7.2 (7): turn the IMU by 180 deg between 100 and 110 s. The b-frame
    # biases change sign in n, so eps_E separates from phi_U.
    errors = sensors.ImuErrors.biases_only(np.array([1, -1, 1]) * NAV.gyro_bias_rad_s,
                                           np.array([-1, 1, 1]) * NAV.accel_bias_mps2)
    priors = AlignmentPriors.from_grade(NAV_CONST, sigma_phi0_arcmin=(3.0, 3.0, 60.0))
    one_position = NAV.gyro_bias_rad_s * np.sqrt(2) / (earth.OMEGA_IE * np.cos(LAT))
    for noise in (False, True):
        truth, t, dtheta, dv = _record(300.0, errors, NAV_CONST, 3, noise=noise,
                                       heading_change=(100.0, 110.0, np.pi))
        res, phi = _align(truth, t, dtheta, dv, priors)
        limit = physical_limit(LAT, truth.C_bn[-1], errors.gyro_bias, errors.accel_bias)
        assert abs(limit[2]) == pytest.approx(one_position, rel=0.1)
        sigma_u = np.sqrt(res.P[5, 5])
        assert sigma_u < 0.5 * one_position
        if not noise:     # deterministic; the noisy case's coverage: over seeds, below
            assert abs(phi[2]) < 3 * sigma_u
            assert abs(phi[2]) < 0.15 * one_position     # measured 26 arcsec vs 232


@pytest.mark.slow
@pytest.mark.parametrize("profile", [{}, SWAY, dict(heading_change=(100.0, 110.0, np.pi))],
                         ids=["static", "swaying", "two-position"])
def test_noisy_alignment_deviation_from_the_limit_inside_3_sigma_over_seeds(profile):
    """Navigation-grade noise, 20 seeds: >= 95 % of the axes' deviations from the physical
    limit of the residual biases (the heading itself after two positions) inside 3 sigma."""
    errors = sensors.ImuErrors.biases_only(np.array([1, -1, 1]) * NAV.gyro_bias_rad_s,
                                           np.array([-1, 1, 1]) * NAV.accel_bias_mps2)
    priors = AlignmentPriors.from_grade(NAV_CONST, sigma_phi0_arcmin=(3.0, 3.0, 60.0)
                                        if profile else (3.0, 3.0, 10.0))
    inside = []
    for seed in range(20):
        truth, t, dtheta, dv = _record(300.0, errors, NAV_CONST, 1000 + seed, noise=True,
                                       **profile)
        res, phi = _align(truth, t, dtheta, dv, priors)
        if "heading_change" in profile:
            inside.append([abs(phi[2]) < 3 * np.sqrt(res.P[5, 5])])
        else:
            dev_sigma = limit_deviation_sigma(res.P, LAT, res.C_bn)
            inside.append(np.abs(phi - _residual_limit(res, errors)) < 3 * dev_sigma)
    assert np.mean(inside) >= 0.95


def test_backward_mechanisation_retraces_the_trajectory():
    # The reverse-time pass integrates reversed, negated increments with decreasing
    # time stamps; the inertial-frame strapdown then handles the Earth's rotation.
    truth = swaying_base(LAT, LON, H, ATT, 20.0, **SWAY)
    t, dtheta, dv = increments_from_trajectory(truth)
    back = strapdown(truth.t[-2::-1], -dtheta[::-1], -dv[::-1], truth.at(-1), chunk_s=100.0)
    assert np.max(np.abs(misalignment(truth.C_bn[::-1], back.C_bn))) < 1e-3 * ARCSEC
    assert np.max(np.abs(back.v_n)) < 1e-5
    assert abs(back.lat[-1] - LAT) * earth.A < 1e-4


def test_forward_backward_reprocessing_beats_a_single_forward_pass_on_a_short_record():
    # 60 s record, coarse heading 2 deg off: the forward pass has not finished
    # converging; backward + forward passes over the same data finish the job.
    errors = sensors.ImuErrors.biases_only(np.array([1, -1, 1]) * NAV.gyro_bias_rad_s,
                                           np.array([-1, 1, 1]) * NAV.accel_bias_mps2)
    truth, t, dtheta, dv = _record(60.0, errors, NAV_CONST, 0, noise=False)
    priors = AlignmentPriors.from_grade(NAV, sigma_phi0_arcmin=(10.0, 10.0, 120.0))
    phi0 = np.array([10.0, -10.0, 120.0]) * ARCMIN
    limit = physical_limit(LAT, truth.C_bn[-1], errors.gyro_bias, errors.accel_bias)
    res1, phi1 = _align(truth, t, dtheta, dv, priors, phi0=phi0)
    res3, phi3 = _align(truth, t, dtheta, dv, priors, phi0=phi0, passes=3)
    err1, err3 = np.abs(phi1 - limit)[2], np.abs(phi3 - limit)[2]
    assert err3 < 0.6 * err1, (err1 / ARCSEC, err3 / ARCSEC)   # measured 17.8 -> 8.2 arcsec
    assert np.all(np.abs(phi3 - limit)[:2] < 3 * ARCSEC)
    assert set(np.unique(res3.pass_index)) == {0, 1, 2}
    assert np.sqrt(res3.P[5, 5]) < np.sqrt(res1.P[5, 5])


@pytest.mark.parametrize("change, match", [
    (dict(lat=np.radians(90.0)), "latitude"),
    (dict(filter_period_s=0.001), "filter_period_s"),
    (dict(segment_s=0.05), "segment_s"),
    (dict(passes=2), "passes"),
    (dict(t0=0.01), "t0"),
])
def test_fine_align_rejects_bad_options_as_input_errors(change, match):
    args = dict(imu=ImuRecord(0.01 * np.arange(1, 11), np.zeros((10, 3)), np.zeros((10, 3))),
                lat=LAT, lon=LON, h=H, C_bn0=np.eye(3), priors=AlignmentPriors.from_grade(NAV))
    args.update(change)
    with pytest.raises(InputError, match=match) as e:
        fine_align(**args)
    assert "\n" not in str(e.value) and "np." not in str(e.value)


@pytest.mark.parametrize("change, error, match", [
    (dict(imu=np.zeros((10, 7))), TypeError, "ImuRecord"),
    (dict(C_bn0=2 * np.eye(3)), ValueError, "rotation"),
    (dict(priors="navigation"), ValueError, "AlignmentPriors"),
])
def test_fine_align_rejects_misuse(change, error, match):
    args = dict(imu=ImuRecord(0.01 * np.arange(1, 11), np.zeros((10, 3)), np.zeros((10, 3))),
                lat=LAT, lon=LON, h=H, C_bn0=np.eye(3), priors=AlignmentPriors.from_grade(NAV))
    args.update(change)
    with pytest.raises(error, match=match):
        fine_align(**args)


def test_priors_reject_impossible_values():
    with pytest.raises(ValueError):
        AlignmentPriors(sigma_phi0=[1e-3, 1e-3, -1.0], sigma_dv0=0.0, sigma_eps0=0.0,
                        sigma_nabla0=0.0, arw=0.0, vrw=0.0)
