"""The report as a PDF (matplotlib PdfPages): A4 pages of text and tables, one page per figure.

Text and tables flow down the page and continue on the next one (a split
table repeats its header). Figures are drawn at 200 dpi on their own page with
their title and caption, so every page is A4.
"""

from __future__ import annotations

import io
import textwrap
from pathlib import Path

import matplotlib.image as mpimg
import matplotlib.pyplot as plt
from matplotlib.backends.backend_pdf import PdfPages

from reports.document import Table
from sinsalign.io import atomic_path

A4 = (8.27, 11.69)
MARGIN = 0.06                  # page fraction
LINE = 0.0155                  # one line of 8 pt text, page fraction
TABLE_FONT = 6.5
CELL_CHARS = 48                # wrap table cells longer than this
TEXT_CHARS = 105               # wrap paragraphs at this width


class _Flow:
    """A cursor moving down A4 pages; starts a new page when a block does not fit."""

    def __init__(self, pdf, header):
        self.pdf, self.header = pdf, header
        self.fig, self.y = None, 0.0

    def _new_page(self):
        self.close()
        self.fig = plt.figure(figsize=A4)
        self.fig.text(MARGIN, 1 - MARGIN / 2, self.header, fontsize=7, color="0.4")
        self.y = 1 - MARGIN

    def need(self, height):
        if self.fig is None or self.y - height < MARGIN:
            self._new_page()

    def text(self, text, size=8, weight="normal", width=TEXT_CHARS):
        lines = textwrap.wrap(text, width) or [""]
        scale = size / 8
        for line in lines:
            self.need(LINE * scale)
            self.fig.text(MARGIN, self.y, line, fontsize=size, weight=weight, va="top")
            self.y -= LINE * scale
        self.y -= 0.3 * LINE

    def room(self):
        return self.y - MARGIN

    def close(self):
        if self.fig is not None:
            self.pdf.savefig(self.fig)
            plt.close(self.fig)
            self.fig = None


def _wrap_row(row):
    cells = [textwrap.fill(str(c), CELL_CHARS) for c in row]
    return cells, max(c.count("\n") + 1 for c in cells)


def _draw_table(flow, title, columns, rows):
    """Draw rows (already wrapped) with a header; split over pages as needed."""
    header, head_lines = _wrap_row(columns)
    wrapped = [_wrap_row(r) for r in rows]
    row_h = LINE * TABLE_FONT / 8 * 1.25
    start = 0
    while start < len(wrapped) or start == 0:
        flow.need(row_h * (head_lines + wrapped[0][1] if wrapped else head_lines) + 2 * LINE)
        flow.text(title if start == 0 else f"{title} (continued)", size=8, weight="bold")
        avail = flow.room() - row_h * head_lines
        stop, used = start, 0.0
        while stop < len(wrapped) and used + wrapped[stop][1] * row_h <= avail:
            used += wrapped[stop][1] * row_h
            stop += 1
        stop = max(stop, start + 1) if wrapped else stop
        chunk = wrapped[start:stop]
        height = row_h * (head_lines + sum(n for _, n in chunk))
        ax = flow.fig.add_axes([MARGIN, flow.y - height, 1 - 2 * MARGIN, height])
        ax.axis("off")
        cells = [c for c, _ in chunk] or [[""] * len(columns)]
        widths = [max(max(len(line) for line in str(v).split("\n")) for v in col) + 1
                  for col in zip(header, *cells)]
        table = ax.table(cellText=cells, colLabels=header, loc="upper left",
                         colWidths=[w / sum(widths) for w in widths], cellLoc="left")
        table.auto_set_font_size(False)
        table.set_fontsize(TABLE_FONT)
        lines = [head_lines] + [n for _, n in chunk]
        for (r, _), cell in table.get_celld().items():
            cell.set_height(lines[r] * row_h / height)
            if r == 0:
                cell.set_facecolor("#eeeeee")
        flow.y -= height + LINE
        start = stop
        if start >= len(wrapped):
            break


def _figure_page(pdf, header, item):
    buf = io.BytesIO()
    item.figure.savefig(buf, format="png", dpi=200)
    buf.seek(0)
    image = mpimg.imread(buf)
    page = plt.figure(figsize=A4)
    page.text(MARGIN, 1 - MARGIN / 2, header, fontsize=7, color="0.4")
    page.text(MARGIN, 1 - MARGIN, item.title, fontsize=11, weight="bold", va="top")
    h, w = image.shape[:2]
    width = 1 - 2 * MARGIN
    height = width * h / w * A4[0] / A4[1]
    top = 1 - MARGIN - 2 * LINE
    ax = page.add_axes([MARGIN, top - height, width, height])
    ax.imshow(image)
    ax.axis("off")
    caption = textwrap.wrap(item.caption, TEXT_CHARS)
    for i, line in enumerate(caption):
        page.text(MARGIN, top - height - (i + 1) * LINE, line, fontsize=8, va="top")
    pdf.savefig(page)
    plt.close(page)


def write_pdf(report, path):
    """Write the :class:`~reports.document.Report` as a PDF (whole or not at all); returns
    the path."""
    header = f"{report.title} - {report.subtitle}"
    with atomic_path(path) as tmp, PdfPages(tmp) as pdf:
        flow = _Flow(pdf, header)
        flow.need(1.0)
        flow.text(report.title, size=16, weight="bold", width=60)
        flow.text(report.subtitle, size=9)
        for section in report.sections:
            flow.need(6 * LINE)
            flow.y -= LINE
            flow.text(section.title, size=12, weight="bold", width=70)
            for paragraph in section.paragraphs:
                flow.text(paragraph)
            for item in section.items:
                if isinstance(item, Table):
                    _draw_table(flow, item.title, list(item.frame.columns),
                                item.frame.astype(str).values.tolist())
                    if item.note:
                        flow.text(item.note, size=7)
                else:
                    flow.close()
                    _figure_page(pdf, header, item)
        flow.close()
    return Path(path)
