"""The fly pipeline: consistency of the truths and IMUs, run directory, reproducibility."""

import json

import numpy as np
import pandas as pd
import pytest

from aircraft_scenarios import apply_overrides, list_builtin, load_scenario
from sinsalign.rotations import ARCMIN, ARCSEC, dcm_to_rotvec
from sinsalign.strapdown import NAV_COLUMNS, NavSolution, strapdown
from testbed import fly
from testbed.imu_synth import IMU_COLUMNS
from testbed.master_ins import nav_errors

IDEAL = ["sensors.imu_errors=false"]


def _reintegration_errors(truth, imu):
    e = nav_errors(strapdown(imu.t, imu.dtheta, imu.dv, truth.at(0)), truth)
    return (np.abs(e["position_m"]).max(), np.abs(e["velocity_mps"]).max(),
            np.abs(e["phi_rad"]).max() / ARCSEC)


def _assert_consistent(p):
    """Error-free IMUs re-integrated (J2) reproduce the truths over the whole record."""
    pos, vel, att = _reintegration_errors(p.truth_master, p.imu_master)
    assert pos < 0.5 and vel < 0.01 and att < 5.0, (pos, vel, att)
    pos, vel, att = _reintegration_errors(p.truth_slave, p.imu_slave)
    assert pos < 1.0 and vel < 0.02 and att < 10.0, (pos, vel, att)


@pytest.fixture(scope="module")
def flight():
    return fly.synthetic_flight(duration_s=120.0, rate_hz=200.0, rock_deg=20.0)


def test_synthetic_truth_imus_are_consistent_with_flexure_and_vibration(flight):
    spec = apply_overrides(load_scenario("wing-rock"),
                           IDEAL + ["sensors.master_offset_m=[0.5, 2.0, -0.3]",
                                    "sensors.vibration.broadband_gyro_rms_dps=0.05"])
    p = fly.synthesize_run(spec, flight)
    assert p.factor == 2 and len(p.truth_slave) == 2 * (len(flight) - 1) + 1
    assert np.abs(p.flex.theta).max() > 2 * ARCMIN      # flexure really is on
    _assert_consistent(p)
    # without IMU errors the master INS is the truth, re-integrated
    e = nav_errors(p.nav_master, p.truth_master)
    assert np.abs(e["position_m"]).max() < 0.5


def test_slave_rate_factor_follows_the_vibration():
    spec = load_scenario("level")
    assert fly.slave_rate_factor(spec) == 2                       # 30 Hz band at 200 Hz
    quiet = apply_overrides(spec, ["sensors.vibration.modes=[]",
                                   "sensors.vibration.broadband_accel_rms_mps2=0"])
    assert fly.slave_rate_factor(quiet) == 1
    fast = apply_overrides(spec, ["rate_hz=400"])
    assert fly.slave_rate_factor(fast) == 1


def test_master_ins_starts_with_small_errors_and_drifts_little(flight):
    p = fly.synthesize_run(load_scenario("wing-rock"), flight)
    e = nav_errors(p.nav_master, p.truth_master)
    assert 0 < np.abs(e["phi_rad"][0]).max() < 30 * ARCSEC
    assert np.abs(e["position_m"][0]).max() < 2.0
    # navigation grade over 120 s: metres and arcsec, not more
    assert np.abs(e["position_m"]).max() < 20.0
    assert np.abs(e["phi_rad"]).max() < 60 * ARCSEC


def _fake_fly(monkeypatch, flight):
    import testbed.flight

    def fake(spec, progress=None):
        df = flight.copy()
        df.attrs["jsbsim_version"] = "synthetic"
        return df
    monkeypatch.setattr(testbed.flight, "fly_truth", fake)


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


def test_writing_is_atomic(tmp_path, monkeypatch, flight):
    _fake_fly(monkeypatch, flight)
    spec = load_scenario("wing-rock")

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")
    monkeypatch.setattr(fly, "plot_flight", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        fly.run_fly(spec, tmp_path / "run")
    assert list(tmp_path.iterdir()) == []                 # no half run, no temp dir
    monkeypatch.undo()
    _fake_fly(monkeypatch, flight)
    fly.run_fly(spec, tmp_path / "run")
    with pytest.raises(ValueError, match="out_dir"):
        fly.run_fly(spec, tmp_path / "run")
    fly.run_fly(apply_overrides(spec, ["sensors.seed=3"]), tmp_path / "run", overwrite=True)
    man = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert man["inputs"]["seeds"]["sensors.seed"] == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_flight_table_needs_its_columns(flight):
    with pytest.raises(ValueError, match="load_factor_g"):
        fly.cg_truth_from_frame(flight.drop(columns="load_factor_g"))


@pytest.mark.slow
@pytest.mark.parametrize("name", [s["name"] for s in list_builtin()])
def test_builtin_flights_truth_imus_are_consistent(name):
    from testbed.flight import fly_truth
    spec = apply_overrides(load_scenario(name), IDEAL)
    _assert_consistent(fly.synthesize_run(spec, fly_truth(spec)))


@pytest.mark.slow
def test_run_fly_on_jsbsim(tmp_path):
    spec = apply_overrides(load_scenario("s-turn"), ["duration_s=30"])
    summary = fly.run_fly(spec, tmp_path / "run")
    assert summary["jsbsim_steps"] == 6000
    assert max(abs(x) for x in summary["master_ins_end_error"]["position_m"]) < 5.0
    assert summary["load_factor_range_g"][1] > 1.1          # 30 deg banks: 1.15 g
