"""`sins-testbed fly` and `list` end to end, with JSBSim itself."""

import json

import pandas as pd
import pytest

from testbed.cli import main


def test_list_shows_builtins_aircraft_and_grades(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for word in ("wing-rock", "taxi", "parked", "737", "c172p", "navigation", "tactical", "mems"):
        assert word in out


@pytest.mark.slow
def test_fly_short_level_flight_writes_the_run_directory(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(["fly", "level", "--out", str(out), "--set", "duration_s=4",
                 "--set", "sensors.seed=11"])
    assert code == 0, capsys.readouterr().err
    for name in ("truth_master.parquet", "truth_slave.parquet", "imu_master.parquet",
                 "imu_slave.parquet", "nav_master.parquet", "manifest.json", "flight.png"):
        assert (out / name).exists(), name
    imu = pd.read_parquet(out / "imu_master.parquet")
    truth = pd.read_parquet(out / "truth_master.parquet")
    # 4 s at 200 Hz: 800 increments between 801 truth samples; 200 m/s heading east.
    assert len(imu) == 800 and len(truth) == 801
    assert truth["ve_mps"].mean() == pytest.approx(200.0, abs=2.0)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["inputs"]["scenario"]["sensors"]["seed"] == 11


@pytest.mark.parametrize("argv, message", [
    (["fly", "nosuch"], "neither a file nor a built-in scenario"),
    (["fly", "wing-rock", "--set", "wing_rock.frequency_hz=2"], "wing_rock.frequency_hz"),
    (["fly", "level", "--set", "duration_s=-1"], "duration_s"),
    (["fly", "level", "--set", "aircraft=f99"], "aircraft: 'f99'"),
    (["fly", "level", "--set", "no_such_key=1"], "no_such_key"),
])
def test_fly_bad_input_is_one_line(tmp_path, capsys, argv, message):
    code = main(argv + ["--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and message in err and err.count("\n") == 1


def test_fly_malformed_toml(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\naircraft = [\n')
    code = main(["fly", str(bad), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "malformed TOML" in err and err.count("\n") == 1
