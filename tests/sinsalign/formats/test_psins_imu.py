"""PSINS .imu: counts and scales read back to the increments to one count."""

import numpy as np
import pytest

from sinsalign.errors import InputError
from sinsalign.formats import ImportOptions, read_record
from writers import write_psins_imu


def test_counts_and_scales_round_trip_to_one_count(tmp_path, static_increments):
    dtheta, dv = static_increments()
    path = tmp_path / "r.imu"
    counts, q = write_psins_imu(path, dtheta, dv, scales=(0.1, 0.2, 0.1, 125, 100, 125),
                                dt_s=0.01, t0_s=5.0)
    rec = read_record(path, "psins-imu")
    # Each increment is its count times its scale, exactly (to float rounding) ...
    assert np.allclose(rec.imu.dtheta, counts[:, :3] * q[:3], rtol=1e-14, atol=0)
    assert np.allclose(rec.imu.dv, counts[:, 3:] * q[3:], rtol=1e-14, atol=0)
    # ... and, the remainder carried, every running sum is within one count of the truth.
    err_theta = np.cumsum(rec.imu.dtheta, 0) - np.cumsum(dtheta, 0)
    err_v = np.cumsum(rec.imu.dv, 0) - np.cumsum(dv, 0)
    assert np.all(np.abs(err_theta) <= q[:3] * (1 + 1e-9))
    assert np.all(np.abs(err_v) <= q[3:] * (1 + 1e-9))
    assert np.allclose(rec.imu.t, 5.0 + 0.01 * np.arange(1, len(dtheta) + 1), atol=1e-12)
    quant = rec.info["hygiene"]["gyro_quantisation"]
    assert np.allclose(quant["quantum"], q[:3], rtol=1e-12)
    assert np.allclose(quant["noise_rts"], q[:3] / np.sqrt(12 * 0.01), rtol=1e-12)
    assert rec.info["site"] == {"lat_deg": 34.0, "lon_deg": 108.0, "h_m": 380.0}
    assert rec.info["initial"]["heading_deg"] == 90.0


def test_jitter_column_within_tolerance_keeps_the_nominal_grid(tmp_path, static_increments):
    dtheta, dv = static_increments(n=500)
    rng = np.random.default_rng(3)
    offsets_us = rng.integers(-800, 801, len(dtheta))          # within +-0.08 intervals
    jitter = np.diff(np.r_[0, offsets_us])                      # the column holds increments
    path = tmp_path / "j.imu"
    write_psins_imu(path, dtheta, dv, jitter_us=jitter)
    rec = read_record(path, "psins-imu")
    assert np.allclose(rec.imu.t, 0.01 * np.arange(1, 501), atol=1e-12)
    stamps = rec.info["hygiene"]["stamps"]
    assert stamps["jitter_max_s"] == pytest.approx(np.abs(offsets_us).max() * 1e-6, abs=1e-12)
    assert stamps["jitter_rms_s"] == pytest.approx(np.sqrt(np.mean((offsets_us * 1e-6) ** 2)),
                                                   rel=1e-9)
    assert rec.info["conversions"]["jitter_column"] is True


def test_jitter_beyond_tolerance_names_the_line(tmp_path, static_increments):
    dtheta, dv = static_increments(n=100)
    jitter = np.zeros(100, dtype=int)
    jitter[40] = 4000                  # sample 41 is 0.4 intervals late, and the rest after it
    jitter[41] = -4000
    path = tmp_path / "j.imu"
    write_psins_imu(path, dtheta, dv, jitter_us=jitter, comment_lines=3)
    # 3 comment lines, 3 header lines, 1 blank: sample 41 is on line 48.
    with pytest.raises(InputError, match=r"j\.imu line 48: the stamp is 0\.004 s off"):
        read_record(path, "psins-imu")
    rec = read_record(path, "psins-imu", ImportOptions(jitter_tolerance=0.5))
    assert rec.info["hygiene"]["stamps"]["jitter_max_s"] == pytest.approx(0.004)


def test_a_count_that_is_not_whole_and_a_short_line_are_refused(tmp_path, static_increments):
    dtheta, dv = static_increments(n=20)
    path = tmp_path / "c.imu"
    write_psins_imu(path, dtheta, dv, comment_lines=1)
    lines = path.read_text().splitlines()
    lines[9] = "1 2 3 4 5 6.5"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match=r"c\.imu line 10: a count that is not a whole number"):
        read_record(path, "psins-imu")
    lines[9] = "1 2 3 4 5"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match=r"c\.imu line 10: 5 columns"):
        read_record(path, "psins-imu")
