"""Sensor error models: each process has the statistics its parameters state."""

import numpy as np
import pytest
from scipy.stats import chi2

from sinsalign import sensors
from sinsalign.errors import InputError
from sinsalign.units import DPH

DT = 0.01
N = 200_000


def _variance_band(dof):
    """95 % band of a sample variance / true variance with ``dof`` degrees of freedom."""
    return chi2.ppf(0.025, dof) / dof, chi2.ppf(0.975, dof) / dof


def _zero_input(n=N, dt=DT):
    t = dt * np.arange(1, n + 1)
    return t, np.zeros((n, 3)), np.zeros((n, 3))


def _only(grade, **keep):
    """A grade with every random process off except the named ones."""
    off = dict(gyro_bias_instability_dph=0.0, arw_deg_rth=0.0, rrw_dph_rth=0.0,
               accel_bias_instability_ug=0.0, vrw_ug_rthz=0.0, accel_rw_ug_rts=0.0,
               gyro_quant_rad=0.0, accel_quant_mps=0.0)
    off.update(keep)
    return grade.scaled(**off)


def test_angle_and_velocity_random_walk_have_stated_density():
    g = _only(sensors.GRADES["tactical"], arw_deg_rth=0.1, vrw_ug_rthz=100.0)
    t, dth, dv = _zero_input()
    dth, dv = sensors.corrupt(t, dth, dv, sensors.ImuErrors(), g, np.random.default_rng(1))
    # Per-increment variance = density^2 dt, inside the chi-square band of 3 axes x 200k samples.
    lo, hi = _variance_band(3 * N)
    for x, density in ((dth, g.arw_rad_rts), (dv, g.vrw_mps_rts)):
        ratio = np.mean(x**2) / (density**2 * DT)
        assert lo < ratio < hi
    # 0.1 deg/sqrt(h) is 0.1/60 deg/sqrt(s).
    assert g.arw_rad_rts == pytest.approx(np.radians(0.1 / 60.0))


def test_constant_errors_scale_and_bias_applied_exactly():
    errors = sensors.ImuErrors(gyro_bias=np.array([1.0, -2.0, 3.0]) * DPH,
                               accel_bias=np.array([1e-3, 0.0, -1e-3]),
                               accel_scale=np.array([0.0, 0.0, 1e-3]))
    t, dth, dv = _zero_input(10)
    dv[:, 2] = 9.8 * DT
    dth2, dv2 = sensors.corrupt(t, dth, dv, errors, sensors.GRADES["navigation"], None, noise=False)
    np.testing.assert_allclose(dth2, np.tile(errors.gyro_bias * DT, (10, 1)), rtol=1e-12)
    np.testing.assert_allclose(dv2[:, 2], 9.8 * DT * (1 + 1e-3) - 1e-3 * DT, rtol=1e-12)
    b_g, b_a = errors.effective_bias(np.zeros(3), np.array([0.0, 0.0, 9.8]))
    assert b_a[2] == pytest.approx(-1e-3 + 9.8e-3)


def test_gauss_markov_bias_instability_sigma_and_correlation_time():
    g = _only(sensors.GRADES["mems"], gyro_bias_instability_dph=10.0, gyro_bias_corr_s=5.0)
    t, dth, dv = _zero_input(400_000, 0.01)  # 4000 s = 800 correlation times
    dth, _ = sensors.corrupt(t, dth, dv, sensors.ImuErrors(), g, np.random.default_rng(2))
    b = dth / 0.01
    # A first-order Markov sequence of n samples, coefficient a, has the sample variance of
    # n (1 - a^2) / (1 + a^2) independent ones (800 per axis here): the chi-square band of
    # the three axes' 2400.
    a = np.exp(-0.01 / 5.0)
    lo, hi = _variance_band(3 * len(b) * (1 - a**2) / (1 + a**2))
    ratio = np.mean(b**2) / (10.0 * DPH) ** 2
    assert lo < ratio < hi
    lag = int(5.0 / 0.01)
    rho = np.mean([np.corrcoef(b[:-lag, i], b[lag:, i])[0, 1] for i in range(3)])
    assert rho == pytest.approx(np.exp(-1.0), abs=0.07)


def test_quantisation_error_does_not_accumulate():
    g = _only(sensors.GRADES["navigation"], gyro_quant_rad=1e-6)
    t = DT * np.arange(1, 10_001)
    dth = np.full((10_000, 3), 3.3e-7)
    out, _ = sensors.corrupt(t, dth, np.zeros_like(dth), sensors.ImuErrors(), g,
                             np.random.default_rng(3))
    assert np.all(np.abs(out / 1e-6 - np.round(out / 1e-6)) < 1e-9)  # whole pulses
    assert np.max(np.abs(np.cumsum(out - dth, axis=0))) <= 0.5e-6 + 1e-15


def test_draw_is_seeded_and_reproducible():
    g = sensors.GRADES["navigation"]
    a = g.draw(np.random.default_rng(7))
    b = g.draw(np.random.default_rng(7))
    np.testing.assert_array_equal(a.gyro_bias, b.gyro_bias)
    np.testing.assert_array_equal(a.accel_misalign, b.accel_misalign)
    assert np.all(np.diag(a.gyro_misalign) == 0.0)


def test_grade_presets_match_the_issue():
    nav = sensors.GRADES["navigation"]
    assert (nav.gyro_bias_dph, nav.accel_bias_ug, nav.arw_deg_rth, nav.vrw_ug_rthz) == (0.01, 50.0, 0.001, 10.0)
    assert 1.0 <= sensors.GRADES["tactical"].gyro_bias_dph <= 10.0
    assert sensors.GRADES["tactical"].accel_bias_ug == 1000.0
    assert sensors.GRADES["mems"].gyro_bias_dph >= 10.0


def test_bad_grade_values_are_rejected_by_name():
    with pytest.raises(ValueError, match="arw_deg_rth"):
        sensors.GRADES["navigation"].scaled(arw_deg_rth=-1.0)
    with pytest.raises(InputError, match="unknown IMU grade 'consumer'; use one of "
                                         "'navigation', 'tactical', 'mems'"):
        sensors.get_grade("consumer")
