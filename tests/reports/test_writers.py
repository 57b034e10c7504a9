"""HTML and PDF writers: the file appears whole or not at all, with the report's content."""

import pandas as pd
import pytest

from reports.document import Report, Section, Table
from reports.html import write_html
from reports.pdf import write_pdf
from reports.tables import rms


def _report():
    table = Table("Numbers", pd.DataFrame({"item": ["a"], "value": ["1.23"]}), "a note")
    return Report("Title", "sub", [Section("First section", ["A paragraph 42."], [table])])


def test_html_has_the_content_and_leaves_no_temporary(tmp_path):
    path = write_html(_report(), tmp_path / "report.html")
    text = path.read_text(encoding="utf-8")
    assert "First section" in text and "A paragraph 42." in text and "1.23" in text
    assert [p.name for p in tmp_path.iterdir()] == ["report.html"]


def test_pdf_is_written_whole(tmp_path):
    path = write_pdf(_report(), tmp_path / "report.pdf")
    assert path.read_bytes()[:5] == b"%PDF-"
    assert [p.name for p in tmp_path.iterdir()] == ["report.pdf"]


def test_a_failed_write_keeps_the_old_file(tmp_path):
    path = tmp_path / "report.html"
    path.write_text("old")
    broken = Report("Title", "sub", [Section("s", [], [object()])])
    with pytest.raises(AttributeError):
        write_html(broken, path)
    assert path.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["report.html"]


def test_rms_of_the_finite_values():
    assert rms([3.0, 4.0, float("nan")]) == pytest.approx(12.5 ** 0.5, rel=1e-15)
    assert rms([float("nan")]) != rms([float("nan")])  # NaN when there is none
