"""The report's content, independent of its rendering: sections of text, tables, figures.

The HTML (:mod:`reports.html`) and PDF (:mod:`reports.pdf`) writers render the
same :class:`Report`, so both files carry the same content. The writers number
the figures and tables; :func:`outline` is that numbering, shared by both.
"""

from __future__ import annotations

import re
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

#: Section kinds in their reading order within a study.
KINDS = ("findings", "body", "appendix")


@dataclass
class Table:
    """A table of preformatted strings (see :func:`reports.tables.fmt`).

    ``data`` is the whole raw DataFrame behind it (numbers, not strings); the
    writers save it beside the report as ``tables/<NN>-<slug>.csv`` and
    ``.parquet`` and name the file in the table's note.
    """

    title: str
    frame: pd.DataFrame
    note: str = ""
    data: pd.DataFrame | None = None


@dataclass
class Figure:
    """A matplotlib figure with a caption (the writers draw the title and number).

    ``figure`` may also be the SVG text of a figure drawn for another report (a study's
    findings in the ``study all`` report, :mod:`reports.reuse`).
    """

    title: str
    figure: object
    caption: str = ""


@dataclass
class Section:
    """A titled section: paragraphs, then tables and figures in order.

    ``kind`` places it within its study: ``"findings"`` first, then ``"body"``,
    then ``"appendix"`` under an "Appendix" heading.
    """

    title: str
    paragraphs: list = field(default_factory=list)
    items: list = field(default_factory=list)   # Table and Figure, in order
    kind: str = "body"

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"section {self.title!r}: kind {self.kind!r} is not one of {KINDS}")

    @property
    def empty(self):
        return not self.paragraphs and not self.items


@dataclass
class Report:
    """A report: its sections, or for a combined report its ``parts`` (one report per study)."""

    title: str
    subtitle: str
    sections: list
    parts: list = field(default_factory=list)


def arrange(sections):
    """The sections in reading order (findings, body, appendix; stable), empty ones dropped."""
    return sorted((s for s in sections if not s.empty), key=lambda s: KINDS.index(s.kind))


def figures_of(report):
    """Every :class:`Figure` of the report, parts included, in reading order."""
    return [i for s in _all_sections(report) for i in s.items if isinstance(i, Figure)]


def close_figures(report):
    """Close the report's matplotlib figures (those given as SVG text have none)."""
    import matplotlib.pyplot as plt

    for item in figures_of(report):
        if not isinstance(item.figure, str):
            plt.close(item.figure)


def _all_sections(report):
    return list(report.sections) + [s for p in report.parts for s in _all_sections(p)]


def slug(text, limit=48):
    """A file-name part of a title: lower case letters, digits and hyphens."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")[:limit].rstrip("-") or "table"


@dataclass
class Block:
    """A numbered table or figure: ``number`` within its kind, ``file`` (tables with data:
    the exported file's stem, relative to the report)."""

    item: object
    number: int
    file: str | None = None


@dataclass
class Heading:
    """A heading of the outline with the section's content (``level``: see :func:`outline`)."""

    id: str
    title: str
    level: int
    kind: str = "body"
    role: str = "section"          # or "part" (a study), "appendix" (the Appendix heading)
    subtitle: str = ""
    paragraphs: list = field(default_factory=list)
    blocks: list = field(default_factory=list)


def outline(report):
    """The report as headings in reading order, figures and tables numbered through.

    Levels are HTML heading levels (the report's title is level 1): a single study's
    sections are level 2, with an "Appendix" heading at level 2 and its sections at
    level 3; a combined report has a level-2 heading per study and its sections one
    level down.
    """
    headings, counts = [], {"figure": 0, "table": 0}
    width = max(2, len(str(sum(isinstance(i, Table) for s in _all_sections(report)
                                for i in s.items))))

    def add_sections(sections, level, prefix):
        appendix = False
        for s in sections:
            if s.kind == "appendix" and not appendix:
                appendix = True
                headings.append(Heading(f"{prefix}appendix", "Appendix", level, "appendix",
                                        "appendix"))
            h = Heading(f"{prefix}s{len(headings) + 1}", s.title,
                        level + (s.kind == "appendix"), s.kind, paragraphs=list(s.paragraphs))
            for item in s.items:
                kind = "table" if isinstance(item, Table) else "figure"
                counts[kind] += 1
                n = counts[kind]
                file = (f"tables/{n:0{width}d}-{slug(item.title)}"
                        if kind == "table" and item.data is not None else None)
                h.blocks.append(Block(item, n, file))
            headings.append(h)

    add_sections(report.sections, 2, "")
    for k, part in enumerate(report.parts, start=1):
        headings.append(Heading(f"p{k}", part.title, 2, role="part", subtitle=part.subtitle))
        add_sections(part.sections, 3, f"p{k}-")
    return headings


def flat(data):
    """``data`` as a plain table for CSV and Parquet: a meaningful index (not the default
    0..n-1) becomes columns, and column names become strings ("a / b" for a pair of
    levels), as Parquet requires."""
    if not isinstance(data.index, pd.RangeIndex) or data.index.name is not None:
        data = data.reset_index()
    names = [" / ".join(str(x) for x in c if str(x)) if isinstance(c, tuple) else str(c)
             for c in data.columns]
    return data.set_axis(names, axis=1)


def export_tables(headings, directory):
    """Save the raw data of every numbered table of ``outline(...)`` as
    ``directory/tables/<NN>-<slug>.csv`` and ``.parquet``; returns the paths.

    The set is written to a fresh directory that then replaces ``tables/``, so no file
    of an earlier rendering (numbered differently) survives beside the new ones.
    """
    final = Path(directory) / "tables"
    tmp = Path(directory) / "tables.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    paths = []
    for h in headings:
        for b in h.blocks:
            if b.file is None:
                continue
            stem = tmp / Path(b.file).name
            data = flat(b.item.data)
            data.to_csv(stem.with_suffix(".csv"), index=False)
            data.to_parquet(stem.with_suffix(".parquet"), index=False)
            paths += [final / f"{stem.name}.csv", final / f"{stem.name}.parquet"]
    shutil.rmtree(final, ignore_errors=True)
    if paths:
        tmp.rename(final)
    else:
        tmp.rmdir()
    return paths
