"""Transfer alignment with the slave's scale-factor / non-orthogonality errors (sinsalign.transfer)."""

import json

import numpy as np
import pytest

from conftest import (LIGHT_FLEX, MASTER_IS_TRUTH, NAVIGATION, TACTICAL, WEAVE, align,
                      assert_honest, inside_3_sigma, make_run, priors)
from sinsalign.transfer import SCALE_STATE_NAMES, TransferPriors
from sinsalign.transfer.acceleration import lever_arm_rate_noise
from sinsalign.transfer.reference import sample_rates
from sinsalign.transfer.windows import SegmentData
from sinsalign.units import ARCMIN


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
    assert inside_3_sigma(results) >= 0.95
    # + the master's attitude and velocity error states (3 + 3)
    assert res.sensor_errors == "bias+scale" and len(res.sigma0) == 17 + 18 + 6
    assert res.state_names[17:35] == SCALE_STATE_NAMES
    s = res.summary()
    assert len(s["gyro_scale_ppm"]) == 3 and len(s["accel_misalign_arcsec"]) == 6
    json.dumps(s)


def test_auto_sensor_errors_follow_the_priors(weave_run):
    assert align(weave_run).sensor_errors == "bias"                      # zero scale priors
    assert len(align(weave_run, model="nav", scheme="velocity").sigma0) == 14 + 6
    graded = TransferPriors.from_grade(TACTICAL, NAVIGATION)
    assert graded.sigma_gyro_scale == pytest.approx(100e-6)
    assert graded.sigma_accel_misalign == pytest.approx(20.0 * ARCMIN / 60.0)
    res = align(weave_run, model="flexure", flexure=LIGHT_FLEX, priors=priors(scale_errors=True))
    assert res.sensor_errors == "bias+scale" and len(res.sigma0) == 23 + 18 + 6


def test_full_tactical_error_set_inside_sigma():
    """Bias, 100 ppm / 20 arcsec gyros, 300 ppm / 20 arcsec accelerometers, instability.

    With the scale states the final mu errors sit inside 3 sigma, their NEES in its
    chi-square band, at under 0.3 arcmin rms per axis -- a floor set by the common rotation
    of both triads' non-orthogonality, which no measurement separates from mu. Bias states
    alone are over-confident: fewer than 80 % of the errors inside 3 sigma.
    """
    runs = [make_run(seed, slave_errors="all", **WEAVE) for seed in range(20)]
    full = [align(run, priors=priors(scale_errors=True, **MASTER_IS_TRUTH)) for run in runs]
    assert inside_3_sigma(full) >= 0.95
    assert_honest(full)
    rms_error = np.sqrt(np.mean([r.mu_error[-1] ** 2 for r in full], axis=0))
    assert np.all(rms_error < 0.3 * ARCMIN), rms_error / ARCMIN
    bias_only = inside_3_sigma([align(run, priors=priors(scale_errors=True, **MASTER_IS_TRUTH),
                                       sensor_errors="bias") for run in runs])
    assert bias_only < 0.8
