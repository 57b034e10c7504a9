"""The design command: bad settings in one line; a small design end to end on JSBSim, whose
best scenario flies with ``fly`` and aligns with ``transfer`` as the design said."""

import json

import pytest

from aircraft_scenarios import load_scenario
from testbed import cli


@pytest.mark.parametrize("args, words", [
    (["--budget", "2"], "--budget 2: needs at least 4"),
    (["--seeds", "1"], "--seeds 1"),
    (["--target-arcmin", "0"], "--target-arcmin 0"),
    (["--duration-s", "10"], "--duration-s 10"),
])
def test_bad_settings_are_one_line(tmp_path, capsys, args, words):
    assert cli.main(["design", "--out", str(tmp_path / "d"), *args]) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1


@pytest.mark.slow
def test_small_design_end_to_end_and_its_scenario_flies(tmp_path, capsys):
    out = tmp_path / "design"
    argv = ["design", "--budget", "6", "--seeds", "2", "--duration-s", "60",
            "--workers", "2", "--out", str(out)]
    assert cli.main(argv) == 0
    summary = json.loads((out / "design.json").read_text())
    for name in ("report.html", "report.pdf", "screening.parquet", "confirmed.parquet"):
        assert (out / name).stat().st_size > 0
    assert summary["screened"] == 7                 # 6 proposed + the reference
    if "best" not in summary:
        pytest.skip("no candidate reached the target in 60 s (the report says so)")
    spec = load_scenario(out / "best.toml")
    assert spec.duration_s == 60.0 and spec.sensors.slave_grade == "tactical"
    # A rerun resumes: no run is repeated (the same candidates are proposed again).
    runs = sorted(p.name for p in (out / "screening" / "runs").iterdir())
    assert cli.main(argv) == 0
    assert sorted(p.name for p in (out / "screening" / "runs").iterdir()) == runs
    run = tmp_path / "run"
    assert cli.main(["fly", str(out / "best.toml"), "--out", str(run)]) == 0
    best = summary["best"]
    assert cli.main(["transfer", str(run), *best["transfer_options"].split(),
                     "--out", str(tmp_path / "align")]) == 0
