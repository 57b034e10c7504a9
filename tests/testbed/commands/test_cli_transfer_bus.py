"""`fly` with a master data bus and `transfer` without a master IMU (issue 9, "Bus data")."""

import json
import shutil

import numpy as np
import pytest
from test_cli_transfer import flexure_args, run_dir  # noqa: F401  (run_dir: a fixture)

from aircraft_scenarios import apply_overrides, load_scenario
from sinsalign.errors import InputError
from sinsalign.io import read_nav
from testbed.cli import main
from testbed.commands.fly import BUS_NAV_FILE
from testbed.commands.run_dir import run_manifest, run_tables
from testbed.synth.bus import bus_nav
from testbed.synth.master_ins import nav_errors
from sinsalign.strapdown import NavSolution
from testbed.synth.run import synthesize_run, synthetic_flight

BUS = ["--set", "master.bus_rate_hz=50", "--set", "master.latency_s=0.02"]


@pytest.fixture(scope="module")
def spec():
    """The wing-rock scenario (200 Hz) with a 50 Hz bus 20 ms late, 20 s."""
    return apply_overrides(load_scenario("wing-rock"), ["duration_s=20", *BUS[1::2]])


@pytest.fixture(scope="module")
def bus_run_dir(request, spec, tmp_path_factory):
    """test_cli_transfer.py's analytic 20 s wing-rock run (no JSBSim) with the bus added as
    ``fly`` writes it (the JSBSim run of ``fly`` with the keys is the slow test below)."""
    out = tmp_path_factory.mktemp("bus") / "run"
    shutil.copytree(request.getfixturevalue("run_dir"), out)
    bus = bus_nav(read_nav(out / "nav_master.parquet"), spec.rate_hz, spec.master)
    bus.to_frame().to_parquet(out / BUS_NAV_FILE, index=False)
    return out


def _transfer(capsys, *argv):
    code = main(["transfer", *argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_a_bus_run_holds_the_bus_nav_with_receive_stamps(spec):
    """The synthesis of a run with ``[master]`` sends every 4th master INS solution (200 Hz
    logging, 50 Hz bus), stamped 20 ms late; the run directory's tables and manifest say so."""
    flight = synthetic_flight(duration_s=5.0, rate_hz=spec.rate_hz, rock_deg=20.0)
    flight.attrs["jsbsim_version"] = "synthetic"
    p = synthesize_run(spec, flight)
    np.testing.assert_allclose(p.nav_bus.t, p.nav_master.t[::4] + 0.02, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(p.nav_bus.C_bn, p.nav_master.C_bn[::4])
    assert BUS_NAV_FILE.removesuffix(".parquet") in run_tables(p)
    manifest = run_manifest(spec, p, flight.attrs)
    assert manifest["master_bus"]["bus_rate_hz"] == 50 and BUS_NAV_FILE in manifest["files"]


def test_transfer_of_a_bus_run_estimates_its_latency(bus_run_dir, tmp_path, capsys):
    """The run directory's bus is used without the master IMU, as an aircraft would; the
    latency estimate lands within 3 sigma of 20 ms and mu within 3 sigma (+0.1' of
    unmodelled vibration, as the master-IMU run of test_cli_transfer.py)."""
    out = tmp_path / "t"
    code, printed, err = _transfer(capsys, str(bus_run_dir), "--scheme", "velocity+attitude",
                                   "--filter-period-s", "0.1", "--estimate-latency",
                                   "--out", str(out))
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["master_data"] == "bus" and s["master_latency_s"] == 0.0
    assert abs(s["latency_s"] - 0.02) <= 3 * s["sigma_latency_s"], s
    assert np.all(np.abs(s["mu_error_arcmin"]) <= 3 * np.array(s["sigma_mu_arcmin"]) + 0.1)
    assert "latency_s" in printed


def test_plain_files_without_master_imu_use_the_given_latency(bus_run_dir, tmp_path, capsys):
    """--master-nav and --slave-imu alone: the given latency shifts the bus; the result is
    within 3 sigma (+0.1') and says the latency it used."""
    code, _, err = _transfer(capsys, "--master-nav", str(bus_run_dir / BUS_NAV_FILE),
                             "--slave-imu", str(bus_run_dir / "imu_slave.parquet"),
                             "--lever-arm-m", "5,0,0", "--scheme", "velocity+attitude",
                             "--filter-period-s", "0.1", "--master-latency-s", "0.02",
                             *flexure_args(bus_run_dir), "--out", str(tmp_path / "p"))
    assert code == 0, err
    s = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert s["master_data"] == "bus" and s["master_latency_s"] == 0.02
    assert "latency_s" not in s


@pytest.mark.parametrize("extra, message", [
    (["--master-latency-s", "1.5"], "--master-latency-s must be within [0, 1] s"),
    (["--master-latency-s", "-0.01"], "--master-latency-s must be within [0, 1] s"),
    (["--estimate-latency", "--master-imu", "IMU"], "leave --master-imu out"),
])
def test_bad_bus_options_are_one_line(bus_run_dir, tmp_path, capsys, extra, message):
    extra = [str(bus_run_dir / "imu_master.parquet") if e == "IMU" else e for e in extra]
    code, _, err = _transfer(capsys, "--master-nav", str(bus_run_dir / BUS_NAV_FILE),
                             "--slave-imu", str(bus_run_dir / "imu_slave.parquet"),
                             "--lever-arm-m", "5,0,0", "--scheme", "velocity",
                             "--filter-period-s", "0.1", *extra, "--out", str(tmp_path / "o"))
    assert code == 2 and message in err and err.count("\n") == 1, err


@pytest.mark.parametrize("override, message", [
    ("master.bus_rate_hz=70", "master.bus_rate_hz: 70 Hz does not divide"),
    ("master.bus_rate_hz=0.5", "master.bus_rate_hz"),
    ("master.latency_s=1.5", "master.latency_s"),
    ("master.latency_s=-0.1", "master.latency_s"),
])
def test_bad_bus_keys_are_scenario_errors(override, message):
    with pytest.raises(InputError, match=message) as info:
        apply_overrides(load_scenario("wing-rock"), [override])
    assert "\n" not in str(info.value)


@pytest.mark.slow
def test_jsbsim_bus_run_through_transfer_estimates_its_latency(tmp_path, capsys):
    """A JSBSim wing rock (20 s) with a 50 Hz bus 20 ms late, aligned from its run directory
    with --estimate-latency: the latency within 3 sigma of 20 ms, mu within 3 sigma (+0.1'
    of unmodelled vibration); ignoring the latency leaves mu_y (roll axis) off by more.
    Measured (seed 0): latency 20.16 +- 0.30 ms; mu error (-0.39, -1.41, 0.88)', sigma
    (0.90, 2.34, 0.91)'; latency ignored: (5.37, -4.52, 0.65)'."""
    run = tmp_path / "run"
    assert main(["fly", "wing-rock", "--out", str(run), "--set", "duration_s=20", *BUS]) == 0
    capsys.readouterr()
    summaries = {}
    # Ignored, the latency is a time offset the consistency check names (written anyway).
    for name, extra in (("estimated", ["--estimate-latency"]),
                        ("ignored", ["--accept-inconsistent"])):
        code, _, err = _transfer(capsys, str(run), "--scheme", "velocity+attitude",
                                 "--filter-period-s", "0.1", *extra,
                                 "--out", str(tmp_path / name))
        assert code == 0, err
        summaries[name] = json.loads((tmp_path / name / "summary.json").read_text())
    s = summaries["estimated"]
    for c in summaries:
        print(c, {k: summaries[c].get(k) for k in ("mu_error_arcmin", "sigma_mu_arcmin",
                                                   "latency_s", "sigma_latency_s")})
    assert s["master_data"] == "bus" and s["consistent"] is True
    assert summaries["ignored"]["consistency_reason"] == (
        "time offset: the slave's data lead the master's by 0.02 s")
    assert abs(s["latency_s"] - 0.02) <= 3 * s["sigma_latency_s"], s
    assert np.all(np.abs(s["mu_error_arcmin"]) <= 3 * np.array(s["sigma_mu_arcmin"]) + 0.1)
    ignored = np.abs(summaries["ignored"]["mu_error_arcmin"])
    assert np.max(ignored - np.abs(s["mu_error_arcmin"])) > 3 * s["sigma_mu_arcmin"][0]


def test_master_ins_errors_wrap_at_the_antimeridian():
    """A solution 1e-7 rad east of a truth just west of 180 deg is 0.6 m east of it, not
    40000 km."""
    one = np.ones(1)
    truth = NavSolution(one * 0, one * 0.5, one * (np.pi - 5e-8), one * 0, np.zeros((1, 3)),
                        np.eye(3)[None])
    nav = NavSolution(one * 0, one * 0.5, one * (5e-8 - np.pi), one * 0, np.zeros((1, 3)),
                      np.eye(3)[None])
    east = nav_errors(nav, truth)["position_m"][0, 0]
    assert 0.5 < east < 0.6
