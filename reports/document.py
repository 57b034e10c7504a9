"""The report's content, independent of its rendering: sections of text, tables, figures.

The HTML (:mod:`reports.html`) and PDF (:mod:`reports.pdf`) writers render the
same :class:`Report`, so both files carry the same content.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd


@dataclass
class Table:
    """A table of preformatted strings (see :func:`reports.tables.fmt`)."""

    title: str
    frame: pd.DataFrame
    note: str = ""
    data: object = None   # the whole raw DataFrame, saved beside the report


@dataclass
class Figure:
    """A matplotlib figure with a caption."""

    title: str
    figure: object
    caption: str = ""


@dataclass
class Section:
    title: str
    paragraphs: list = field(default_factory=list)
    items: list = field(default_factory=list)   # Table and Figure, in order
    kind: str = "body"   # "findings" | "body" | "appendix"


@dataclass
class Report:
    title: str
    subtitle: str
    sections: list
