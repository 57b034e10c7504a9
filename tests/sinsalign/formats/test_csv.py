"""Generic CSV: declared columns and units, rates or increments, axis maps."""

import numpy as np
import pandas as pd
import pytest

from sinsalign.errors import InputError
from sinsalign.formats import ImportOptions, axis_matrix, read_record
from sinsalign.units import DEG, G0

COLS = dict(time_col="time", gyro_cols="gx,gy,gz", accel_cols="ax,ay,az")


def _write(path, t, gyro, accel):
    df = pd.DataFrame({"time": t, "gx": gyro[:, 0], "gy": gyro[:, 1], "gz": gyro[:, 2],
                       "ax": accel[:, 0], "ay": accel[:, 1], "az": accel[:, 2]})
    df.to_csv(path, index=False, float_format="%.17g")


def test_increments_in_rad_and_mps_round_trip_exactly(tmp_path, static_increments):
    dtheta, dv = static_increments(n=300)
    t = 0.01 * np.arange(1, 301)
    _write(tmp_path / "a.csv", t, dtheta, dv)
    rec = read_record(tmp_path / "a.csv", "csv", gyro_unit="rad", accel_unit="m/s", **COLS)
    assert np.array_equal(rec.imu.dtheta, dtheta) and np.array_equal(rec.imu.dv, dv)
    assert np.allclose(rec.imu.t, t, atol=1e-12)
    assert rec.info["hygiene"]["gyro_quantisation"]["quantum"] == [None, None, None]


def test_rates_in_deg_s_and_g_with_ms_stamps_and_frd_axes(tmp_path, static_increments):
    dtheta, dv = static_increments(n=400, dt=0.004)
    rate_dps, f_g = dtheta / 0.004 / DEG, dv / 0.004 / G0       # file axes FRD
    t_ms = 4.0 * np.arange(1, 401)
    _write(tmp_path / "r.csv", t_ms, rate_dps, f_g)
    rec = read_record(tmp_path / "r.csv", "csv", ImportOptions(axes="FRD"), time_unit="ms",
                      gyro_unit="deg/s", accel_unit="g", **COLS)
    # FRD -> RFU: x_rfu = y_frd, y_rfu = x_frd, z_rfu = -z_frd.
    assert np.allclose(rec.imu.dtheta, dtheta[:, [1, 0, 2]] * [1, 1, -1], rtol=1e-12, atol=1e-20)
    assert np.allclose(rec.imu.dv, dv[:, [1, 0, 2]] * [1, 1, -1], rtol=1e-12, atol=1e-18)
    assert rec.info["hygiene"]["stamps"]["interval_s"] == pytest.approx(0.004, rel=1e-12)
    assert rec.info["hygiene"]["axes"]["file"] == "FRD"


def test_quantised_rates_are_detected(tmp_path, static_increments):
    dtheta, dv = static_increments(n=300)
    q_dps = 0.01                                   # a rate logged in steps of 0.01 deg/s
    rate = np.round(dtheta / 0.01 / DEG / q_dps) * q_dps
    _write(tmp_path / "q.csv", 0.01 * np.arange(1, 301), rate, dv / 0.01)
    rec = read_record(tmp_path / "q.csv", "csv", gyro_unit="deg/s", accel_unit="m/s^2", **COLS)
    quantum = rec.info["hygiene"]["gyro_quantisation"]["quantum"]
    assert np.allclose(quantum, q_dps * DEG * 0.01, rtol=1e-6)


@pytest.mark.parametrize("axes, message", [("FRX", "three letters"), ("FRU", "right-handed"),
                                           ("FFD", "right-handed")])
def test_bad_axis_strings_are_refused(axes, message):
    with pytest.raises(InputError, match=message):
        axis_matrix(axes)


def test_axis_matrix_maps_each_letter():
    assert np.array_equal(axis_matrix("RFU"), np.eye(3))
    assert np.array_equal(axis_matrix("FLU") @ [1, 0, 0], [0, 1, 0])     # file x forward
    assert np.array_equal(axis_matrix("FLU") @ [0, 1, 0], [-1, 0, 0])    # file y left (ROS)


def test_missing_declarations_columns_and_bad_values(tmp_path, static_increments):
    dtheta, dv = static_increments(n=50)
    _write(tmp_path / "b.csv", 0.01 * np.arange(1, 51), dtheta, dv)
    with pytest.raises(InputError, match="needs --gyro-unit"):
        read_record(tmp_path / "b.csv", "csv", accel_unit="m/s", **COLS)
    with pytest.raises(InputError, match="lacks column"):
        read_record(tmp_path / "b.csv", "csv", gyro_unit="rad", accel_unit="m/s",
                    **{**COLS, "gyro_cols": "gx,gy,wz"})
    text = (tmp_path / "b.csv").read_text().splitlines()
    text[7] = "0.07,x," + text[7].split(",", 2)[2]
    (tmp_path / "b.csv").write_text("\n".join(text) + "\n")
    with pytest.raises(InputError, match=r"b\.csv line 8: column gx holds 'x'"):
        read_record(tmp_path / "b.csv", "csv", gyro_unit="rad", accel_unit="m/s", **COLS)
    with pytest.raises(InputError, match="does not apply to --format psins-imu"):
        read_record(tmp_path / "b.csv", "psins-imu", gyro_unit="rad")
