"""PX4 ULog through pyulog: a log written by the tests' small writer read back exactly
(to float32, ULog's resolution), FRD/NED mapped onto RFU/ENU."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sinsalign.errors import InputError
from sinsalign.formats import ImportOptions, read_record
from sinsalign.rotations import dcm_to_euler, euler_to_dcm
from writers import write_ulog

P = np.array([[0.0, 1, 0], [1, 0, 0], [0, 0, -1]])
N = 500
T_US = 1_000_000 + 4000 * np.arange(1, N + 1)          # 250 Hz
IMU_FIELDS = [("uint64_t", "timestamp"), ("uint64_t", "timestamp_sample"),
              ("float[3]", "delta_angle"), ("float[3]", "delta_velocity"),
              ("uint32_t", "delta_angle_dt"), ("uint32_t", "delta_velocity_dt"),
              ("uint8_t", "delta_angle_clipping"), ("uint8_t", "delta_velocity_clipping")]
ATT = np.radians([2.0, -1.0, -30.0])                    # pitch, roll, yaw (project convention)


def _imu_rows(static_increments, clip_at=None):
    dtheta, dv = static_increments(n=N, dt=0.004)
    frd_theta = (dtheta @ P.T).astype(np.float32)      # the body-RFU truth expressed in FRD
    frd_v = (dv @ P.T).astype(np.float32)
    clip = np.zeros(N)
    if clip_at is not None:
        clip[clip_at] = 4
    rows = {"timestamp": T_US + 150, "timestamp_sample": T_US, "delta_angle": frd_theta,
            "delta_velocity": frd_v, "delta_angle_dt": np.full(N, 4000),
            "delta_velocity_dt": np.full(N, 4000), "delta_angle_clipping": np.zeros(N),
            "delta_velocity_clipping": clip}
    return rows, frd_theta, frd_v


def _nav_topics(m=100, alt_ellipsoid=True):
    t = 1_000_000 + 20_000 * np.arange(m)
    C_frd_ned = P @ euler_to_dcm(*ATT) @ P
    q = Rotation.from_matrix(C_frd_ned).as_quat()        # x, y, z, w
    att = {"timestamp": t, "q": np.tile(q[[3, 0, 1, 2]], (m, 1))}
    loc = {"timestamp": t, "vx": np.full(m, 0.5), "vy": np.full(m, -0.25), "vz": np.full(m, 0.1)}
    glo = {"timestamp": t, "lat": np.full(m, 47.397742), "lon": np.full(m, 8.545594),
           "alt": np.full(m, 488.0), "alt_ellipsoid": np.full(m, 535.0)}
    glo_fields = [("uint64_t", "timestamp"), ("double", "lat"), ("double", "lon"), ("float", "alt")]
    if alt_ellipsoid:
        glo_fields.append(("float", "alt_ellipsoid"))
    else:
        del glo["alt_ellipsoid"]
    return {"vehicle_attitude": ([("uint64_t", "timestamp"), ("float[4]", "q")], att),
            "vehicle_local_position": ([("uint64_t", "timestamp"), ("float", "vx"),
                                        ("float", "vy"), ("float", "vz")], loc),
            "vehicle_global_position": (glo_fields, glo)}


def test_vehicle_imu_and_navigation_round_trip(tmp_path, static_increments):
    rows, frd_theta, frd_v = _imu_rows(static_increments)
    write_ulog(tmp_path / "a.ulg", {"vehicle_imu": (IMU_FIELDS, rows), **_nav_topics()})
    rec = read_record(tmp_path / "a.ulg", "ulog")
    imu = rec.imu
    # Exactly the float32 values, x_rfu = y_frd, y_rfu = x_frd, z_rfu = -z_frd.
    assert np.array_equal(imu.dtheta, frd_theta.astype(float) @ P.T)
    assert np.array_equal(imu.dv, frd_v.astype(float) @ P.T)
    assert np.allclose(imu.t, T_US * 1e-6, atol=1e-9)
    nav = rec.nav
    assert np.allclose(np.column_stack(dcm_to_euler(nav.C_bn)), ATT, atol=1e-6)   # float32 q
    assert np.allclose(nav.v_n, [-0.25, 0.5, -0.1], atol=1e-7)                     # ENU
    assert np.allclose(np.degrees(nav.lat), 47.397742, atol=1e-12)
    assert np.allclose(nav.h, 535.0)
    assert rec.info["hygiene"]["clipping"]["clipping_flags"] is True
    assert rec.info["site"]["h_m"] == 535.0


def test_sensor_combined_rates_times_integral_dt(tmp_path, static_increments):
    dtheta, dv = static_increments(n=N, dt=0.004)
    gyro = (dtheta @ P.T / 0.004).astype(np.float32)
    acc = (dv @ P.T / 0.004).astype(np.float32)
    fields = [("uint64_t", "timestamp"), ("float[3]", "gyro_rad"), ("uint32_t", "gyro_integral_dt"),
              ("int32_t", "accelerometer_timestamp_relative"), ("float[3]", "accelerometer_m_s2"),
              ("uint32_t", "accelerometer_integral_dt"), ("uint8_t", "accelerometer_clipping")]
    rows = {"timestamp": T_US, "gyro_rad": gyro, "gyro_integral_dt": np.full(N, 4000),
            "accelerometer_timestamp_relative": np.zeros(N), "accelerometer_m_s2": acc,
            "accelerometer_integral_dt": np.full(N, 4000), "accelerometer_clipping": np.zeros(N)}
    write_ulog(tmp_path / "c.ulg", {"sensor_combined": (fields, rows)})
    rec = read_record(tmp_path / "c.ulg", "ulog")
    assert np.allclose(rec.imu.dtheta, gyro.astype(float) @ P.T * 0.004, rtol=1e-15, atol=0)
    assert np.allclose(rec.imu.dv, acc.astype(float) @ P.T * 0.004, rtol=1e-15, atol=0)
    assert rec.nav is None and "lacks vehicle_attitude" in rec.info["conversions"]["nav"]
    with pytest.raises(InputError, match="no vehicle_imu instance 0"):
        read_record(tmp_path / "c.ulg", "ulog", topic="vehicle_imu")


def test_clipped_sample_is_refused_naming_the_message(tmp_path, static_increments):
    rows, _, _ = _imu_rows(static_increments, clip_at=321)
    write_ulog(tmp_path / "k.ulg", {"vehicle_imu": (IMU_FIELDS, rows)})
    with pytest.raises(InputError, match=r"vehicle_imu message 322: IMU saturated .*clipping"):
        read_record(tmp_path / "k.ulg", "ulog")
    # A window that ends before the clipped sample imports.
    end = T_US[300] * 1e-6
    assert len(read_record(tmp_path / "k.ulg", "ulog", ImportOptions(end_s=end)).imu) == 301


def test_amsl_height_is_said_and_a_broken_file_refused(tmp_path, static_increments):
    rows, _, _ = _imu_rows(static_increments)
    write_ulog(tmp_path / "h.ulg", {"vehicle_imu": (IMU_FIELDS, rows),
                                    **_nav_topics(alt_ellipsoid=False)})
    rec = read_record(tmp_path / "h.ulg", "ulog")
    assert np.allclose(rec.nav.h, 488.0)
    assert "ABOVE MEAN SEA LEVEL" in rec.info["conversions"]["nav"]
    (tmp_path / "b.ulg").write_bytes(b"not a log at all, not at all")
    with pytest.raises(InputError, match="not a readable ULog"):
        read_record(tmp_path / "b.ulg", "ulog")


def test_a_log_px4_wrote_its_attitude_levels_its_own_specific_force():
    """tests/data/px4_events.ulg (pyulog's sample_px4_events.ulg, a PX4 SITL log standing on
    the ground): its vehicle_imu is logged at 2 Hz, so sensor_combined is read; PX4's own
    attitude, mapped to ENU/RFU, turns the imported specific force to the vertical (measured
    0.054 deg): a wrong quaternion order or axis sign would tilt it by degrees."""
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "data" / "px4_events.ulg"
    rec = read_record(path, "ulog")
    assert rec.info["conversions"]["imu"]["topic"] == "sensor_combined"
    imu, nav = rec.imu, rec.nav
    assert len(imu) == 7783 and rec.info["hygiene"]["stamps"]["interval_s"] == pytest.approx(
        0.004, rel=1e-4)
    k = np.searchsorted(nav.t, imu.t).clip(0, len(nav.t) - 1)
    f_n = np.einsum("nij,nj->ni", nav.C_bn[k], imu.dv / imu.dt[:, None]).mean(axis=0)
    assert np.degrees(np.arctan2(np.hypot(f_n[0], f_n[1]), f_n[2])) < 0.15
    assert 9.77 < f_n[2] < 9.80
    assert rec.info["site"]["lat_deg"] == pytest.approx(47.397742, abs=1e-6)
