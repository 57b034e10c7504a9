"""`sins-testbed align`: --segment auto, --report, align.png, --truth; honest sigmas where
heading cannot be found (a tactical grade) and a NIS near 3 on quantised counts."""

import json

import numpy as np
import pandas as pd
import pytest

from sinsalign import sensors
from sinsalign.io import ImuRecord, write_table
from sinsalign.profiles import static_base
from sinsalign.strapdown import increments_from_trajectory
from testbed.cli import main

LAT_DEG, LON_DEG, H_M = 34.0, 108.0, 400.0
ATT_DEG = (1.0, -2.0, 30.0)
SITE = ["--lat-deg", str(LAT_DEG), "--lon-deg", str(LON_DEG), "--h-m", str(H_M)]


def _record(duration_s, grade, seed):
    truth = static_base(np.radians(LAT_DEG), np.radians(LON_DEG), H_M, np.radians(ATT_DEG),
                        duration_s, 100.0)
    t, dth, dv = increments_from_trajectory(truth)
    rng = np.random.default_rng(seed)
    dth, dv = sensors.corrupt(t, dth, dv, grade.draw(rng), grade, rng)
    return truth, ImuRecord(t, dth, dv)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("align")
    truth, imu = _record(200.0, sensors.GRADES["navigation"], 5)
    write_table(imu.to_frame(), d / "imu.parquet")
    write_table(truth.to_frame(), d / "truth.parquet")
    return d


def _summary(out):
    return json.loads((out / "summary.json").read_text())


def _tilt_errors_arcmin(summary):
    return np.array([summary["pitch_deg"] - ATT_DEG[0], summary["roll_deg"] - ATT_DEG[1]]) * 60


def test_report_puts_every_method_side_by_side(files, capsys):
    out = files / "report"
    assert main(["align", str(files / "imu.parquet"), *SITE, "--method", "kf", "--report",
                 "--truth", str(files / "truth.parquet"), "--out", str(out)]) == 0
    s = _summary(out)
    assert list(s["methods"]) == ["coarse", "pi", "kf", "kf_first_half", "kf_second_half"]
    for name, m in s["methods"].items():
        # Each method's tilt and heading inside 3 sigma of the truth (yaw 30 deg).
        err = np.r_[_tilt_errors_arcmin(m), (m["yaw_deg"] - ATT_DEG[2]) * 60]
        sigma = np.array(m["sigma_phi_arcmin"])
        assert np.all(np.abs(err) < 3 * sigma + 1e-3), (name, err, sigma)
    assert set(s["agreement"]["pi-kf"]) == {"diff_arcmin", "sigma_arcmin", "z", "agree"}
    html = (out / "align_report.html").read_text()
    assert "<svg" in html and html.count("<tr>") == 6
    pdf = (out / "align_report.pdf").read_bytes()
    assert pdf.startswith(b"%PDF") and pdf.count(b"/Type /Page\n") + pdf.count(b"/Type /Page ") \
        + pdf.count(b"/Type /Page>") >= 1 and b"/Subtype /Image" not in pdf
    assert (out / "align.png").stat().st_size > 10_000
    capsys.readouterr()


@pytest.mark.parametrize("method", ["coarse", "pi"])
def test_batch_methods_write_their_history_and_picture(files, capsys, method):
    out = files / method
    assert main(["align", str(files / "imu.parquet"), *SITE, "--method", method,
                 "--out", str(out)]) == 0
    hist = pd.read_parquet(out / f"{method}_history.parquet")
    assert len(hist) >= 10 and hist["t_s"].iloc[-1] == pytest.approx(200.0)
    assert (out / "align.png").exists() and (out / "attitude.parquet").exists()
    capsys.readouterr()


def test_truth_not_covering_the_record_is_one_line(files, tmp_path, capsys):
    truth = pd.read_parquet(files / "truth.parquet").iloc[:5000]
    truth.to_parquet(tmp_path / "short.parquet", index=False)
    code = main(["align", str(files / "imu.parquet"), *SITE, "--method", "coarse", "--truth",
                 str(tmp_path / "short.parquet"), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "the truth covers 0 to 49.99 s" in err and err.count("\n") == 1


def test_segment_auto_says_which_part_it_used(tmp_path, capsys):
    # A turn of 2 deg/s for 15 s and back between 60 and 90 s; static again after it.
    _, imu = _record(400.0, sensors.GRADES["navigation"], 2)
    for a, rate in ((60.0, 2.0), (75.0, -2.0)):
        k = (imu.t > a) & (imu.t <= a + 15.0)
        imu.dtheta[k, 2] += np.radians(rate) * imu.dt[k]
    write_table(imu.to_frame(), tmp_path / "imu.parquet")
    assert main(["align", str(tmp_path / "imu.parquet"), *SITE, "--method", "kf",
                 "--segment", "auto", "--out", str(tmp_path / "o")]) == 0
    printed = capsys.readouterr().out
    seg = _summary(tmp_path / "o")["segment"]
    assert seg["mode"] == "auto" and 90.0 <= seg["t_start_s"] <= 92.0
    assert seg["t_end_s"] == pytest.approx(400.0)
    assert f"aligned on the stationary segment {seg['t_start_s']:.2f} to 400.00 s" in printed
    s = _summary(tmp_path / "o")
    assert s["t_start_s"] == pytest.approx(seg["t_start_s"], abs=0.02)
    assert np.all(np.abs(_tilt_errors_arcmin(s)) < 3 * np.array(s["sigma_phi_arcmin"][:2]))


def test_tactical_heading_has_no_sigma_and_its_tilts_are_honest(tmp_path, capsys):
    # A 10 deg/h gyro: the heading limit is 46 deg. This seed's coarse heading is 163 deg
    # off; the filter used to claim 51 arcmin there. Now: no heading sigma, a note, and the
    # tilts (prior widened to the i0 start's own sigma) inside 3 sigma.
    _, imu = _record(300.0, sensors.GRADES["tactical"], 5)
    write_table(imu.to_frame(), tmp_path / "imu.parquet")
    assert main(["align", str(tmp_path / "imu.parquet"), *SITE, "--method", "kf", "--grade",
                 "tactical", "--out", str(tmp_path / "o")]) == 0
    printed = capsys.readouterr().out
    s = _summary(tmp_path / "o")
    assert s["sigma_phi_arcmin"][2] is None and not s["heading_determinable"]
    assert "heading not determinable" in printed
    assert abs(((s["yaw_deg"] - ATT_DEG[2] + 180) % 360) - 180) > 90
    assert np.all(np.abs(_tilt_errors_arcmin(s)) < 3 * np.array(s["sigma_phi_arcmin"][:2]))


def test_quantised_counts_keep_the_nis_near_three(tmp_path, capsys):
    # Velocity counts of 1e-4 m/s (ten times the grade's quantum): the record's own quantum
    # goes into R. With the grade's, the mean NIS was 8.2. Not the chi-square band of white
    # innovations (+-3 %): the quantisation error is not white at the filter period (lag-1
    # correlation up to 0.35 measured at 1e-3 m/s), so within 5 % of 3 (measured 3.11).
    grade = sensors.GRADES["navigation"].scaled(accel_quant_mps=1e-4)
    _, imu = _record(300.0, grade, 1)
    write_table(imu.to_frame(), tmp_path / "imu.parquet")
    assert main(["align", str(tmp_path / "imu.parquet"), *SITE, "--method", "kf",
                 "--out", str(tmp_path / "o")]) == 0
    s = _summary(tmp_path / "o")
    assert s["accel_quantum_mps"] == pytest.approx(1e-4, rel=1e-6)
    assert s["mean_nis"] == pytest.approx(3.0, rel=0.05)
    capsys.readouterr()


def test_a_shaking_base_is_filtered_on_the_mean_velocity(tmp_path, capsys):
    # A base that shakes as the recorded laser-gyro van does: level velocity jitter white
    # per sample (1.1 mm/s; its 0.1 s means 0.35 mm/s), a vertical suspension-like sway
    # of 1 mm/s between 2 and 3 Hz (its 0.1 s means keep most of it), velocity counts of
    # 1.2e-3 m/s. The sampled velocity with an isotropic R gave a mean NIS of 3.8 to 4.0
    # on that record; the step's mean velocity with its noise measured per axis gives 3
    # within 5 %.
    grade = sensors.GRADES["navigation"]
    truth = static_base(np.radians(LAT_DEG), np.radians(LON_DEG), H_M, np.radians(ATT_DEG),
                        300.0, 100.0)
    t, dth, dv = increments_from_trajectory(truth)
    rng = np.random.default_rng(4)
    jitter = np.zeros((len(t), 3))
    jitter[:, :2] = rng.normal(0.0, 1.1e-3, (len(t), 2))
    for f_hz, phase in zip(np.linspace(2.0, 3.0, 8), rng.uniform(0, 2 * np.pi, 8)):
        jitter[:, 2] += 0.5e-3 * np.sin(2 * np.pi * f_hz * t + phase)
    dv += np.diff(jitter @ truth.C_bn[0], axis=0, prepend=np.zeros((1, 3)))
    dth, dv = sensors.corrupt(t, dth, dv, grade.draw(rng), grade.scaled(accel_quant_mps=1.2e-3),
                              rng)
    write_table(ImuRecord(t, dth, dv).to_frame(), tmp_path / "imu.parquet")
    assert main(["align", str(tmp_path / "imu.parquet"), *SITE, "--method", "kf",
                 "--out", str(tmp_path / "o")]) == 0
    s = _summary(tmp_path / "o")
    assert s["measurement"] == "average"
    noise = np.array(s["measurement_noise_mps"])
    assert noise[2] > 2 * noise[0]
    # Measured 3.08 (the sampled velocity with the jitter's isotropic R: 2.79).
    assert s["mean_nis"] == pytest.approx(3.0, rel=0.05)
    capsys.readouterr()
