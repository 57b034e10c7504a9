"""`sins-testbed align` end to end: a good record aligns; every bad input is one line, exit 2."""

import json

import numpy as np
import pandas as pd
import pytest
from scipy.stats import chi2

from sinsalign import sensors
from sinsalign.io import ImuRecord, write_table
from sinsalign.profiles import static_base
from sinsalign.units import DPH, UG
from sinsalign.strapdown import increments_from_trajectory
from testbed.cli import main

LAT_DEG = 34.0
ATT_DEG = (1.0, -2.0, 30.0)


@pytest.fixture(scope="module")
def imu_frame():
    truth = static_base(np.radians(LAT_DEG), np.radians(108.0), 400.0, np.radians(ATT_DEG),
                        120.0, 100.0)
    t, dth, dv = increments_from_trajectory(truth)
    errors = sensors.ImuErrors.biases_only(np.array([0.01, -0.01, 0.01]) * DPH,
                                           np.array([50.0, -50.0, 30.0]) * UG)
    dth, dv = sensors.corrupt(t, dth, dv, errors, sensors.GRADES["navigation"],
                              np.random.default_rng(5))
    return ImuRecord(t, dth, dv).to_frame()


def _nis_band(out_dir):
    """The chi-square 95 % band of the mean NIS of ``out_dir``'s Kalman run.

    An honest filter's innovations are white: the NIS of its m epochs (3 velocity
    components each) sum to a chi-square of 3m degrees of freedom.
    """
    m = len(pd.read_parquet(out_dir / "kf_history.parquet"))
    return chi2.ppf([0.025, 0.975], 3 * m) / m


def _run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.parametrize("method", ["coarse", "pi", "kf"])
def test_align_writes_summary_with_attitude_at_last_sample(tmp_path, capsys, imu_frame, method):
    path = tmp_path / "imu.parquet"
    write_table(imu_frame, path)
    out = tmp_path / method
    code, _, err = _run(capsys, "align", str(path), "--lat-deg", str(LAT_DEG), "--lon-deg", "108",
                        "--h-m", "400", "--method", method, "--out", str(out))
    assert code == 0, err
    summary = json.loads((out / "summary.json").read_text())
    # Horizontal attitude to well under an arcminute, heading to a few arcminutes
    # (the east gyro bias limit is 2.8 arcmin here) after 120 s.
    assert summary["pitch_deg"] == pytest.approx(ATT_DEG[0], abs=1 / 60)
    assert summary["roll_deg"] == pytest.approx(ATT_DEG[1], abs=1 / 60)
    assert summary["yaw_deg"] == pytest.approx(ATT_DEG[2], abs=0.2)
    assert (out / "manifest.json").exists()
    if method == "kf":
        assert len(summary["sigma_phi_arcmin"]) == 3
        assert len(pd.read_parquet(out / "kf_history.parquet")) > 100


def _bad(imu_frame, kind, tmp_path):
    df = imu_frame.copy()
    if kind == "missing column":
        df = df.drop(columns="dv_y_mps")
    elif kind == "nan":
        df.loc[10, "dtheta_z_rad"] = np.nan
    elif kind == "non-increasing time":
        df.loc[20, "t_s"] = df.loc[18, "t_s"]
    elif kind == "degrees in rad column":
        for c in ("dtheta_x_rad", "dtheta_y_rad", "dtheta_z_rad"):
            df[c] = np.degrees(df[c])
    elif kind == "empty":
        df = df.iloc[:0]
    path = tmp_path / "bad.csv"
    df.to_csv(path, index=False)
    return path


@pytest.mark.parametrize("kind, message", [
    ("missing column", "lacks column(s) dv_y_mps"),
    ("nan", "dtheta_z_rad has NaN"),
    ("non-increasing time", "t_s does not increase at row 20"),
    ("degrees in rad column", "record is not static: mean angular rate"),
    ("empty", "has no rows"),
])
def test_bad_imu_records(tmp_path, capsys, imu_frame, kind, message):
    path = _bad(imu_frame, kind, tmp_path)
    code, _, err = _run(capsys, "align", str(path), "--lat-deg", "34", "--method", "kf",
                        "--out", str(tmp_path / "o"))
    assert code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize("args, message", [
    (["--lat-deg", "95"], "beyond +-90"),
    (["--lat-deg", "89.5"], "too close to the pole"),
    (["--lat-deg", "34", "--method", "magic"], "invalid choice: 'magic'"),
    (["--lat-deg", "34", "--grade", "consumer"], "invalid choice: 'consumer'"),
    (["--lat-deg", "34", "--filter-period-s", "0.001"], "shorter than the IMU interval"),
    (["--lat-deg", "nan"], "--lat-deg must be a finite number"),
])
def test_bad_arguments(tmp_path, capsys, imu_frame, args, message):
    path = tmp_path / "imu.parquet"
    write_table(imu_frame, path)
    if "--method" not in args:
        args = args + ["--method", "kf"]
    code, _, err = _run(capsys, "align", str(path), *args, "--out", str(tmp_path / "o"))
    assert code == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_unreadable_file(tmp_path, capsys):
    path = tmp_path / "imu.parquet"
    path.write_text("garbage")
    code, _, err = _run(capsys, "align", str(path), "--lat-deg", "34", "--method", "coarse",
                        "--out", str(tmp_path / "o"))
    assert code == 2 and "unreadable" in err and err.count("\n") == 1


def test_base_motion_is_estimated_only_where_there_is_some(tmp_path, capsys, imu_frame):
    # A quiet record: the estimate is negligible (VRW's own share removed); adding 1 mm/s
    # rms of vibration velocity per axis (17, 23, 29 Hz) raises it to about that.
    path = tmp_path / "imu.parquet"
    write_table(imu_frame, path)
    args = ["--lat-deg", str(LAT_DEG), "--lon-deg", "108", "--h-m", "400", "--method", "kf"]
    assert main(["align", str(path), *args, "--out", str(tmp_path / "q")]) == 0
    quiet = json.loads((tmp_path / "q" / "summary.json").read_text())
    lo, hi = _nis_band(tmp_path / "q")
    assert quiet["base_motion_mps"] < 1e-5 and lo <= quiet["mean_nis"] <= hi, (quiet, lo, hi)
    shaken = imu_frame.copy()
    t = shaken["t_s"].to_numpy()
    for axis, f_hz in zip("xyz", (23.0, 17.0, 29.0)):
        v = 1e-3 * np.sqrt(2) * np.sin(2 * np.pi * f_hz * t)
        shaken[f"dv_{axis}_mps"] += np.diff(v, prepend=0.0)
    write_table(shaken, path)
    assert main(["align", str(path), *args, "--out", str(tmp_path / "s")]) == 0
    loud = json.loads((tmp_path / "s" / "summary.json").read_text())
    # The 0.2 s moving average keeps only a few per cent of these tones.
    assert loud["base_motion_mps"] == pytest.approx(1e-3, rel=0.05)
    lo, hi = _nis_band(tmp_path / "s")
    assert lo <= loud["mean_nis"] <= hi, (loud["mean_nis"], lo, hi)
    capsys.readouterr()
