"""`sins-testbed allan` end to end, grade files in every filter, and one-line bad input."""

import json
from dataclasses import asdict

import numpy as np
import pandas as pd
import pytest

from sinsalign import sensors
from sinsalign.errors import InputError
from sinsalign.io import ImuRecord, write_table
from sinsalign.profiles import static_base
from sinsalign.sensors.grade_file import read_grade, write_grade
from sinsalign.strapdown import increments_from_trajectory
from testbed.cli import main

from test_cli_align import _run
from test_cli_transfer import run_dir  # noqa: F401  (the 20 s fly run fixture)

LAT_DEG = 34.0
#: White noise only: what a 120 s record can identify, and what the fit must find.
GRADE = sensors.GRADES["tactical"].scaled(
    gyro_bias_instability_dph=0.0, rrw_dph_rth=0.0, accel_bias_instability_ug=0.0,
    gyro_quant_rad=0.0, accel_quant_mps=0.0)


@pytest.fixture(scope="module")
def static_imu(tmp_path_factory):
    """A 120 s, 100 Hz static record of a tactical IMU's white noise and biases."""
    truth = static_base(np.radians(LAT_DEG), np.radians(108.0), 400.0,
                        np.radians((1.0, -2.0, 30.0)), 120.0, 100.0)
    t, dth, dv = increments_from_trajectory(truth)
    errors = sensors.ImuErrors.biases_only(np.array([1.0, -1.0, 0.5]) * sensors.grades.DPH,
                                           np.array([100.0, -50.0, 30.0]) * sensors.grades.UG)
    dth, dv = sensors.corrupt(t, dth, dv, errors, GRADE, np.random.default_rng(7))
    path = tmp_path_factory.mktemp("imu") / "static.parquet"
    write_table(ImuRecord(t, dth, dv).to_frame(), path)
    return path


@pytest.fixture(scope="module")
def allan_out(static_imu, tmp_path_factory):
    out = tmp_path_factory.mktemp("allan") / "a"
    assert main(["allan", str(static_imu), "--out", str(out)]) == 0
    return out


def test_allan_writes_its_files(allan_out):
    s = json.loads((allan_out / "summary.json").read_text())
    assert s["n_samples"] == 12000 and s["duration_s"] == pytest.approx(120.0)
    table = pd.read_parquet(allan_out / "allan.parquet")
    assert {"tau_s", "dof", "gyro_z_adev_rad_s", "gyro_z_lo_rad_s", "accel_y_hi_mps2"} <= set(table)
    assert np.all(table["gyro_x_lo_rad_s"] < table["gyro_x_adev_rad_s"])
    png = (allan_out / "allan.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
    assert json.loads((allan_out / "manifest.json").read_text())["command"] == "allan"


def test_allan_finds_the_white_noise_and_says_what_it_cannot(allan_out):
    s = json.loads((allan_out / "summary.json").read_text())
    for axis in "xyz":
        gyro, accel = s["noise"][f"gyro_{axis}"], s["noise"][f"accel_{axis}"]
        # 12000 samples: read at 3 samples, 1 % standard deviation (the intervals' coverage
        # is tested over many seeds in test_allan.py).
        assert gyro["arw_deg_rth"]["value"] == pytest.approx(GRADE.arw_deg_rth, rel=0.04)
        assert accel["vrw_mps_rth"]["value"] == pytest.approx(GRADE.vrw_mps_rts * 60.0, rel=0.04)
        for key in ("bias_instability_dph", "rrw_dph_rth"):
            assert gyro[key]["value"] is None
            assert gyro[key]["note"] == "not identifiable in a record of 120 s"


def test_the_printed_summary_says_what_is_not_identifiable(allan_out):
    from testbed.commands.allan import summary_lines

    lines = summary_lines(json.loads((allan_out / "summary.json").read_text()))
    assert len(lines) == 8
    rrw = next(line for line in lines if "rrw_dph_rth" in line)
    assert rrw.startswith("gyro  rrw_dph_rth") and "not identifiable in a record of 120 s" in rrw
    arw = next(line for line in lines if "arw_deg_rth" in line)
    assert all(f"{axis} 0.09" in arw or f"{axis} 0.1" in arw for axis in "xyz"), arw


def test_the_grade_file_round_trips_and_takes_the_rest_from_the_base(allan_out):
    s = json.loads((allan_out / "summary.json").read_text())
    grade = read_grade(allan_out / "grade.toml")
    assert asdict(grade) == s["grade_fields"]           # exactly: floats written by repr
    assert grade.arw_deg_rth == pytest.approx(GRADE.arw_deg_rth, rel=0.03)
    assert grade.vrw_ug_rthz == pytest.approx(GRADE.vrw_ug_rthz, rel=0.03)
    base = sensors.GRADES["tactical"]
    assert grade.gyro_bias_dph == base.gyro_bias_dph
    assert grade.gyro_bias_instability_dph == base.gyro_bias_instability_dph
    assert "not identifiable in a record of 120 s" in (allan_out / "grade.toml").read_text()


def test_align_takes_the_grade_file(allan_out, static_imu, tmp_path, capsys):
    args = ["align", str(static_imu), "--lat-deg", str(LAT_DEG), "--lon-deg", "108",
            "--h-m", "400", "--method", "kf"]
    code, _, err = _run(capsys, *args, "--grade", str(allan_out / "grade.toml"),
                        "--out", str(tmp_path / "f"))
    assert code == 0, err
    # A file with a preset's values aligns exactly as the preset does.
    write_grade(sensors.GRADES["tactical"], tmp_path / "tactical.toml")
    assert main([*args, "--grade", str(tmp_path / "tactical.toml"), "--out",
                 str(tmp_path / "p")]) == 0
    assert main([*args, "--grade", "tactical", "--out", str(tmp_path / "n")]) == 0
    by_file, by_name = (json.loads((tmp_path / d / "summary.json").read_text())
                        for d in ("p", "n"))
    for key in ("yaw_deg", "sigma_phi_arcmin", "gyro_bias_dph", "mean_nis"):
        assert by_file[key] == by_name[key], key


def test_transfer_takes_grade_files(allan_out, run_dir, tmp_path, capsys):  # noqa: F811
    args = ["transfer", str(run_dir), "--scheme", "velocity+attitude", "--filter-period-s", "0.2"]
    code, _, err = _run(capsys, *args, "--grade", str(allan_out / "grade.toml"),
                        "--out", str(tmp_path / "f"))
    assert code == 0, err
    write_grade(sensors.GRADES["tactical"], tmp_path / "tactical.toml")
    write_grade(sensors.GRADES["navigation"], tmp_path / "navigation.toml")
    assert main([*args, "--grade", str(tmp_path / "tactical.toml"), "--master-grade",
                 str(tmp_path / "navigation.toml"), "--out", str(tmp_path / "p")]) == 0
    assert main([*args, "--grade", "tactical", "--out", str(tmp_path / "n")]) == 0
    by_file, by_name = (json.loads((tmp_path / d / "summary.json").read_text())
                        for d in ("p", "n"))
    assert by_file["mu_arcmin"] == by_name["mu_arcmin"]
    assert by_file["sigma_mu_arcmin"] == by_name["sigma_mu_arcmin"]


def _bad_record(static_imu, kind, tmp_path):
    df = pd.read_parquet(static_imu)
    if kind == "short":
        df = df.iloc[:999]
    elif kind == "nan":
        df.loc[500, "dv_x_mps"] = np.nan
    elif kind == "stamps":
        df.loc[700:, "t_s"] += 0.004
    elif kind == "dead channel":
        df["dtheta_y_rad"] = 1e-6
    path = tmp_path / "bad.csv"
    df.to_csv(path, index=False)
    return path


@pytest.mark.parametrize("kind, message", [
    ("short", "has 999 samples; the Allan deviation needs at least 1000"),
    ("nan", "dv_x_mps has NaN or infinite values (1 rows, first at row 500)"),
    ("stamps", "stamps are not uniform at row 700"),
    ("dead channel", "gyro_y has no noise to analyse"),
])
def test_bad_records_are_one_line(static_imu, tmp_path, capsys, kind, message):
    path = _bad_record(static_imu, kind, tmp_path)
    code, _, err = _run(capsys, "allan", str(path), "--out", str(tmp_path / "o"))
    assert code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize("text, message", [
    ("arw_deg_rth = 0.1\n", "lacks gyro_bias_dph"),
    ('base = "tactical"\narw_deg_rth = "big"\n', "arw_deg_rth must be a number"),
    ('base = "tactical"\narw_deg_rth = -1.0\n', "arw_deg_rth must be finite and >= 0"),
    ('base = "tactical"\narw_deg = 0.1\n', "unknown key(s) arw_deg"),
    ('base = "consumer"\n', "base must be one of"),
    ("arw_deg_rth = \n", "is not valid TOML"),
])
def test_bad_grade_files_are_one_line(static_imu, tmp_path, capsys, text, message):
    path = tmp_path / "g.toml"
    path.write_text(text)
    code, _, err = _run(capsys, "align", str(static_imu), "--lat-deg", "34", "--method", "kf",
                        "--grade", str(path), "--out", str(tmp_path / "o"))
    assert code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_a_partial_grade_file_takes_the_rest_from_its_base(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('base = "mems"\narw_deg_rth = 0.05\n')
    grade = sensors.get_grade(str(path))
    assert grade == sensors.GRADES["mems"].scaled(name="mine", arw_deg_rth=0.05)
    with pytest.raises(InputError, match="does not exist"):
        sensors.get_grade(str(tmp_path / "none.toml"))


def test_scenarios_and_static_campaign_runs_take_grade_files(tmp_path):
    from aircraft_scenarios.sensors import Sensors
    from testbed.campaigns.kinds.static import StaticParams, run_static

    path = tmp_path / "mems.toml"
    write_grade(sensors.GRADES["mems"], path)
    assert Sensors(slave_grade=str(path)).slave_grade == str(path)
    by_file, by_name = (run_static(StaticParams(method="coarse", grade=g, duration_s=30.0),
                                   np.random.default_rng(4)).metrics
                        for g in (str(path), "mems"))
    assert pd.Series(by_file).equals(pd.Series(by_name))    # NaN (not computed) alike


def test_the_vendored_laser_gyro_record(tmp_path):
    """The real record (tests/data/lasergyro.imu, PSINS): the van's motion dominates the gyro
    curves up to about 100 s, and allan says so rather than reading it as sensor noise; its
    grade file drives the Kalman alignment."""
    from pathlib import Path

    from sinsalign.formats import read_record

    record = Path(__file__).resolve().parents[2] / "data" / "lasergyro.imu"
    path = tmp_path / "lg.parquet"
    write_table(read_record(record, "psins-imu").imu.to_frame(), path)
    out = tmp_path / "allan"
    assert main(["allan", str(path), "--base-grade", "navigation", "--out", str(out)]) == 0
    noise = json.loads((out / "summary.json").read_text())["noise"]
    for axis in "xy":
        c = noise[f"gyro_{axis}"]["bias_instability_dph"]
        assert c["value"] is None and "the model does not fit the record" in c["note"], c
    assert main(["align", str(path), "--lat-deg", "34.246048", "--lon-deg", "108.909664",
                 "--h-m", "380", "--method", "kf", "--grade", str(out / "grade.toml"),
                 "--out", str(tmp_path / "kf")]) == 0
    summary = json.loads((tmp_path / "kf" / "summary.json").read_text())
    assert summary["grade"] == str(out / "grade.toml")
