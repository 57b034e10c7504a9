"""Real-record hygiene: each case handled as documented or refused naming the source row."""

import numpy as np
import pandas as pd
import pytest

from sinsalign.errors import InputError
from sinsalign.formats import ImportOptions, read_record
from sinsalign.formats.hygiene import clean_stamps, quantisation

ARGS = dict(time_col="t", gyro_cols="gx,gy,gz", accel_cols="ax,ay,az", gyro_unit="rad",
            accel_unit="m/s")


def _csv(path, t, dtheta, dv):
    pd.DataFrame({"t": t, "gx": dtheta[:, 0], "gy": dtheta[:, 1], "gz": dtheta[:, 2],
                  "ax": dv[:, 0], "ay": dv[:, 1], "az": dv[:, 2]}).to_csv(
        path, index=False, float_format="%.17g")
    return path


def _read(path, **options):
    return read_record(path, "csv", ImportOptions(**options), **ARGS)


@pytest.fixture
def record(static_increments):
    dtheta, dv = static_increments(n=200)
    return 100.0 + 0.01 * np.arange(1, 201), dtheta, dv


def test_jitter_within_tolerance_keeps_the_nominal_grid_and_records_it(tmp_path, record):
    t, dtheta, dv = record
    jitter = np.random.default_rng(5).uniform(-0.002, 0.002, len(t))      # +-0.2 intervals
    rec = _read(_csv(tmp_path / "j.csv", t + jitter, dtheta, dv))
    # The fitted grid is the nominal one to the jitter's averaging error (~ 2 ms / sqrt(200)).
    assert np.allclose(rec.imu.t, t, atol=3e-4)
    assert np.allclose(np.diff(rec.imu.t), np.diff(rec.imu.t)[0], rtol=1e-9)
    stamps = rec.info["hygiene"]["stamps"]
    assert stamps["interval_s"] == pytest.approx(0.01, rel=1e-3)
    assert 0.0015 < stamps["jitter_max_s"] < 0.0025
    assert np.array_equal(rec.imu.dtheta, dtheta)          # the increments are untouched


def test_jitter_beyond_tolerance_names_the_row(tmp_path, record):
    t, dtheta, dv = record
    t = t.copy()
    t[120] += 0.004                                         # 0.4 intervals late: file line 122
    with pytest.raises(InputError, match=r"j\.csv line 122: the stamp is 0\.00\d+ s off"):
        _read(_csv(tmp_path / "j.csv", t, dtheta, dv))
    assert len(_read(tmp_path / "j.csv", jitter_tolerance=0.5).imu) == 200


def test_a_gap_is_refused_naming_the_row_and_a_window_avoids_it(tmp_path, record):
    t, dtheta, dv = record
    keep = np.r_[0:80, 83:200]                              # three samples lost after line 81
    path = _csv(tmp_path / "g.csv", t[keep], dtheta[keep], dv[keep])
    with pytest.raises(InputError, match=r"g\.csv line 82: a gap of 0\.04 s .*about 3 samples"):
        _read(path)
    rec = _read(path, start_s=t[83] - 1e-9)
    assert len(rec.imu) == 117 and rec.info["hygiene"]["samples"]["in_window"] == 117


def test_repeated_identical_rows_are_dropped_and_counted(tmp_path, record):
    t, dtheta, dv = record
    dup = np.r_[0:50, 49, 50:120, 119, 119, 120:200]        # row 50 twice, row 120 three times
    rec = _read(_csv(tmp_path / "d.csv", t[dup], dtheta[dup], dv[dup]))
    assert len(rec.imu) == 200
    assert np.array_equal(rec.imu.dtheta, dtheta)
    stamps = rec.info["hygiene"]["stamps"]
    assert stamps["repeated_stamps_dropped"] == 3
    assert stamps["repeated_stamp_rows"] == [52, 123, 124]   # file lines of the dropped copies


def test_a_repeated_stamp_with_other_values_is_refused(tmp_path, record):
    t, dtheta, dv = record
    t = t.copy()
    t[60] = t[59]
    with pytest.raises(InputError, match=r"r\.csv line 62: repeats the stamp"):
        _read(_csv(tmp_path / "r.csv", t, dtheta, dv))


def test_out_of_order_stamps_are_refused(tmp_path, record):
    t, dtheta, dv = record
    order = np.r_[0:30, 31, 30, 32:200]
    with pytest.raises(InputError, match=r"o\.csv line 33: the stamp goes back"):
        _read(_csv(tmp_path / "o.csv", t[order], dtheta[order], dv[order]))


def test_saturated_samples_are_refused_naming_the_row(tmp_path, record):
    t, dtheta, dv = record
    dtheta, dv = dtheta.copy(), dv.copy()
    dtheta[150, 2] = np.radians(500.0) * 0.01                # 500 deg/s: at a 500 deg/s range
    dv[40, 0] = 16 * 9.80665 * 0.01                          # 16 g: at a 16 g range
    path = _csv(tmp_path / "s.csv", t, dtheta, dv)
    with pytest.raises(InputError, match=r"s\.csv line 152: gyro saturated .*500 deg/s"):
        _read(path, gyro_range_dps=500.0)
    with pytest.raises(InputError, match=r"s\.csv line 42: accelerometer saturated .*16 g"):
        _read(path, accel_range_g=16.0)
    assert _read(path, gyro_range_dps=1000.0, accel_range_g=32.0).info["hygiene"][
        "gyro_saturation"]["saturated_samples"] == 0


def test_quantisation_is_recorded_and_a_channel_stuck_at_one_count_refused(tmp_path, record):
    t, dtheta, dv = record
    q = 1e-6
    counts = np.round(dtheta / q)
    rec = _read(_csv(tmp_path / "q.csv", t, counts * q, dv))
    info = rec.info["hygiene"]["gyro_quantisation"]
    assert np.allclose(info["quantum"], q, rtol=1e-6)
    assert np.allclose(info["noise_rts"], q / np.sqrt(12 * 0.01), rtol=1e-3)
    assert np.allclose(info["std_over_quantum"], counts.std(axis=0), rtol=1e-6)
    stuck = counts * q
    stuck[:, 1] = 0.0                                        # below one count at every row
    with pytest.raises(InputError, match=r"line 2: gyro axis y holds 0 counts at every row"):
        quantisation(stuck, np.arange(2, 202), "x.csv line", "gyro", quantum=[q, q, q],
                     dt_s=0.01)


def test_declared_interval_and_grid(record):
    t, dtheta, _ = record
    st = clean_stamps(t + 1e-4, dtheta, np.arange(1, 201), "f row", nominal_dt_s=0.01,
                      grid_start_s=100.0)
    assert np.allclose(st.t_s, t, atol=1e-12)
    assert st.actions["interval_source"] == "declared"
    assert st.actions["jitter_max_s"] == pytest.approx(1e-4, rel=1e-6)


def test_a_nan_stamp_is_refused_even_outside_the_window(tmp_path, record):
    t, dtheta, dv = record
    t = t.copy()
    t[10] = np.nan
    path = _csv(tmp_path / "n.csv", t, dtheta, dv)
    with pytest.raises(InputError, match=r"n\.csv line 12: column t holds"):
        _read(path, start_s=101.0)
    st_t = 100.0 + 0.01 * np.arange(1, 201)
    with pytest.raises(InputError, match="--jitter-tolerance must be > 0"):
        clean_stamps(st_t, dtheta, np.arange(1, 201), "f row", jitter_tolerance=0)
