"""The master's error model of `sins-testbed transfer`: --master-accuracy, the default, and a
fly run's own master INS statistics (covering its actual error)."""

import json

import numpy as np
import pytest

from aircraft_scenarios import apply_overrides, load_scenario
from test_cli_transfer import _transfer, flexure_args, run_dir  # noqa: F401  (the fly run fixture)
from testbed.commands.master_accuracy import fly_master_accuracy, master_accuracy
from testbed.commands.transfer import run_transfer
from testbed.commands.transfer_inputs import inputs_from_products
from testbed.synth.master_ins import nav_errors
from testbed.synth.run import synthesize_run, synthetic_flight
from sinsalign.errors import InputError
from sinsalign.units import ARCSEC


def _files(run_dir):  # noqa: F811
    return ["--master-nav", str(run_dir / "nav_master.parquet"),
            "--master-imu", str(run_dir / "imu_master.parquet"),
            "--slave-imu", str(run_dir / "imu_slave.parquet"), "--lever-arm-m", "5,0,0",
            "--scheme", "velocity+attitude", "--filter-period-s", "0.1", *flexure_args(run_dir)]


def test_master_accuracy_on_plain_files_is_used_and_said(run_dir, tmp_path, capsys):  # noqa: F811
    code, _, err = _transfer(capsys, *_files(run_dir), "--master-accuracy", "0.5,0.01,5",
                             "--master-error-tau-s", "inf", "--out", str(tmp_path / "a"))
    assert code == 0, err
    s = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert s["master_error"]["source"] == "--master-accuracy"
    assert s["master_error"]["sigma_pos_m"] == 0.5 and s["master_error"]["tau_s"] is None
    assert s["master_error"]["sigma_v_mps"] == [0.01] * 3
    assert s["master_error"]["sigma_att_arcsec"] == pytest.approx([5.0] * 3)
    assert len(s["mu_computed_arcmin"]) == 3
    code, _, err = _transfer(capsys, *_files(run_dir), "--out", str(tmp_path / "b"))
    s = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert s["master_error"]["source"] == "default" and s["master_error"]["tau_s"] == 1200.0
    assert s["master_error"]["sigma_att_arcsec"] == pytest.approx([30.0] * 3)


def test_fly_run_directory_uses_its_own_master_ins(run_dir, tmp_path, capsys):  # noqa: F811
    code, _, err = _transfer(capsys, str(run_dir), "--scheme", "velocity+attitude",
                             "--filter-period-s", "0.1", "--out", str(tmp_path / "t"))
    assert code == 0, err
    s = json.loads((tmp_path / "t" / "summary.json").read_text())
    assert s["master_error"]["source"] == "fly run master INS"
    assert s["master_error"]["tau_s"] == pytest.approx(20.0, abs=0.05)
    # both truths: the master's true body frame and its computed frame
    for key in ("mu_error_arcmin", "mu_error_computed_arcmin"):
        assert len(s[key]) == 3


@pytest.mark.parametrize("argv, words", [
    (["--master-accuracy", "1,-0.1,30"], "three numbers >= 0"),
    (["--master-accuracy", "1,nan,30"], "three numbers >= 0"),
    (["--master-accuracy", "1,0.1,30", "--master-error-tau-s", "-5"], ">= 0 s"),
    (["--master-error-tau-s", "60"], "goes with --master-accuracy"),
])
def test_bad_master_accuracy_is_one_line(run_dir, tmp_path, capsys, argv, words):  # noqa: F811
    code, _, err = _transfer(capsys, *_files(run_dir), *argv, "--out", str(tmp_path / "x"))
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1, err


def test_an_exact_master_stays_exact():
    fields = master_accuracy([0.0, 0.0, 0.0]).prior_fields()
    assert fields["sigma_att_master_white"] == 0.0
    assert fields["sigma_v_master_white"] == 1e-4 and fields["sigma_pos_master_white_m"] == 1e-3
    with pytest.raises(InputError):
        master_accuracy([1.0, 2.0])


def test_fly_master_statistics_cover_the_master_ins_error():
    """A 300 s synthetic flight (1.5 deg/s turn, +-20 deg rock), 6 seeds: the navigation-grade
    master INS's attitude, velocity and horizontal position errors (nav_errors against its
    truth) stay inside 3 of the derived sigmas at every sample, and within 4x of them."""
    flight = synthetic_flight(duration_s=300.0, rate_hz=100.0, rock_deg=20.0)
    worst = {"att": 0.0, "vel": 0.0, "pos": 0.0}
    for seed in range(6):
        spec = apply_overrides(load_scenario("wing-rock"),
                               ["duration_s=300", f"sensors.seed={seed}"])
        p = synthesize_run(spec, flight)
        acc = fly_master_accuracy(spec.sensors.master_grade, True, p.nav_master, p.imu_master)
        e = nav_errors(p.nav_master, p.truth_master)
        for name, err, sigma in (("att", e["phi_rad"], acc.sigma_att_rad),
                                 ("vel", e["velocity_mps"], acc.sigma_v_mps),
                                 ("pos", e["position_m"][:, :2], acc.sigma_pos_m)):
            worst[name] = max(worst[name], float(np.max(np.abs(err) / sigma)))
    assert all(0.25 < w < 3.0 for w in worst.values()), worst
    assert acc.tau_s == pytest.approx(300.0, abs=0.05) and acc.sigma_att_rad[0] > 3 * ARCSEC


def test_fly_products_report_the_master_model_and_both_errors():
    flight = synthetic_flight(duration_s=20.0, rate_hz=100.0, rock_deg=20.0)
    spec = apply_overrides(load_scenario("wing-rock"), ["duration_s=20"])
    res = run_transfer(inputs_from_products(synthesize_run(spec, flight), spec),
                       "velocity+attitude", 0.1)
    s = res.summary()
    assert s["master_error"]["source"] == "fly run master INS"
    assert s["master_error"]["states"] == ["master_att_epoch", "master_vel_epoch"]
    err, sig = np.abs(s["mu_error_computed_arcmin"]), np.array(s["sigma_mu_computed_arcmin"])
    assert np.all(err < 3 * sig + 0.1)   # + the 0.1' of unmodelled vibration, as elsewhere
