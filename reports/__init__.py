"""Study reports from stored campaign results: one HTML file and one PDF, same content.

``write_report(DIR)`` reads a study or campaign directory (see
:mod:`testbed.runner`), builds the sections of each campaign with the builder
registered for its run kind in :data:`SECTION_BUILDERS` (falling back to a
per-metric statistics table) and writes ``DIR/report.html`` and
``DIR/report.pdf``. Nothing here flies or simulates anything.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

from .data import load
from .document import Report
from .generic import failed_section, generic_sections
from .static import observability_sections, static_sections
from .transfer import transfer_sections

#: Run kind -> function(CampaignData) -> list of Section.
SECTION_BUILDERS = {"static": static_sections, "observability": observability_sections,
                    "transfer": transfer_sections}


def build_report(directory):
    """The :class:`~reports.document.Report` of a study or campaign directory."""
    title, meta, campaigns = load(directory)
    sections = []
    for data in campaigns:
        sections += SECTION_BUILDERS.get(data.kind, generic_sections)(data)
    sections += [failed_section(data) for data in campaigns]
    git = meta.get("git", {})
    subtitle = (f"sins-testbed {meta.get('versions', {}).get('sins-testbed')}, git "
                f"{(git.get('revision') or 'unknown')[:12]}"
                + (" (modified)" if git.get("dirty") else ""))
    return Report(title, subtitle, sections)


def write_report(directory):
    """Write ``report.html`` and ``report.pdf`` into ``directory``; returns both paths."""
    from .html import write_html
    from .pdf import write_pdf

    d = Path(directory)
    report = build_report(d)
    try:
        html = write_html(report, d / "report.html")
        pdf = write_pdf(report, d / "report.pdf")
    finally:
        for section in report.sections:
            for item in section.items:
                if hasattr(item, "figure"):
                    plt.close(item.figure)
    return html, pdf
