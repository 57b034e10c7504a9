"""The design study: its cases and sizes, left out of ``study all``; a small one end to end on
JSBSim, whose report ``sins-testbed report`` draws again from the stored cases."""

import json

import pytest

from testbed import cli
from testbed.campaigns import studies
from testbed.design import study as design_study


def test_design_is_a_study_that_study_all_leaves_out():
    assert studies.get_study("design").run is not None
    assert "design" in cli.STUDIES
    assert [s.name for s in studies.STUDIES.values() if s.in_all] == [
        "static", "matching", "motion", "vibration", "filter-period", "flexure", "master-error"]


def test_cases_cover_both_platforms_and_grades_at_both_sizes():
    cases = {(c.platform, c.slave_grade): c.target_arcmin for c in design_study.CASES}
    assert cases == {("737", "tactical"): 1.0, ("737", "mems"): 3.0,
                     ("A4", "tactical"): 1.0, ("A4", "mems"): 3.0}
    quick = design_study.case_settings(design_study.CASES[3], True)
    full = design_study.case_settings(design_study.CASES[3], False)
    assert (quick.platform, quick.slave_grade, quick.target_arcmin) == ("A4", "mems", 3.0)
    assert (quick.budget, quick.seeds, quick.duration_s) == (16, 4, 120.0)
    assert (full.budget, full.seeds, full.duration_s) == (60, 10, 300.0)
    assert quick.budget > quick.top + quick.sample


def test_only_a_design_study_directory_is_one(tmp_path):
    assert not design_study.is_design_study(tmp_path)
    (tmp_path / "study.json").write_text(json.dumps({"study": "design"}))
    assert design_study.is_design_study(tmp_path)
    (tmp_path / "study.json").write_text(json.dumps({"study": "static"}))
    assert not design_study.is_design_study(tmp_path)


@pytest.mark.slow
def test_small_design_study_end_to_end(tmp_path, monkeypatch, capsys):
    cases = (design_study.DesignCase("737", "tactical", 1.0),
             design_study.DesignCase("A4", "mems", 3.0))
    monkeypatch.setattr(design_study, "CASES", cases)
    monkeypatch.setitem(design_study.SIZES, True, {"budget": 4, "duration_s": 60.0, "seeds": 2,
                                                   "top": 1, "sample": 1})
    out = tmp_path / "design"
    assert cli.main(["study", "design", "--quick", "--workers", "2", "--out", str(out)]) == 0
    assert json.loads((out / "study.json").read_text())["study"] == "design"
    for case in cases:
        summary = json.loads((out / case.name / "design.json").read_text())
        assert summary["screened"] == 5 and summary["settings"]["target_arcmin"] == (
            case.target_arcmin)
        assert (out / case.name / "report.pdf").stat().st_size > 0
    html = (out / "report.html").read_text(encoding="utf-8")
    for words in ("Findings: manoeuvre design", "737, tactical slave, 1 arcmin",
                  "A4, mems slave, 3 arcmin", "737-tactical/report.html"):
        assert words in html
    # Drawn again from the stored cases alone.
    (out / "report.pdf").unlink()
    assert cli.main(["report", str(out)]) == 0
    assert (out / "report.pdf").stat().st_size > 0
