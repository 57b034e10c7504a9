"""The command line itself: the error contract, --help, the choices, a light start-up."""

import json
import subprocess
import sys

import numpy as np
import pytest

from sinsalign import earth
from sinsalign.errors import InputError
from sinsalign.io import ImuRecord, write_table
from sinsalign.profiles import static_base
from sinsalign.rotations import dcm_to_rotvec, euler_to_dcm
from sinsalign.strapdown import increments_from_trajectory
from sinsalign.units import ARCSEC
from testbed import cli


def test_parser_choices_are_the_librarys():
    from sinsalign.sensors import GRADES
    from sinsalign.transfer import SCHEMES
    from testbed.campaigns.studies import STUDIES
    from testbed.commands.align import METHODS
    from testbed.commands.transfer import FLEXURE_HANDLING

    assert cli.METHODS == METHODS
    assert cli.GRADES == tuple(GRADES)
    assert cli.SCHEMES == SCHEMES
    assert cli.STUDIES == tuple(STUDIES)
    assert cli.FLEXURE_HANDLING == FLEXURE_HANDLING
    assert cli.GRAVITY_MODELS == tuple(earth.GRAVITY_MODELS)
    from testbed.design.candidate import PLATFORMS

    assert cli.DESIGN_PLATFORMS == tuple(PLATFORMS)


def test_building_the_parser_loads_no_numerical_library():
    code = ("import sys, testbed.cli; testbed.cli.build_parser(); "
            "print(' '.join(m for m in ('pandas', 'matplotlib', 'jsbsim', 'scipy', 'pydantic') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == ""


def _sub_help(name):
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return sub.choices[name].format_help()


@pytest.mark.parametrize("command, shown", [
    ("align", ["{coarse,pi,kf}", "{navigation,tactical,mems}", "{j2,somigliana}",
               "(default: navigation)", "(default: j2)"]),
    ("transfer", [", ".join(cli.SCHEMES), "{none,noise,states}", "{average,sample}",
                  "(default: navigation)", "(default: average)"]),
    ("study", [", ".join(cli.STUDIES)]),
    ("campaign", ["default: all cores"]),
])
def test_help_shows_choices_and_defaults(command, shown):
    text = "".join(_sub_help(command).split())        # wrapping aside
    for s in shown:
        assert "".join(s.split()) in text, s


def _bad_input_run(tmp_path, capsys):
    return cli.main(["align", str(tmp_path / "x.parquet"), "--lat-deg", "30", "--method",
                     "coarse", "--out", str(tmp_path / "o")])


def test_input_error_is_exit_2_and_one_line(tmp_path, capsys, monkeypatch):
    import testbed.commands.align as align

    def bad(*args, **kwargs):
        raise InputError("imu: the record is too short\nsecond line never shown")
    monkeypatch.setattr(align, "run_align", bad)
    assert _bad_input_run(tmp_path, capsys) == 2
    err = capsys.readouterr().err
    assert err == "sins-testbed align: error: imu: the record is too short\n"


def test_a_flight_that_cannot_be_flown_is_bad_input(tmp_path, capsys, monkeypatch):
    import testbed.flight.simulate
    from testbed.flight.session import FlightError

    def crash(spec, progress=None):
        raise FlightError(f"scenario {spec.name!r}: c172p descended to the ground at t=12.0 s")
    monkeypatch.setattr(testbed.flight.simulate, "fly_truth", crash)
    assert cli.main(["fly", "level", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("sins-testbed fly: error: scenario 'level': ")
    assert "descended to the ground" in err and err.count("\n") == 1


@pytest.mark.parametrize("exc", ["ValueError('a bug')", "KeyError('a bug')"])
def test_a_bug_is_a_traceback_and_exit_1(tmp_path, exc):
    code = ("import sys, testbed.commands.align as a\n"
            "def boom(*args, **kwargs):\n"
            f"    raise {exc}\n"
            "a.run_align = boom\n"
            "from testbed.cli import main\n"
            f"sys.exit(main(['align', 'x.csv', '--lat-deg', '30', '--method', 'kf', "
            f"'--out', {str(tmp_path / 'o')!r}]))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 1
    assert "Traceback (most recent call last)" in proc.stderr and "a bug" in proc.stderr
    assert "error:" not in proc.stderr.splitlines()[0]


LAT_DEG, LON_DEG, H_M = 34.0, 108.0, 400.0
ATT_RAD = np.radians([1.0, -2.0, 30.0])


def _imu_file(tmp_path, gravity):
    truth = static_base(np.radians(LAT_DEG), np.radians(LON_DEG), H_M, ATT_RAD, 60.0, 100.0)
    path = tmp_path / f"imu_{gravity}.parquet"
    write_table(ImuRecord(*increments_from_trajectory(truth, gravity=gravity)).to_frame(), path)
    return path


def _level_error_arcsec(summary):
    C = euler_to_dcm(*np.radians([summary["pitch_deg"], summary["roll_deg"],
                                  summary["yaw_deg"]]))
    C_true = euler_to_dcm(*ATT_RAD)
    phi = dcm_to_rotvec(C @ C_true.T)               # n-frame (ENU) attitude error
    return np.abs(phi[:2]).max() / ARCSEC


def test_align_gravity_model_of_the_data(tmp_path, capsys):
    """Error-free data made with Somigliana gravity: aligned with it, level to rounding;
    aligned with J2, the level tilts by the angle between the two gravity vectors."""
    path = _imu_file(tmp_path, "somigliana")
    site = ["--lat-deg", str(LAT_DEG), "--lon-deg", str(LON_DEG), "--h-m", str(H_M)]
    out = {}
    for g in ("somigliana", "j2"):
        assert cli.main(["align", str(path), *site, "--method", "coarse", "--gravity", g,
                         "--out", str(tmp_path / g)]) == 0
        out[g] = json.loads((tmp_path / g / "summary.json").read_text())
    assert out["somigliana"]["gravity"] == "somigliana"
    g_j2, g_s = (earth.gravity_n(np.radians(LAT_DEG), np.radians(LON_DEG), H_M, m)
                 for m in ("j2", "somigliana"))
    tilt = np.arccos(g_j2 @ g_s / np.linalg.norm(g_j2) / np.linalg.norm(g_s)) / ARCSEC
    assert 0.2 < tilt < 0.6                                # the deflection is sub-arcsecond
    assert _level_error_arcsec(out["somigliana"]) < 0.02
    assert _level_error_arcsec(out["j2"]) == pytest.approx(tilt, abs=0.02)
    capsys.readouterr()


def test_align_says_what_longitude_and_height_it_assumed(tmp_path, capsys):
    path = _imu_file(tmp_path, "j2")
    assert cli.main(["align", str(path), "--lat-deg", str(LAT_DEG), "--method", "coarse",
                     "--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr().out
    assert "assumed --lon-deg 0 [deg] (not given)" in out
    assert "assumed --h-m 0 [m] (not given)" in out
    assert cli.main(["align", str(path), "--lat-deg", str(LAT_DEG), "--lon-deg", "108",
                     "--h-m", "400", "--method", "coarse", "--out", str(tmp_path / "b")]) == 0
    assert "assumed" not in capsys.readouterr().out
