"""The report as one self-contained HTML file: Jinja2 template, figures inline as SVG.

The same HTML is the source of the PDF (:mod:`reports.pdf`): its print style sheet
lays out A4 pages with a running header, page numbers and a table of contents
with page numbers.
"""

from __future__ import annotations

import base64
import io
import re
import textwrap
from pathlib import Path

import jinja2
import matplotlib.pyplot as plt
from matplotlib.layout_engine import ConstrainedLayoutEngine

from reports.document import Table, export_tables, outline
from reports.reuse import resalt
from sinsalign.io import atomic_path

TEMPLATES = Path(__file__).with_name("templates")
#: Tables with more columns than this are set in a smaller font.
WIDE_COLUMNS = 7
#: Longer cells wrap: a column is given at most this many characters of width.
CELL_CHARS = 28
#: A cell's padding (left and right) in characters: a narrow column still holds its word.
PAD_CHARS = 2
#: A column is wide enough for its header on this many lines.
HEADER_LINES = 3
#: SVG output: text as text (small files, searchable, fonts embedded by the PDF renderer;
#: path simplification is part of the figures' style, reports.figures.STYLE).
SVG_STYLE = {"svg.fonttype": "none"}


def fit_title(fig):
    """Wrap a suptitle wider than the figure onto several lines and lay the figure out
    again, so no title is cut at the figure's edge."""
    title = getattr(fig, "_suptitle", None)
    if title is None or not title.get_text():
        return
    renderer = fig.canvas.get_renderer()
    width = title.get_window_extent(renderer).width
    room = 0.96 * fig.bbox.width
    if width <= room:
        return
    text = title.get_text().replace("\n", " ")
    chars = max(20, int(len(text) * room / width))
    title.set_text(textwrap.fill(text, chars))
    if not isinstance(fig.get_layout_engine(), ConstrainedLayoutEngine):  # that one adapts
        fig.tight_layout()


#: An SVG group's opening or closing tag (figures' text is escaped: no "<" inside).
_GROUP_TAG = re.compile(r"<g\b([^>]*?)(/?)>|</g>")
#: Attributes of a group that does nothing: none, or its id only.
_INERT = re.compile(r'\s*(id="([^"]*)")?\s*')
#: A reference to an element id.
_REFERENCE = re.compile(r'(?:url\(#|href="#)([^")]+)')


def flatten_groups(text):
    """The SVG without the groups that carry no attribute but an id nobody references
    (matplotlib wraps every tick, line and label in two or three of them): the same
    drawing with about a third fewer elements, which the PDF renderer walks one by one."""
    out, keep, last = [], [], 0
    referenced = set(_REFERENCE.findall(text))
    for m in _GROUP_TAG.finditer(text):
        if m.group(0) == "</g>":
            drop = not keep.pop()
        else:
            inert = _INERT.fullmatch(m.group(1))
            drop = inert is not None and inert.group(2) not in referenced
            if not m.group(2):           # not an empty <g .../>: its </g> comes later
                keep.append(not drop)
        if drop:
            out.append(text[last:m.start()])
            last = m.end()
    out.append(text[last:])
    return "".join(out)


def svg(fig, salt):
    """The figure as an ``<svg>`` element; ``salt`` makes its element ids unique in the
    page (several figures share one HTML document) and repeatable."""
    fit_title(fig)
    buf = io.StringIO()
    with plt.rc_context({**SVG_STYLE, "svg.hashsalt": salt}):
        fig.savefig(buf, format="svg", metadata={"Date": None})
    text = buf.getvalue()
    return flatten_groups(text[text.index("<svg"):])


def column_widths(frame):
    """Column widths [% of the table] from the text they hold: the longest cell (up to
    :data:`CELL_CHARS`, longer ones wrap) or its header (on up to :data:`HEADER_LINES`
    lines, no word broken), plus the padding. Given to the
    table as a fixed layout, they make every table fit the page width, and WeasyPrint
    need not measure every cell to choose them."""
    chars = []
    for col in frame.columns:
        cells = frame[col].astype(str)
        longest = int(cells.str.len().max()) if len(cells) else 0
        # the header on at most HEADER_LINES lines, none of its words broken
        head = max(max((len(w) for w in str(col).split()), default=1),
                   -(-len(str(col)) // HEADER_LINES))
        chars.append(max(3, head, min(longest, CELL_CHARS)) + PAD_CHARS)
    total = sum(chars)
    return [round(100 * c / total, 2) for c in chars]


def _is_number(text):
    try:
        float(text.replace("−", "-"))
    except ValueError:
        return text in ("-", "", "never")
    return True


def text_columns(frame):
    """Whether each column holds text (set flush left) rather than numbers (flush right)."""
    return [not all(_is_number(str(v)) for v in frame[c]) for c in frame.columns]


def _block(block):
    item = block.item
    if isinstance(item, Table):
        return {"kind": "table", "number": block.number, "title": item.title,
                "note": item.note, "file": block.file,
                "n_data": None if item.data is None else len(item.data),
                "columns": [str(c) for c in item.frame.columns],
                "widths": column_widths(item.frame), "text": text_columns(item.frame),
                "rows": item.frame.astype(str).values.tolist(),
                "wide": len(item.frame.columns) > WIDE_COLUMNS}
    salt = f"fig{block.number}"
    drawn = (resalt(item.figure, salt) if isinstance(item.figure, str)
             else svg(item.figure, salt))
    return {"kind": "figure", "number": block.number, "title": item.title,
            "caption": item.caption, "svg": drawn}


def page(report):
    """The template's view of a :class:`~reports.document.Report`: its outline with every
    figure drawn as SVG (once, for both the HTML and the PDF)."""
    headings = [{"id": h.id, "title": h.title, "level": h.level, "kind": h.kind,
                 "role": h.role, "subtitle": h.subtitle, "paragraphs": h.paragraphs,
                 "blocks": [_block(b) for b in h.blocks]} for h in outline(report)]
    return {"title": report.title, "subtitle": report.subtitle, "headings": headings}


#: An element's tag with its ``style`` attribute.
_STYLED_TAG = re.compile(r'<[a-zA-Z][^>]*?\sstyle="[^"]*"[^>]*>')


def _style_to_attributes(match):
    tag = match.group(0)
    style = re.search(r'\sstyle="([^"]*)"', tag)
    present = set(re.findall(r'\s([\w:-]+)="', tag))
    attrs, kept = [], []
    for declaration in style.group(1).split(";"):
        name, _, value = (x.strip() for x in declaration.partition(":"))
        if not name:
            continue
        (kept if name in present else attrs).append((name, value))
    text = "".join(f' {k}="{v}"' for k, v in attrs)
    if kept:
        text += ' style="' + "; ".join(f"{k}: {v}" for k, v in kept) + '"'
    return tag[:style.start()] + text + tag[style.end():]


def presentation_attributes(svg_text):
    """The SVG with each ``style="a: b; c: d"`` as the presentation attributes ``a="b"
    c="d"`` (the same drawing: matplotlib writes only properties that are also
    attributes). WeasyPrint reads attributes as they are but runs its CSS tokenizer over
    every style attribute (about a tenth of the PDF time of the quick matching study)."""
    return _STYLED_TAG.sub(_style_to_attributes, svg_text)


def _data_uri(svg_text):
    """The PDF's image of a figure (see :func:`presentation_attributes`)."""
    svg_text = presentation_attributes(svg_text)
    return "data:image/svg+xml;base64," + base64.b64encode(svg_text.encode()).decode("ascii")


def render_html(view, inline=True):
    """The HTML text (autoescaped) of a :func:`page` view.

    ``inline``: figures as inline ``<svg>`` elements (the HTML file); otherwise as
    SVG images (the PDF's source: WeasyPrint then draws each figure without running the
    page's CSS cascade over every SVG element, which halves its time).
    """
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES),
                             autoescape=True, undefined=jinja2.StrictUndefined)
    env.filters["data_uri"] = _data_uri
    return env.get_template("report.html.j2").render(report=view, inline=inline)


def write_html(report, path, view=None):
    """Write the report's HTML to ``path`` (whole or not at all) and the raw data of its
    tables beside it (``tables/``); returns the path. ``view`` is its :func:`page` when
    the caller has it already."""
    view = page(report) if view is None else view
    text = render_html(view)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    export_tables(outline(report), Path(path).parent)
    return Path(path)
