"""The fly command: run directory contents, reproducible bytes, atomic writing."""

import json

import numpy as np
import pandas as pd
import pytest

from aircraft_scenarios import apply_overrides, load_scenario
from sinsalign.errors import InputError
from sinsalign.units import ARCMIN, ARCSEC
from sinsalign.rotations import dcm_to_rotvec
from sinsalign.strapdown import NAV_COLUMNS, NavSolution
from testbed.commands import flight_picture, fly
from testbed.synth.imu import IMU_COLUMNS
from testbed.synth.run import synthetic_flight


@pytest.fixture(scope="module")
def flight():
    return synthetic_flight(duration_s=120.0, rate_hz=200.0, rock_deg=20.0)


def _fake_fly(monkeypatch, flight):
    import testbed.flight.simulate

    def fake(spec, progress=None):
        df = flight.copy()
        df.attrs["jsbsim_version"] = "synthetic"
        return df
    monkeypatch.setattr(testbed.flight.simulate, "fly_truth", fake)


def test_run_directory_contents(tmp_path, monkeypatch, flight):
    _fake_fly(monkeypatch, flight)
    spec = load_scenario("wing-rock")
    out = tmp_path / "run"
    summary = fly.run_fly(spec, out)
    assert sorted(p.name for p in out.iterdir()) == sorted(fly.RUN_FILES)
    tm = pd.read_parquet(out / "truth_master.parquet")
    ts = pd.read_parquet(out / "truth_slave.parquet")
    assert list(tm.columns[:10]) == list(NAV_COLUMNS) and len(tm) == len(flight)
    assert list(ts.columns[:10]) == list(NAV_COLUMNS) and len(ts) == len(flight)
    assert {"theta_flex_x_rad", "d_flex_z_m", "load_factor_g"} <= set(ts.columns)
    for name, rows in (("imu_master", len(flight) - 1), ("imu_slave", 2 * (len(flight) - 1))):
        imu = pd.read_parquet(out / f"{name}.parquet")
        assert list(imu.columns) == list(IMU_COLUMNS) and len(imu) == rows
    nav = pd.read_parquet(out / "nav_master.parquet")
    assert list(nav.columns) == list(NAV_COLUMNS) and len(nav) == len(flight)
    man = json.loads((out / "manifest.json").read_text())
    inputs = man["inputs"]
    assert man["command"] == "fly" and inputs["scenario"] == spec.model_dump(mode="json")
    assert inputs["mu_arcmin"] == list(spec.sensors.mu_arcmin)
    assert inputs["lever_arm_m"] == list(spec.sensors.lever_arm_m)
    assert man["slave_rate_hz"] == 400.0 and inputs["seeds"]["sensors.seed"] == 0
    assert man["versions"]["numpy"] == np.__version__ and "revision" in man["git"]
    assert len(man["imu_errors"]["slave"]["gyro_bias"]) == 3
    # the stored slave truth relative to the master: mu + theta_flex (local frames, 0.3")
    rel = dcm_to_rotvec(np.swapaxes(NavSolution.from_frame(tm).C_bn, -1, -2)
                        @ NavSolution.from_frame(ts).C_bn)
    theta = ts[["theta_flex_x_rad", "theta_flex_y_rad", "theta_flex_z_rad"]].to_numpy()
    mu = np.array(inputs["mu_arcmin"]) * ARCMIN
    np.testing.assert_allclose(rel, mu + theta, atol=0.3 * ARCSEC)
    assert summary["slave_rate_hz"] == 400.0 and summary["jsbsim_steps"] == len(flight) - 1
    assert (out / "flight.png").stat().st_size > 10_000


def test_same_seed_same_bytes_other_seed_other_imu(tmp_path, monkeypatch, flight):
    _fake_fly(monkeypatch, flight)
    spec = load_scenario("wing-rock")
    fly.run_fly(spec, tmp_path / "a")
    fly.run_fly(spec, tmp_path / "b")
    fly.run_fly(apply_overrides(spec, ["sensors.seed=1"]), tmp_path / "c")
    for name in fly.RUN_FILES:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    assert (tmp_path / "a" / "imu_slave.parquet").read_bytes() != \
        (tmp_path / "c" / "imu_slave.parquet").read_bytes()


def _disk_full(*args, **kwargs):
    # At module level: the picture is drawn in a child process, which unpickles it by name.
    raise RuntimeError("disk full")


def test_writing_is_atomic(tmp_path, monkeypatch, flight):
    _fake_fly(monkeypatch, flight)
    spec = load_scenario("wing-rock")

    monkeypatch.setattr(flight_picture, "plot_flight", _disk_full)
    with pytest.raises(RuntimeError, match="disk full"):
        fly.run_fly(spec, tmp_path / "run")
    assert list(tmp_path.iterdir()) == []                 # no half run, no temp dir
    monkeypatch.undo()
    _fake_fly(monkeypatch, flight)
    fly.run_fly(spec, tmp_path / "run")
    with pytest.raises(InputError, match="out_dir"):
        fly.run_fly(spec, tmp_path / "run")
    fly.run_fly(apply_overrides(spec, ["sensors.seed=3"]), tmp_path / "run", overwrite=True)
    man = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert man["inputs"]["seeds"]["sensors.seed"] == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


@pytest.mark.slow
def test_run_fly_on_jsbsim(tmp_path):
    spec = apply_overrides(load_scenario("s-turn"), ["duration_s=30"])
    summary = fly.run_fly(spec, tmp_path / "run")
    assert summary["jsbsim_steps"] == 6000
    assert max(abs(x) for x in summary["master_ins_end_error"]["position_m"]) < 5.0
    assert summary["load_factor_range_g"][1] > 1.1          # 30 deg banks: 1.15 g
