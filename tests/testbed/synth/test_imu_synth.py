"""IMU synthesis: exact error-free increments, seeded per-IMU streams, table round trip."""

import numpy as np
import pytest

from sinsalign.units import ARCSEC
from sinsalign.sensors import get_grade
from sinsalign.strapdown import increments_from_trajectory, strapdown
from testbed.synth import imu as im
from testbed.synth.run import cg_truth_from_frame, synthetic_flight
from testbed.synth.master_ins import nav_errors


@pytest.fixture(scope="module")
def truth():
    return cg_truth_from_frame(synthetic_flight(duration_s=120.0, rate_hz=200.0))[0]


def test_error_free_imu_integrates_back_to_the_truth(truth):
    imu = im.synthesize_imu(truth, "navigation", np.random.default_rng(0), imu_errors=False)
    t, dth, dv = increments_from_trajectory(truth)
    assert np.array_equal(imu.dtheta, dth) and np.array_equal(imu.dv, dv)
    assert imu.errors is None and imu.errors_dict() is None
    e = nav_errors(strapdown(imu.t, imu.dtheta, imu.dv, truth.at(0)), truth)
    assert np.abs(e["position_m"]).max() < 0.5
    assert np.abs(e["velocity_mps"]).max() < 0.01
    assert np.abs(e["phi_rad"]).max() < 5 * ARCSEC


def test_corrupted_imu_is_reproducible_and_uses_its_stream(truth):
    a = im.synthesize_imu(truth, "tactical", im.sensor_rngs(4)["slave_imu"])
    b = im.synthesize_imu(truth, "tactical", im.sensor_rngs(4)["slave_imu"])
    c = im.synthesize_imu(truth, "tactical", im.sensor_rngs(5)["slave_imu"])
    assert a.dtheta.tobytes() == b.dtheta.tobytes() and a.dv.tobytes() == b.dv.tobytes()
    assert not np.array_equal(a.dtheta, c.dtheta)
    # the constant errors are the grade's first draw from the stream
    first = get_grade("tactical").draw(im.sensor_rngs(4)["slave_imu"])
    np.testing.assert_array_equal(a.errors.gyro_bias, first.gyro_bias)
    # the gyro bias shows in the mean rate error (10 deg/h sigma; noise averages out)
    _, dth, _ = increments_from_trajectory(truth)
    dt = np.diff(truth.t)[:, None]
    mean_err = np.mean((a.dtheta - dth) / dt, axis=0)
    np.testing.assert_allclose(mean_err, a.errors.gyro_bias, atol=0.2 * get_grade(
        "tactical").gyro_bias_rad_s)


def test_streams_are_independent_and_seed_is_checked():
    r = im.sensor_rngs(0)
    assert list(r) == list(im.STREAMS)
    draws = [g.normal(size=4) for g in r.values()]
    assert len({d.tobytes() for d in draws}) == len(draws)
    again = im.sensor_rngs(0)["flexure"].normal(size=4)
    np.testing.assert_array_equal(again, draws[im.STREAMS.index("flexure")])
    # streams appended later (engine_vibration) leave the earlier ones' numbers unchanged
    first_five = np.random.SeedSequence(0).spawn(5)
    for name, child in zip(im.STREAMS[:5], first_five):
        np.testing.assert_array_equal(np.random.default_rng(child).normal(size=4),
                                      draws[im.STREAMS.index(name)])
    assert im.STREAMS[5] == "engine_vibration"
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match="sensors.seed"):
            im.sensor_rngs(bad)


def test_imu_table_round_trip(truth):
    imu = im.synthesize_imu(truth, "mems", np.random.default_rng(1))
    df = im.imu_to_frame(imu)
    assert list(df.columns) == list(im.IMU_COLUMNS)
    t, dth, dv = im.imu_from_frame(df)
    assert np.array_equal(t, imu.t) and np.array_equal(dth, imu.dtheta)
    assert np.array_equal(dv, imu.dv)
    with pytest.raises(ValueError, match="dv_z_mps"):
        im.imu_from_frame(df.drop(columns="dv_z_mps"))
    with pytest.raises(ValueError, match="unknown IMU grade"):
        im.synthesize_imu(truth, "consumer", np.random.default_rng(1))
