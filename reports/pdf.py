"""The report as a PDF: its HTML (:mod:`reports.html`) laid out on A4 pages by WeasyPrint.

The print style sheet of the template gives the running header (report title, and
the study in a combined report), page numbers and the table of contents' page
numbers; figures stay vector (inline SVG) and their text stays text.
"""

from __future__ import annotations

import logging
from pathlib import Path

from reports.html import page, render_html
from sinsalign.io import atomic_path


def write_pdf(report, path, view=None):
    """Write the :class:`~reports.document.Report` as a PDF (whole or not at all); returns
    the path. ``view`` is its :func:`reports.html.page` when the caller has it already."""
    import weasyprint  # heavy (pango, fonts): only when a PDF is written

    # WeasyPrint reports every CSS property it does not know at WARNING level; the
    # template's screen-only rules are meant for browsers.
    logging.getLogger("weasyprint").setLevel(logging.ERROR)
    text = render_html(page(report) if view is None else view, inline=False)
    with atomic_path(path) as tmp:
        weasyprint.HTML(string=text, base_url=str(Path(path).parent)).write_pdf(tmp)
    return Path(path)
