"""`sins-testbed transfer` on a JSBSim fly run and on plain files; one-line errors."""

import json

import numpy as np
import pandas as pd
import pytest

from sinsalign.io import ImuRecord
from testbed.cli import main
from sinsalign.errors import InputError
from testbed.commands.transfer_inputs import flexure_model, onto_stamps
from testbed.synth.run import synthetic_flight


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A 20 s wing-rock run directory written by ``fly``, on an analytic flight (no JSBSim:
    the JSBSim transfer runs are in test_transfer_jsbsim.py, marked slow)."""
    import testbed.flight.simulate

    def analytic(spec, progress=None):
        df = synthetic_flight(duration_s=spec.duration_s, rate_hz=spec.rate_hz, rock_deg=20.0)
        df.attrs["jsbsim_version"] = "synthetic"
        return df

    out = tmp_path_factory.mktemp("fly") / "wing-rock"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(testbed.flight.simulate, "fly_truth", analytic)
        assert main(["fly", "wing-rock", "--out", str(out), "--set", "duration_s=20"]) == 0
    return out


def _transfer(capsys, *argv):
    code = main(["transfer", *argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def flexure_args(run_dir):  # noqa: F811  (a path here, not the fixture)
    """The run's flexure statistics as options (plain files carry none; the wing flexes)."""
    flex = json.loads((run_dir / "manifest.json").read_text())["inputs"]["scenario"][
        "sensors"]["flexure"]
    return ["--flexure-sigma-arcmin", ",".join(map(str, flex["sigma_arcmin"])),
            "--flexure-tau-s", ",".join(map(str, flex["tau_s"]))]


def test_transfer_on_a_fly_run_directory(run_dir, tmp_path, capsys):
    out = tmp_path / "t"
    code, _, err = _transfer(capsys, str(run_dir), "--scheme", "velocity+attitude",
                             "--filter-period-s", "0.1", "--out", str(out))
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    for key in ("mu_arcmin", "sigma_mu_arcmin", "phi_arcmin", "mu_error_arcmin"):
        assert len(s[key]) == 3
    # The filter's own sigma covers its error (3 sigma plus the 0.1' of unmodelled vibration).
    assert np.all(np.abs(s["mu_error_arcmin"]) <= 3 * np.array(s["sigma_mu_arcmin"]) + 0.1)
    # mu = [10, 20, 30]': heading and pitch axes well inside a few arcmin after 20 s.
    assert abs(s["mu_error_arcmin"][0]) < 3 and abs(s["mu_error_arcmin"][2]) < 3
    hist = pd.read_parquet(out / "transfer_history.parquet")
    assert len(hist) == 200 and "sigma_mu_y_arcmin" in hist
    # The picture: a PNG of the error against the truth inside +-3 sigma.
    png = (out / "transfer.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000


def test_files_give_the_same_result_as_the_run_directory(run_dir, tmp_path, capsys):
    # Plain files carry no vibration, flexure, bending nor master INS statistics: give both
    # the run's flexure and the same others.
    args = ["--scheme", "attitude", "--filter-period-s", "0.2", "--flexure", "noise",
            *flexure_args(run_dir), "--flexure-bending-mrad-per-g", "1,1,1",
            "--vibration-accel-rms-mps2", "0", "--vibration-rate-rms-dps", "0",
            "--master-accuracy", "0.3,0.01,6"]
    assert _transfer(capsys, str(run_dir), *args, "--out", str(tmp_path / "a"))[0] == 0
    code, _, err = _transfer(capsys, "--master-nav", str(run_dir / "nav_master.parquet"),
                             "--master-imu", str(run_dir / "imu_master.parquet"),
                             "--slave-imu", str(run_dir / "imu_slave.parquet"),
                             "--lever-arm-m", "5,0,0", *args, "--out", str(tmp_path / "b"))
    assert code == 0, err
    a = json.loads((tmp_path / "a" / "summary.json").read_text())
    b = json.loads((tmp_path / "b" / "summary.json").read_text())
    np.testing.assert_allclose(a["mu_arcmin"], b["mu_arcmin"], rtol=0, atol=1e-9)


def test_plain_files_work_with_the_defaults_and_say_so(run_dir, tmp_path, capsys):
    # No flexure statistics in plain files: flexure ignored by default, said in the summary.
    # This wing flexes, so the innovations say the model is wrong, and the message points
    # at the flexure; the run is written on request.
    files = ["--master-nav", str(run_dir / "nav_master.parquet"),
             "--master-imu", str(run_dir / "imu_master.parquet"),
             "--slave-imu", str(run_dir / "imu_slave.parquet"),
             "--lever-arm-m", "5,0,0", "--scheme", "velocity+attitude",
             "--filter-period-s", "0.1", "--out", str(tmp_path / "p")]
    code, out, err = _transfer(capsys, *files)
    assert code == 2 and "flexure is ignored" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "p" / "summary.json").exists()
    code, out, err = _transfer(capsys, *files, "--accept-inconsistent")
    assert code == 0, err
    assert (tmp_path / "p" / "transfer.png").stat().st_size > 20_000   # the estimate, no truth
    s = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert s["flexure"] == "none" and "no flexure statistics" in s["flexure_note"]
    assert "no flexure statistics" in out
    # The record's length: 20 s of 200 Hz increments, t0 one interval before the first stamp.
    assert s["duration_s"] == pytest.approx(20.0, abs=1e-9)
    code, _, err = _transfer(capsys, str(run_dir), "--scheme", "velocity",
                             "--filter-period-s", "0.1", "--out", str(tmp_path / "r"))
    assert code == 0, err
    s = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert s["flexure"] == "noise" and "flexure_note" not in s


def test_messages_show_numbers_not_numpy_reprs():
    with pytest.raises(InputError) as info:
        flexure_model(np.array([-1.0, 0.0, 2.0]), np.float64(1.0) * np.ones(3))
    assert str(info.value) == "flexure sigma must be >= 0 arcmin, got [-1.0, 0.0, 2.0]"
    with pytest.raises(InputError) as info:
        flexure_model([1.0, 1.0, 1.0], (np.float64(0.5), np.float64(0.0), np.float64(1.0)))
    assert "np." not in str(info.value) and "[0.5, 0.0, 1.0]" in str(info.value)


def test_faster_slave_is_summed_onto_the_master_stamps():
    t = np.arange(1, 9) * 0.005
    imu = ImuRecord(t, np.arange(24.0).reshape(8, 3), np.ones((8, 3)))
    out = onto_stamps(imu, np.arange(0, 5) * 0.01)
    np.testing.assert_allclose(out.t, [0.01, 0.02, 0.03, 0.04])
    np.testing.assert_allclose(out.dtheta[0], [3.0, 5.0, 7.0])
    np.testing.assert_allclose(out.dv, 2.0)


def _shifted(run_dir, tmp_path, shift_s, keep=None):
    df = pd.read_parquet(run_dir / "imu_slave.parquet")
    df["t_s"] += shift_s
    if keep is not None:
        df = df.iloc[keep]
    path = tmp_path / "slave.parquet"
    df.to_parquet(path)
    return path


@pytest.mark.parametrize("case, message", [
    ("no overlap", "do not overlap"),
    ("off-grid stamps", "time stamps do not contain the master's"),
    ("nav too short", "master navigation covers"),
    ("unknown scheme", "invalid choice: 'magic'"),
    ("period too short", "shorter than the IMU interval"),
    ("flexure unknown", "needs the flexure statistics"),
    ("lever arm", "expected three comma-separated numbers"),
    ("both inputs", "give either RUN_DIR or"),
    ("not a run dir", "is not a fly run directory"),
])
def test_bad_transfer_input_is_one_line(run_dir, tmp_path, capsys, case, message):
    nav, m_imu, s_imu = (str(run_dir / f) for f in
                         ("nav_master.parquet", "imu_master.parquet", "imu_slave.parquet"))
    scheme, period, extra, lever = "velocity", "0.1", ["--flexure", "none"], "5,0,0"
    if case == "no overlap":
        s_imu = str(_shifted(run_dir, tmp_path, 1000.0))
    elif case == "off-grid stamps":
        s_imu = str(_shifted(run_dir, tmp_path, 0.0013))
    elif case == "nav too short":
        df = pd.read_parquet(nav).iloc[:1000]
        nav = str(tmp_path / "nav.parquet")
        df.to_parquet(nav)
    elif case == "unknown scheme":
        scheme = "magic"
    elif case == "period too short":
        period = "0.001"
    elif case == "flexure unknown":
        extra = ["--flexure", "noise"]
    elif case == "lever arm":
        lever = "5,0"
    files = ["--master-nav", nav, "--master-imu", m_imu, "--slave-imu", s_imu,
             "--lever-arm-m", lever]
    if case == "both inputs":
        files = [str(run_dir)] + files
    elif case == "not a run dir":
        files = [str(tmp_path)]
    code, _, err = _transfer(capsys, *files, "--scheme", scheme, "--filter-period-s", period,
                             *extra, "--out", str(tmp_path / "o"))
    assert code == 2 and message in err and err.count("\n") == 1, err
