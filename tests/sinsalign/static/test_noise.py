"""The noise a static record holds: lag-variance densities, quanta, the fit's sandwich
covariance, and a base-motion estimate that does not grow with the record's length."""

import numpy as np
import pytest

from sinsalign import sensors
from sinsalign.io import ImuRecord
from sinsalign.profiles import static_base
from sinsalign.static import coarse
from sinsalign.static.noise import (base_motion_velocity, fit_covariance, increment_noise,
                                    record_quantum, walk_density)
from sinsalign.strapdown import increments_from_trajectory

LAT, LON, H = np.radians(34.0), np.radians(108.0), 400.0
NAV = sensors.GRADES["navigation"]


def test_walk_density_separates_a_random_walk_from_white_noise():
    # 20 channels of q = 4 u^2/s random walk plus white noise of variance 1 u^2 at 10 Hz
    # for 600 s (at the shortest lag, 0.5 s, both give half the lag variance). Each
    # estimate scatters (a few lags of one record): the mean over the channels is within
    # 5 % (q) and 10 % (s2).
    rng = np.random.default_rng(0)
    dt, n = 0.1, 6000
    x = np.cumsum(rng.normal(0, np.sqrt(4.0 * dt), (n, 20)), axis=0) + rng.normal(0, 1.0, (n, 20))
    q, s2 = walk_density(x, dt)
    assert np.mean(q) == pytest.approx(4.0, rel=0.05)
    assert np.mean(s2) == pytest.approx(1.0, rel=0.10)


def test_increment_noise_measures_the_grades_arw_and_vrw():
    # Tactical grade, 300 s at 100 Hz: ARW and VRW are the white parts of the rates; the
    # bias instability (1 deg/h, 300 s) adds a few per cent at the lags used.
    grade = sensors.GRADES["tactical"]
    nav = static_base(LAT, LON, H, np.radians([1.0, -2.0, 30.0]), 300.0)
    t, dth, dv = increments_from_trajectory(nav)
    rng = np.random.default_rng(3)
    dth, dv = sensors.corrupt(t, dth, dv, grade.draw(rng), grade, rng)
    q_g, _, q_a, _ = increment_noise(ImuRecord(t, dth, dv))
    assert np.sqrt(q_g) == pytest.approx(grade.arw_rad_rts, rel=0.15)
    assert np.sqrt(q_a) == pytest.approx(grade.vrw_mps_rts, rel=0.15)


def test_record_quantum_finds_integer_counts_only():
    rng = np.random.default_rng(1)
    counts = rng.integers(-500, 500, (1000, 3)) * 2.5e-4
    assert record_quantum(counts) == pytest.approx(2.5e-4, rel=1e-9)
    assert record_quantum(counts + rng.normal(0, 1e-6, counts.shape)) == 0.0


def test_fit_covariance_is_the_dense_sandwich():
    # A (p, m) Sigma A^T with Sigma_ij = walk min(ti, tj) + iwalk s^2 (3t - s)/6 (s <= t)
    # + white delta_ij: the O(m) kernel form equals it to rounding.
    rng = np.random.default_rng(2)
    t = np.cumsum(rng.uniform(0.5, 1.5, 200))
    A = rng.normal(size=(3, 200))
    s, u = np.minimum.outer(t, t), np.maximum.outer(t, t)
    sigma = 2.0 * s + 0.3 * s**2 * (3 * u - s) / 6 + 0.7 * np.eye(len(t))
    np.testing.assert_allclose(fit_covariance(A, t, 2.0, 0.3, 0.7), A @ sigma @ A.T,
                               rtol=1e-10, atol=1e-12 * np.abs(A @ sigma @ A.T).max())


@pytest.fixture(scope="module")
def quiet_hour():
    nav = static_base(LAT, LON, H, np.radians([1.0, -2.0, 30.0]), 3600.0)
    t, dth, dv = increments_from_trajectory(nav)
    rng = np.random.default_rng(5)
    dth, dv = sensors.corrupt(t, dth, dv, NAV.draw(rng), NAV, rng)
    return ImuRecord(t, dth, dv)


def _estimate(imu, tone_mps):
    dv = imu.dv.copy()
    for axis, f_hz in enumerate((23.0, 17.0, 29.0)):
        dv[:, axis] += np.diff(tone_mps * np.sqrt(2) * np.sin(2 * np.pi * f_hz * imu.t),
                               prepend=0.0)
    rec = ImuRecord(imu.t, imu.dtheta, dv)
    start = coarse.inertial_frame(rec, LAT, LON, H)
    return base_motion_velocity(rec, start.C_bn0, (LAT, LON, H), NAV.vrw_mps_rts,
                                NAV.accel_quant_mps)


def test_base_motion_estimate_does_not_grow_with_the_record(quiet_hour):
    # The old estimate mechanised with a free vertical channel: 1.2e-6 m/s for 300 s,
    # 1.0e-4 m/s for an hour of the same motionless data. Held at the site, the quiet
    # record stays below 1e-5 m/s at both lengths, and a 1 mm/s jitter reads the same
    # (within 5 %, the 0.2 s average's leak of these tones) from 300 s and from 3600 s.
    short = quiet_hour.slice_time(-np.inf, 300.0)
    assert _estimate(short, 0.0) < 1e-5 and _estimate(quiet_hour, 0.0) < 1e-5
    a, b = _estimate(short, 1e-3), _estimate(quiet_hour, 1e-3)
    assert a == pytest.approx(1e-3, rel=0.05) and b == pytest.approx(1e-3, rel=0.05)
    assert b / a == pytest.approx(1.0, abs=0.02)
