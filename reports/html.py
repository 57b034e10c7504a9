"""The report as one self-contained HTML file: Jinja2 template, figures inline as PNG."""

from __future__ import annotations

import base64
import io
from pathlib import Path

import jinja2

from reports.document import Table
from sinsalign.io import atomic_path

TEMPLATES = Path(__file__).with_name("templates")
DPI = 110


def _png(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _item(item):
    if isinstance(item, Table):
        return {"kind": "table", "title": item.title, "note": item.note,
                "columns": list(item.frame.columns),
                "rows": item.frame.astype(str).values.tolist()}
    return {"kind": "figure", "title": item.title, "caption": item.caption,
            "png": _png(item.figure)}


def render_html(report):
    """The HTML text of a :class:`~reports.document.Report` (autoescaped)."""
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES),
                             autoescape=True, undefined=jinja2.StrictUndefined)
    sections = [{"title": s.title, "paragraphs": s.paragraphs,
                 "blocks": [_item(i) for i in s.items]} for s in report.sections]
    return env.get_template("report.html.j2").render(
        report={"title": report.title, "subtitle": report.subtitle, "sections": sections})


def write_html(report, path):
    """Write the report's HTML to ``path`` (whole or not at all); returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_text(render_html(report), encoding="utf-8")
    return Path(path)
