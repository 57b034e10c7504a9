"""`sins-testbed import`: the vendored real record through import and align; a fly run's
files through a PSINS .mat and import give transfer the same answer; one-line errors."""

import json
from pathlib import Path

import numpy as np
from scipy.io import savemat

from sinsalign.io import read_imu, read_nav
from sinsalign.rotations import dcm_to_euler
from testbed.cli import main
from test_cli_transfer import run_dir  # noqa: F401  (the 20 s wing-rock fly run fixture)

RECORD = Path(__file__).resolve().parents[2] / "data" / "lasergyro.imu"


def _run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_real_record_imports_and_aligns_with_each_method(tmp_path, capsys):
    out = tmp_path / "lg"
    code, text, err = _run(capsys, "import", str(RECORD), "--format", "psins-imu",
                           "--end-s", "300", "--out", str(out))
    assert code == 0, err
    assert "--lat-deg 34.246048 --lon-deg 108.90966 --h-m 380" in text
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["command"] == "import" and manifest["format"] == "psins-imu"
    assert manifest["source"]["sha256"].startswith("5de921e7")
    assert manifest["record"]["n_samples"] == 30000
    assert manifest["hygiene"]["samples"] == {"read": 184718, "in_window": 30000,
                                              "kept": 30000}
    assert manifest["files"] == ["imu.parquet"]
    site = ["--lat-deg", "34.246048", "--lon-deg", "108.909664", "--h-m", "380"]
    s = {}
    for method in ("coarse", "pi", "kf"):
        code, _, err = _run(capsys, "align", str(out / "imu.parquet"), *site,
                            "--method", method, "--out", str(tmp_path / method))
        assert code == 0, err
        s[method] = json.loads((tmp_path / method / "summary.json").read_text())
    sigma_kf = np.array(s["kf"]["sigma_phi_arcmin"])
    # The header's heading (90.6 deg, "maybe inaccurate") and the methods agree within the
    # Kalman filter's 3 sigma (tilts 0.19', heading 2.8' at 300 s).
    for method in ("coarse", "pi"):
        for key, sig in (("pitch_deg", sigma_kf[0]), ("roll_deg", sigma_kf[1]),
                         ("heading_deg", sigma_kf[2])):
            assert abs(s[method][key] - s["kf"][key]) * 60 < 3 * sig, (method, key)
    assert abs(s["kf"]["heading_deg"] - 90.6) * 60 < 3 * sigma_kf[2]


def test_fly_files_via_psins_mat_transfer_alike(run_dir, tmp_path, capsys):  # noqa: F811
    fly_run = run_dir
    imu = read_imu(fly_run / "imu_slave.parquet")
    nav = read_nav(fly_run / "nav_master.parquet")

    avp = np.column_stack([np.column_stack(dcm_to_euler(nav.C_bn)), nav.v_n, nav.lat, nav.lon,
                           nav.h, nav.t])
    savemat(tmp_path / "run.mat", {"imu": np.column_stack([imu.dtheta, imu.dv, imu.t]),
                                   "avp": avp})
    code, _, err = _run(capsys, "import", str(tmp_path / "run.mat"), "--format", "psins-mat",
                        "--out", str(tmp_path / "imp"))
    assert code == 0, err
    lever = json.loads((fly_run / "manifest.json").read_text())["inputs"]["lever_arm_m"]
    common = ["--scheme", "velocity", "--filter-period-s", "0.5", "--lever-arm-m",
              ",".join(map(str, lever)), "--accept-inconsistent"]
    results = []
    for nav_file, imu_file, name in (
            (fly_run / "nav_master.parquet", fly_run / "imu_slave.parquet", "orig"),
            (tmp_path / "imp" / "nav.parquet", tmp_path / "imp" / "imu.parquet", "imported")):
        code, _, err = _run(capsys, "transfer", "--master-nav", str(nav_file), "--slave-imu",
                            str(imu_file), *common, "--out", str(tmp_path / name))
        assert code == 0, err
        results.append(json.loads((tmp_path / name / "summary.json").read_text()))
    # The same answer to the PSINS round trip's rounding (Euler angles through rad).
    assert np.allclose(results[0]["mu_arcmin"], results[1]["mu_arcmin"], atol=1e-6)
    assert np.allclose(results[0]["sigma_mu_arcmin"], results[1]["sigma_mu_arcmin"], rtol=1e-6)


def test_errors_are_one_line(tmp_path, capsys):
    code, _, err = _run(capsys, "import", str(tmp_path / "none.imu"), "--format", "psins-imu",
                        "--out", str(tmp_path / "o"))
    assert code == 2 and err.count("\n") == 1 and "does not exist" in err
    code, _, err = _run(capsys, "import", str(RECORD), "--format", "psins-imu", "--topic",
                        "vehicle_imu", "--out", str(tmp_path / "o"))
    assert code == 2 and "--topic does not apply to --format psins-imu" in err
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("x")
    code, _, err = _run(capsys, "import", str(RECORD), "--format", "psins-imu",
                        "--out", str(tmp_path / "full"))
    assert code == 2 and "not empty" in err
    code, _, err = _run(capsys, "import", str(RECORD), "--format", "psins-imu", "--axes", "FRU",
                        "--out", str(tmp_path / "o2"))
    assert code == 2 and "right-handed" in err


def test_the_parsers_format_list_is_the_librarys():
    from sinsalign.formats import FORMATS
    from testbed.cli import IMPORT_FORMATS

    assert IMPORT_FORMATS == FORMATS


def test_a_ulog_imports_with_its_navigation(tmp_path, capsys):
    out = tmp_path / "px4"
    code, text, err = _run(capsys, "import", str(RECORD.with_name("px4_events.ulg")),
                           "--format", "ulog", "--out", str(out))
    assert code == 0, err
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["files"] == ["imu.parquet", "nav.parquet"]
    assert manifest["source"]["pyulog"] and manifest["conversions"]["imu"]["topic"] == \
        "sensor_combined"
    nav = read_nav(out / "nav.parquet")
    assert len(nav.t) > 100 and abs(np.degrees(nav.lat[0]) - 47.397742) < 1e-6
    assert "--lat-deg 47.397742" in text
