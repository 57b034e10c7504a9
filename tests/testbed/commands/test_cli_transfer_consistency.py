"""`sins-testbed transfer` on data that do not follow the master: one line naming the cause,
exit 2, nothing written; with --accept-inconsistent the run is written and says why."""

import json
import shutil

import numpy as np
import pandas as pd
import pytest

import testbed.flight.simulate
from aircraft_scenarios import apply_overrides, load_scenario
from sinsalign.units import DEG
from testbed.cli import main
from testbed.commands import fly
from testbed.synth.run import synthetic_flight

SCHEME = ["--scheme", "velocity+attitude", "--filter-period-s", "0.1"]


@pytest.fixture(scope="module")
def fly_run(tmp_path_factory):
    """A 20 s wing-rock run directory (lever arm 5, 0, 0 m) on an analytic flight."""
    spec = apply_overrides(load_scenario("wing-rock"), ["duration_s=20"])
    flight = synthetic_flight(duration_s=20.0, rate_hz=spec.rate_hz, rock_deg=20.0)
    flight.attrs["jsbsim_version"] = "synthetic"
    out = tmp_path_factory.mktemp("fly") / "run"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(testbed.flight.simulate, "fly_truth", lambda s, progress=None: flight)
        fly.run_fly(spec, out)
    return out


def _degrees(df):
    for a in "xyz":
        df[f"dtheta_{a}_rad"] /= DEG
    return df


def _swapped(df):
    """x and y columns of both sensor triads swapped."""
    for q, unit in (("dtheta", "rad"), ("dv", "mps")):
        x, y = f"{q}_x_{unit}", f"{q}_y_{unit}"
        df[[x, y]] = df[[y, x]].to_numpy()
    return df


def _late(df):
    """Each stamp carries what the slave measured 0.5 s before."""
    k = int(round(0.5 / np.median(np.diff(df["t_s"]))))
    data = df.drop(columns="t_s").to_numpy()
    out = df.iloc[k:].copy()
    out.loc[:, out.columns != "t_s"] = data[:-k]
    return out


CASES = {
    "degrees": (_degrees, "5,0,0",
                "slave angle increments in degrees, not radians (slave rates 57.3x"),
    "swapped": (_swapped, "5,0,0", "swapped or sign-flipped axes: slave x, y, z follow "
                                   "master +y, +x, +z"),
    "lever-sign": (None, "-5,0,0", "lever arm of the wrong sign"),
    "late": (_late, "5,0,0", "time offset: the slave's data lag the master's by 0.50 s"),
}


def _files(run_dir, tmp_path, case):
    corrupt, lever, _ = CASES[case]
    slave = run_dir / "imu_slave.parquet"
    if corrupt is not None:
        slave = tmp_path / "slave.parquet"
        corrupt(pd.read_parquet(run_dir / "imu_slave.parquet")).to_parquet(slave)
    return ["--master-nav", str(run_dir / "nav_master.parquet"),
            "--master-imu", str(run_dir / "imu_master.parquet"), "--slave-imu", str(slave),
            f"--lever-arm-m={lever}"]


def _run(capsys, *argv):
    code = main(["transfer", *argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.parametrize("case", list(CASES))
def test_inconsistent_files_stop_with_the_cause_in_one_line(fly_run, tmp_path, capsys, case):
    out = tmp_path / "t"
    code, _, err = _run(capsys, *_files(fly_run, tmp_path, case), *SCHEME, "--out", str(out))
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert f"inconsistent transfer alignment: {CASES[case][2]}" in err, err
    assert "--accept-inconsistent" in err and not out.exists()


@pytest.mark.parametrize("case", list(CASES))
def test_accept_inconsistent_writes_the_run_and_says_why(fly_run, tmp_path, capsys, case):
    out = tmp_path / "t"
    code, stdout, err = _run(capsys, *_files(fly_run, tmp_path, case), *SCHEME,
                             "--accept-inconsistent", "--out", str(out))
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["consistent"] is False and s["consistency_reason"].startswith(CASES[case][2])
    assert s["nis_window_ratio_median"] > s["nis_ratio_bound"]
    assert '"consistent": false' in stdout and s["consistency_reason"] in stdout
    man = json.loads((out / "manifest.json").read_text())
    assert man["inputs"]["accept_inconsistent"] is True


def test_fly_run_directory_goes_through_the_same_check(fly_run, tmp_path, capsys):
    code, _, err = _run(capsys, str(fly_run), *SCHEME, "--out", str(tmp_path / "ok"))
    assert code == 0, err
    s = json.loads((tmp_path / "ok" / "summary.json").read_text())
    assert s["consistent"] is True and "consistency_reason" not in s
    assert s["nis_window_ratio_max"] < s["nis_ratio_bound"]
    bad = tmp_path / "bad"
    shutil.copytree(fly_run, bad)
    _degrees(pd.read_parquet(bad / "imu_slave.parquet")).to_parquet(bad / "imu_slave.parquet")
    code, _, err = _run(capsys, str(bad), *SCHEME, "--out", str(tmp_path / "t"))
    assert code == 2 and err.count("\n") == 1, err
    assert "slave angle increments in degrees" in err
