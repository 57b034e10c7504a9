"""Reports: statistics, computed conclusions, failed runs listed, HTML and PDF written;
the structure: findings first, no empty section, one part per study of a combined report."""

import json
import os
import re
from html import unescape
from pathlib import Path

import matplotlib.pyplot as plt

import numpy as np
import pandas as pd
import pytest

from reports import FINDINGS, SECTION_BUILDERS, build_report, write_report
from reports.document import KINDS, Section, figures_of
from reports.sections.static.findings import reach_verdict
from reports.tables import stats
from testbed.campaigns.spec import parse_campaign
from testbed.cli import main
from testbed.campaigns.runner import run_campaign

#: A directory of stored studies (e.g. the quick ones) to check the report structure on.
STORED = os.environ.get("SINS_QUICK_STUDIES")


def test_stats_of_known_values():
    s = stats([1.0, 2.0, 3.0, 4.0, np.nan])
    assert s["n"] == 4 and s["mean"] == 2.5
    assert s["std"] == pytest.approx(np.sqrt(5 / 3), rel=1e-12)
    assert s["RMS"] == pytest.approx(np.sqrt(7.5), rel=1e-12)
    assert (s["p5"], s["p50"], s["p95"]) == pytest.approx((1.15, 2.5, 3.85), rel=1e-12)
    assert stats([np.nan])["n"] == 0


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    """A small study directory: static runs (with one failing point) + observability."""
    d = tmp_path_factory.mktemp("study")
    static = parse_campaign({
        "name": "static-small", "kind": "static", "seed": 9, "seeds": 3,
        "fixed": {"duration_s": 120.0, "rate_hz": 50.0},
        "grid": [{"method": ["coarse", "pi", "kf"]},
                 {"method": ["kf"], "two_position": [True]}]})
    obs = parse_campaign({"name": "obs", "kind": "observability",
                          "fixed": {"duration_s": 120.0},
                          "grid": {"case": ["static", "two-position"]}})
    probe = parse_campaign({"name": "probe", "kind": "probe", "seeds": 2,
                            "grid": {"fail_message": [None, "gyro model exploded"]}})
    for c in (static, obs, probe):
        run_campaign(c, d / c.name, workers=2, progress=False)
    (d / "study.json").write_text(json.dumps({
        "study": "static", "title": "Test study", "quick": True,
        "campaigns": ["static-small", "obs", "probe"]}))
    write_report(d)
    return d


def _rms(x):
    return float(np.sqrt(np.mean(np.asarray(x) ** 2)))


def test_conclusions_are_computed_from_the_index(study_dir):
    idx = pd.read_parquet(study_dir / "static-small" / "index.parquet")
    plain = idx[~idx["two_position"]]
    kf = plain[plain["method"] == "kf"]
    html = unescape((study_dir / "report.html").read_text())
    _, ratio, word = reach_verdict(kf["dev_U_arcmin"], kf["limit_U_arcmin"])
    assert f"Kalman {ratio.text(digits=2)}, {word}" in html
    pi = plain.loc[plain["method"] == "pi", "phi_U_arcmin"]
    assert f"heading error of {_rms(pi):.2g}′ RMS" in html
    assert "static: rank 9 of 12" in html and "two-position: rank 12 of 12" in html


def test_failed_runs_are_listed_with_their_message(study_dir):
    html = (study_dir / "report.html").read_text()
    failed = pd.read_parquet(study_dir / "probe" / "index.parquet").query("status == 'failed'")
    assert len(failed) == 2
    for run_id in failed["run_id"]:
        assert run_id in html
    assert html.count("RuntimeError: gyro model exploded") == 2
    assert "2 of 4 runs succeeded, 2 failed" in html


def test_html_is_self_contained_with_every_figure_numbered(study_dir):
    html = (study_dir / "report.html").read_text()
    report = build_report(study_dir)
    n_fig = len(figures_of(report))
    plt.close("all")
    assert html.count("<svg") == n_fig >= 6 and "<img" not in html
    assert [int(k) for k in re.findall(r"Figure (\d+)\. ", html)] == list(range(1, n_fig + 1))
    # Nothing fetched from elsewhere (the SVG namespaces are names, not downloads).
    assert not re.search(r'(src|href)="https?:', html)
    assert (study_dir / "report.pdf").read_bytes().startswith(b"%PDF")


def test_sections_come_in_reading_order_and_none_is_empty(study_dir):
    report = build_report(study_dir)
    plt.close("all")
    kinds = [s.kind for s in report.sections]
    assert kinds == sorted(kinds, key=KINDS.index) and "appendix" in kinds
    assert all(s.paragraphs or s.items for s in report.sections)
    # The run counts and failures are provenance: the appendix.
    assert {s.title for s in report.sections if s.kind == "appendix"} >= {
        "Runs of static-small", "Runs of obs", "Runs of probe"}


def test_the_registered_findings_open_the_study(study_dir, monkeypatch):
    seen = []

    def findings(campaigns):
        seen.append([c.spec["name"] for c in campaigns])
        return Section("Findings: t", ["Question (course notes 7.2): ..."])

    monkeypatch.setitem(FINDINGS, "static", findings)
    monkeypatch.setitem(SECTION_BUILDERS, "probe",
                        lambda data: [Section("Nothing here"), Section("Late", ["x"])])
    report = build_report(study_dir)
    plt.close("all")
    assert seen == [["static-small", "obs", "probe"]]
    assert (report.sections[0].title, report.sections[0].kind) == ("Findings: t", "findings")
    titles = [s.title for s in report.sections]
    assert "Nothing here" not in titles and "Late" in titles   # an empty section is dropped
    monkeypatch.setitem(FINDINGS, "static", lambda campaigns: None)
    assert build_report(study_dir).sections[0].kind != "findings"
    plt.close("all")


@pytest.mark.skipif(not STORED, reason="set SINS_QUICK_STUDIES to a directory of stored "
                                       "quick studies (one sub-directory per study)")
@pytest.mark.parametrize("name", sorted(p.parent.name for p in
                                        Path(STORED or ".").glob("*/study.json")))
def test_stored_studies_have_no_empty_section(name):
    report = build_report(Path(STORED) / name)
    plt.close("all")
    assert report.sections and all(s.paragraphs or s.items for s in report.sections)


def test_every_figure_axis_has_a_label_and_data(study_dir):
    report = build_report(study_dir)
    for section in report.sections:
        for item in section.items:
            if not hasattr(item, "figure"):
                continue
            for ax in item.figure.axes:
                assert ax.get_ylabel(), item.title
                assert ax.has_data(), item.title
                assert re.search(r"\[.+\]", ax.get_ylabel()), f"{item.title}: no unit"
    plt.close("all")


def test_report_cli_errors_are_one_line(tmp_path, capsys):
    assert main(["report", str(tmp_path)]) == 2
    assert "neither a study nor a campaign directory" in capsys.readouterr().err
    assert main(["study", "nosuch", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "unknown study 'nosuch'" in err


@pytest.mark.slow
def test_quick_static_study_end_to_end_and_resume(tmp_path, capsys):
    assert main(["study", "static", "--quick", "--out", str(tmp_path), "--workers", "2"]) == 0
    assert (tmp_path / "report.html").exists() and (tmp_path / "report.pdf").exists()
    idx = pd.read_parquet(tmp_path / "static-alignment" / "index.parquet")
    assert (idx["status"] == "ok").all() and idx["run_id"].is_unique
    capsys.readouterr()
    assert main(["campaign", "--help"]) == 0


def _findings_figures(html):
    """The figures of the findings section of a single study's HTML (before the next h2)."""
    start = html.index("<h2>Findings:")
    end = html.find("<h2>", start + 1)
    return html[start:end if end > 0 else None].count("<svg")


def test_study_all_directory_gets_one_report_of_every_study(study_dir, tmp_path):
    # The layout `study all` writes: one directory per study and studies.json naming them.
    import shutil

    for name in ("first", "second"):
        shutil.copytree(study_dir, tmp_path / name)
    (tmp_path / "studies.json").write_text(json.dumps({"studies": ["first", "second"]}))
    html, pdf = write_report(tmp_path)
    text = html.read_text()
    single = (study_dir / "report.html").read_text()
    # Each study is a part headed by its title, with its findings one level down and a
    # pointer to the study's own report for everything else.
    assert text.count('<h2 class="part" id="p1">Test study (quick size)</h2>') == 1
    assert text.count('>Test study (quick size)</h2>') == 2
    assert single.count("<h2>Findings: static-base alignment") == 1
    assert text.count("<h3>Findings: static-base alignment") == 2
    assert "first/report.html" in text and "second/report.pdf" in text
    assert text.count("<svg") == 2 * _findings_figures(single) > 0
    assert pdf.read_bytes().startswith(b"%PDF")


def test_study_all_reuses_the_findings_each_study_report_saved(study_dir, tmp_path,
                                                               monkeypatch):
    """The saved findings (figures as drawn SVG) come back while the study's results and
    the report code are unchanged -- no builder runs -- with ids unique in the page; a
    changed index makes the study-all report build them afresh."""
    import shutil

    from reports.reuse import FINDINGS_FILE

    assert (study_dir / FINDINGS_FILE).exists()
    for name in ("first", "second"):
        shutil.copytree(study_dir, tmp_path / name)
    (tmp_path / "studies.json").write_text(json.dumps({"studies": ["first", "second"]}))

    def fail(campaigns):
        raise AssertionError("the findings were built again")

    monkeypatch.setitem(FINDINGS, "static", fail)
    html, _ = write_report(tmp_path)
    text = html.read_text()
    single = (study_dir / "report.html").read_text()
    assert text.count("<svg") == 2 * _findings_figures(single) > 0
    ids = re.findall(r'\bid="([^"]+)"', text)
    assert len(ids) == len(set(ids))                        # two copies, no id twice
    refs = set(re.findall(r'(?:url\(#|href="#)([^")]+)', text))
    assert refs <= set(ids)                                 # every reference resolves
    # New results in one study: its findings are computed again (here: the failing stub).
    idx = pd.read_parquet(tmp_path / "second" / "obs" / "index.parquet")
    idx.iloc[::-1].to_parquet(tmp_path / "second" / "obs" / "index.parquet")
    with pytest.raises(AssertionError, match="built again"):
        build_report(tmp_path)
    plt.close("all")
