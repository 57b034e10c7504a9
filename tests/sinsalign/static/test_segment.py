"""`align --segment auto`: the longest stationary part of a record with motion in it."""

import numpy as np
import pytest

from sinsalign import earth, sensors
from sinsalign.errors import InputError
from sinsalign.io import ImuRecord
from sinsalign.profiles import static_base
from sinsalign.static.segment import WINDOW_S, find_stationary, thresholds
from sinsalign.strapdown import increments_from_trajectory

LAT, LON, H = np.radians(34.0), np.radians(108.0), 400.0
G = float(np.linalg.norm(earth.gravity_n(LAT, LON, H)))


def moved(imu, spans):
    """``imu`` with a manoeuvre in each (t_start, t_end) span: a yaw excursion of 30 deg
    and back and a 0.5 m/s^2 forward surge and back, both net zero, so the record after
    it is static at the same attitude again."""
    dth, dv = imu.dtheta.copy(), imu.dv.copy()
    for a, b in spans:
        k = (imu.t > a) & (imu.t <= b)
        s = (imu.t[k] - a) / (b - a)
        w = 2 * np.pi / (b - a)
        dth[k, 2] += np.radians(15.0) * w * np.sin(w * (imu.t[k] - a)) * imu.dt[k]
        dv[k, 1] += 0.5 * np.sin(2 * np.pi * s) * imu.dt[k]
    return ImuRecord(imu.t, dth, dv)


@pytest.fixture(scope="module")
def record():
    nav = static_base(LAT, LON, H, np.radians([1.0, -2.0, 30.0]), 600.0)
    t, dth, dv = increments_from_trajectory(nav)
    grade = sensors.GRADES["navigation"]
    rng = np.random.default_rng(7)
    dth, dv = sensors.corrupt(t, dth, dv, grade.draw(rng), grade, rng)
    return ImuRecord(t, dth, dv)


@pytest.mark.parametrize("grade", ["navigation", "tactical", "mems"])
def test_the_longest_still_part_is_found_to_a_window(record, grade):
    # Static 0-100 s, moving 100-130 s, static 130-470 s (the longest), moving 470-500 s,
    # static 500-600 s. Each end is found to within two windows (the run's end windows are
    # dropped; a sinusoidal manoeuvre is slow at its ends).
    imu = moved(record, [(100.0, 130.0), (470.0, 500.0)])
    seg = find_stationary(imu, sensors.GRADES[grade], G)
    assert 130.0 <= seg.t_start_s <= 130.0 + 2 * WINDOW_S
    assert 470.0 - 2 * WINDOW_S <= seg.t_end_s <= 470.0
    assert 0.8 < seg.stationary_fraction < 0.92


def test_a_still_record_is_used_whole(record):
    seg = find_stationary(record, sensors.GRADES["navigation"], G)
    assert seg.t_start_s == pytest.approx(record.t0) and seg.t_end_s == pytest.approx(600.0)


def test_thresholds_follow_the_grade():
    nav = thresholds(sensors.GRADES["navigation"], G)
    mems = thresholds(sensors.GRADES["mems"], G)
    assert mems[0] > nav[0] and mems[1] > nav[1]


def test_a_record_without_rest_is_refused(record):
    imu = moved(record, [(a, a + 25.0) for a in np.arange(0.0, 600.0, 50.0)])
    with pytest.raises(InputError, match="no stationary segment of at least 30 s"):
        find_stationary(imu, sensors.GRADES["navigation"], G)
