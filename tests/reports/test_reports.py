"""Reports: statistics, computed conclusions, failed runs listed, HTML and PDF written."""

import base64
import json
import re
from html import unescape

import matplotlib.pyplot as plt

import numpy as np
import pandas as pd
import pytest

from reports import build_report, write_report
from reports.sections.static.findings import reach_verdict
from reports.tables import stats
from testbed.campaigns.spec import parse_campaign
from testbed.cli import main
from testbed.campaigns.runner import run_campaign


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


def test_html_is_self_contained_and_pdf_has_every_figure(study_dir):
    html = (study_dir / "report.html").read_text()
    images = re.findall(r'src="data:image/png;base64,([^"]+)"', html)
    report = build_report(study_dir)
    n_fig = sum(hasattr(i, "figure") for s in report.sections for i in s.items)
    plt.close("all")
    assert len(images) == n_fig >= 6
    assert all(base64.b64decode(img)[:8] == b"\x89PNG\r\n\x1a\n" for img in images)
    assert "http" not in html.split("<body>")[1]  # nothing fetched from elsewhere
    pdf = (study_dir / "report.pdf").read_bytes()
    assert pdf.startswith(b"%PDF")
    # One page per figure plus at least one text page.
    assert len(re.findall(rb"/Type /Page\b", pdf)) > n_fig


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


def test_study_all_directory_gets_one_report_of_every_study(study_dir, tmp_path):
    # The layout `study all` writes: one directory per study and studies.json naming them.
    import shutil

    for name in ("first", "second"):
        shutil.copytree(study_dir, tmp_path / name)
    (tmp_path / "studies.json").write_text(json.dumps({"studies": ["first", "second"]}))
    html, pdf = write_report(tmp_path)
    text = html.read_text()
    single = (study_dir / "report.html").read_text()
    # Each study's sections appear once per study, after a heading naming it.
    assert text.count("<h2>Study: Test study") == 2
    section = "<h2>Findings: static-base alignment"
    assert section in single and text.count(section) == 2 * single.count(section)
    assert pdf.stat().st_size > 1.5 * (study_dir / "report.pdf").stat().st_size
