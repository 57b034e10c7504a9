"""HTML and PDF writers: the file appears whole or not at all, with the report's content;
figures are vector and numbered, tables numbered and exported whole, the contents listed."""

import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
import zlib

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from reports.document import Figure, Report, Section, Table, arrange, flat, outline
from reports.html import (column_widths, flatten_groups, page, presentation_attributes,
                          render_html, svg, text_columns, write_html)
from reports.pdf import write_pdf
from reports.tables import formatted, rms

A4_PT = (595.28, 841.89)   # 210 x 297 mm in PDF points


def _figure(title="a figure", n=200):
    fig, ax = plt.subplots(figsize=(6.5, 3.0))
    t = np.linspace(0.0, 10.0, n)
    ax.plot(t, np.sin(t), label="sin")
    ax.set(xlabel="time [s]", ylabel="value [1]")
    fig.suptitle(title)
    return fig


def _data():
    return pd.DataFrame({"configuration": ["a", "b", "c"], "n": [3, 4, 5],
                         "error_arcmin": [1.0 / 3.0, np.nan, 2.5e-7],
                         "never": [np.inf, 1.0, -np.inf]})


def _report():
    data = _data()
    table = Table("Numbers", pd.DataFrame({"item": ["a"], "value": ["1.23"]}), "a note")
    whole = Table("Errors per configuration", formatted(data), "Seeds' RMS.", data=data)
    return Report("Title", "sub", [
        Section("First section", ["A paragraph 42."], [table, Figure("Sine", _figure())]),
        Section("Second section", ["More."], [Figure("Cosine", _figure("cos"), "Its caption."),
                                              whole])])


def _pdf_streams(pdf_bytes):
    """The PDF's raw bytes followed by every Flate stream decompressed (object streams hold
    the dictionaries of a compressed PDF)."""
    out = [pdf_bytes]
    for m in re.finditer(rb"stream\r?\n(.*?)endstream", pdf_bytes, re.S):
        try:
            out.append(zlib.decompress(m.group(1)))
        except zlib.error:
            pass
    return b"\n".join(out)


def test_html_inlines_svg_figures_and_numbers_figures_and_tables(tmp_path):
    path = write_html(_report(), tmp_path / "report.html")
    text = path.read_text(encoding="utf-8")
    assert "First section" in text and "A paragraph 42." in text and "1.23" in text
    assert text.count("<svg") == 2 and "<img" not in text and "data:image/png" not in text
    assert "Figure 1. Sine" in text and "Figure 2. Cosine" in text and "Its caption." in text
    assert "Table 1. Numbers" in text and "Table 2. Errors per configuration" in text
    # The table of contents links every section to its heading.
    for title in ("First section", "Second section"):
        anchor = re.search(rf'<a href="#([^"]+)">{title}</a>', text).group(1)
        assert f'id="{anchor}"' in text
    # The SVG element ids of the two figures do not collide.
    ids = re.findall(r'<clipPath id="([^"]+)"', text)
    assert ids and len(ids) == len(set(ids))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.html", "tables"]


def test_tables_are_exported_whole_and_named_in_their_note(tmp_path):
    write_html(_report(), tmp_path / "report.html")
    text = (tmp_path / "report.html").read_text(encoding="utf-8")
    stem = tmp_path / "tables" / "02-errors-per-configuration"
    assert "Seeds&#39; RMS. Whole data (3 rows): tables/02-errors-per-configuration.csv " \
           "and .parquet." in text
    assert sorted(p.name for p in (tmp_path / "tables").iterdir()) == [
        "02-errors-per-configuration.csv", "02-errors-per-configuration.parquet"]
    pd.testing.assert_frame_equal(pd.read_parquet(stem.with_suffix(".parquet")), _data())
    pd.testing.assert_frame_equal(pd.read_csv(stem.with_suffix(".csv")), _data())
    # A rendering with other tables leaves no file of the earlier one behind.
    write_html(Report("T", "s", [Section("only", ["text"])]), tmp_path / "report.html")
    assert not (tmp_path / "tables").exists()


def test_an_indexed_table_keeps_its_index_and_level_names():
    frame = pd.DataFrame({"scheme": ["v", "v", "a"], "level": ["low", "high", "low"],
                          "rms": [1.0, 2.0, 3.0]})
    pivot = frame.pivot_table(index="scheme", columns="level", values=["rms"])
    out = flat(pivot)
    assert list(out.columns) == ["scheme", "rms / high", "rms / low"]
    assert out["rms / low"].tolist() == [3.0, 1.0] and out["scheme"].tolist() == ["a", "v"]
    assert flat(frame).equals(frame)


def test_pdf_is_a4_vector_with_page_numbers_and_a_contents_page(tmp_path):
    path = write_pdf(_report(), tmp_path / "report.pdf")
    pdf = path.read_bytes()
    assert pdf[:5] == b"%PDF-" and [p.name for p in tmp_path.iterdir()] == ["report.pdf"]
    body = _pdf_streams(pdf)
    assert not re.search(rb"/Subtype\s*/Image", body)       # no raster image anywhere
    boxes = re.findall(rb"/MediaBox\s*\[\s*0 0 ([\d.]+) ([\d.]+)", body)
    assert boxes and all((float(w), float(h)) == pytest.approx(A4_PT, abs=0.01)
                         for w, h in boxes)
    if shutil.which("pdftotext") is None:
        pytest.skip("pdftotext (poppler-utils) is needed to read the PDF's text")
    pages = subprocess.run(["pdftotext", "-layout", str(path), "-"], capture_output=True,
                           text=True, check=True).stdout.split("\f")[:-1]
    n = len(pages)
    assert all(f"page {k} of {n}" in p for k, p in enumerate(pages, start=1))
    assert all("Title" in p for p in pages[1:])                # running header
    # The contents give each section's page: where its heading is.
    for title in ("First section", "Second section"):
        listed = int(re.search(rf"{title}\s*\.*\s*(\d+)", pages[0]).group(1))
        assert title in pages[listed - 1] and listed > 1
    assert "Figure 1. Sine" in "".join(pages) and "Table 2. Errors per" in "".join(pages)


def test_outline_orders_kinds_drops_empty_sections_and_heads_the_appendix():
    sections = arrange([Section("b1", ["x"]), Section("a1", ["x"], kind="appendix"),
                        Section("empty"), Section("f", ["x"], kind="findings"),
                        Section("b2", [], [Table("t", pd.DataFrame({"c": ["1"]}))]),
                        Section("a2", ["y"], kind="appendix")])
    assert [s.title for s in sections] == ["f", "b1", "b2", "a1", "a2"]
    heads = outline(Report("R", "s", sections))
    assert [(h.title, h.level, h.role) for h in heads] == [
        ("f", 2, "section"), ("b1", 2, "section"), ("b2", 2, "section"),
        ("Appendix", 2, "appendix"), ("a1", 3, "section"), ("a2", 3, "section")]
    with pytest.raises(ValueError, match="kind 'annex'"):
        Section("x", kind="annex")


def test_a_combined_report_has_a_part_per_study_and_numbers_through():
    first, second = _report(), _report()
    second.sections[0].kind = "findings"
    combined = Report("All", "s", [], [first, second])
    heads = outline(combined)
    parts = [h for h in heads if h.role == "part"]
    assert [(h.title, h.level) for h in parts] == [("Title", 2), ("Title", 2)]
    assert {h.level for h in heads if h.role == "section"} == {3}
    numbers = [(type(b.item).__name__, b.number) for h in heads for b in h.blocks]
    assert numbers == [("Table", 1), ("Figure", 1), ("Figure", 2), ("Table", 2),
                       ("Table", 3), ("Figure", 3), ("Figure", 4), ("Table", 4)]
    html = render_html(page(combined))
    assert html.count('<h2 class="part"') == 2 and html.count('<li class="l2">') == 2
    assert html.count('<li class="l3">') == 4 and "Figure 4. Cosine" in html
    plt.close("all")


def test_a_long_figure_title_is_wrapped_to_the_figure_width_above_the_panels():
    fig, axes = plt.subplots(3, 2, figsize=(6.5, 7.2))
    for ax in axes.flat:
        ax.plot([0.0, 1.0])
        ax.set_title("panel")
    fig.suptitle("a title far longer than the width of the figure allows, " * 3)
    fig.tight_layout()
    svg(fig, "x")
    renderer = fig.canvas.get_renderer()
    title = fig._suptitle.get_window_extent(renderer)
    assert fig._suptitle.get_text().count("\n") >= 1 and title.width <= fig.bbox.width
    assert all(title.y0 >= ax.get_tightbbox(renderer).y1 for ax in axes.flat)
    plt.close(fig)


def test_column_widths_follow_the_text_and_cap_long_cells():
    frame = pd.DataFrame({"configuration": ["x" * 100], "n": ["3"]})
    assert column_widths(frame) == pytest.approx([100 * 30 / 35, 100 * 5 / 35], abs=0.01)
    # a long header of short values: room for it on three lines
    frame = pd.DataFrame({"a": ["x" * 10], "time to 1 mrad, mean ± std": ["-"]})
    assert column_widths(frame) == pytest.approx([100 * 12 / 23, 100 * 11 / 23], abs=0.01)


def test_text_columns_are_told_from_number_columns():
    frame = pd.DataFrame({"item": ["a", "b"], "value": ["1.5", "-"], "n": ["3", "1e+03"],
                          "mixed": ["2", "two"]})
    assert text_columns(frame) == [True, False, False, True]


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


def test_flatten_groups_drops_only_groups_that_do_nothing():
    """matplotlib's id-only wrappers go; a group with a transform, a style or an id that
    something references stays, with its content; the figure's SVG stays well formed."""
    text = ('<svg><g id="figure_1"><g id="patch_1"><path d="M 0 0"/></g>'
            '<g id="axes_1" transform="scale(2)"><g><use xlink:href="#m1"/></g><g id="e"/>'
            '<g id="m1"><path d="M 1 1"/></g></g></g></svg>')
    assert flatten_groups(text) == ('<svg><path d="M 0 0"/><g id="axes_1" transform="scale(2)">'
                                    '<use xlink:href="#m1"/><g id="m1"><path d="M 1 1"/></g>'
                                    '</g></svg>')
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 2], "o-")
    ax.set_yscale("log")
    raw = svg(fig, "t")
    root = ET.fromstring(raw)
    plt.close(fig)
    groups = [e for e in root.iter() if e.tag.endswith("}g")]
    assert groups and all(set(e.attrib) - {"id"} for e in groups)   # every one does something
    assert sum(e.tag.endswith("}use") for e in root.iter()) >= 4    # tick marks and markers


def test_the_pdf_figures_carry_their_style_as_attributes():
    """Each style declaration becomes the attribute of the same name (one the element has
    already stays in its style): the same drawing, well formed, no style attribute left."""
    tag = '<path d="M 0 0" fill="red" style="fill: none; stroke: #1f77b4; stroke-width: 1.5"/>'
    assert presentation_attributes(tag) == ('<path d="M 0 0" fill="red" stroke="#1f77b4" '
                                            'stroke-width="1.5" style="fill: none"/>')
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 2], "o--", label="a")
    ax.legend()
    ax.set_xlabel("t [s]")
    raw = svg(fig, "s")
    plt.close(fig)
    out = presentation_attributes(raw)
    styles = re.findall(r'\sstyle="([^"]*)"', raw)
    assert styles and 'style="' not in out
    before = ET.fromstring(raw).iter()
    for a, b in zip(before, ET.fromstring(out).iter()):
        declared = dict(d.split(": ", 1) for d in a.attrib.pop("style", "").split("; ") if d)
        assert b.attrib == {**a.attrib, **declared}
