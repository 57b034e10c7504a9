"""Study reports from stored campaign results: one HTML file and one PDF, same content.

``write_report(DIR)`` reads a study or campaign directory (see
:mod:`testbed.campaigns.runner`), builds the sections of each campaign with the builder
registered for its run kind in :data:`SECTION_BUILDERS` (falling back to a
per-metric statistics table) and writes ``DIR/report.html`` and
``DIR/report.pdf``. A ``study all`` directory gets one report of all its studies.
Nothing here flies or simulates anything.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

from reports.data import load, study_dirs
from reports.document import Report, Section
from reports.sections.generic import failed_section, generic_sections
from reports.sections.static import observability_sections, static_findings, static_sections
from reports.sections.transfer import transfer_sections

#: Run kind -> function(CampaignData) -> list of Section.
SECTION_BUILDERS = {"static": static_sections, "observability": observability_sections,
                    "transfer": transfer_sections}
#: Study name -> function(list of CampaignData) -> findings Section or None (the first page).
FINDINGS = {"static": static_findings}


def build_report(directory):
    """The :class:`~reports.document.Report` of a study, campaign or ``study all`` directory."""
    studies = study_dirs(directory)
    if studies:
        return _combined([build_report(d) for d in studies])
    title, meta, campaigns = load(directory)
    findings = FINDINGS.get(meta.get("study"), lambda _: None)(campaigns)
    sections = [findings] if findings else []
    for data in campaigns:
        sections += SECTION_BUILDERS.get(data.kind, generic_sections)(data)
    sections += [failed_section(data) for data in campaigns]
    git = meta.get("git", {})
    subtitle = (f"sins-testbed {meta.get('versions', {}).get('sins-testbed')}, git "
                f"{(git.get('revision') or 'unknown')[:12]}"
                + (" (modified)" if git.get("dirty") else ""))
    return Report(title, subtitle, sections)


def _combined(reports):
    """One report of several studies: each study opens with a section listing its contents."""
    sections = []
    for rep in reports:
        contents = "; ".join(s.title for s in rep.sections)
        sections.append(Section(f"Study: {rep.title}", [f"Contents: {contents}."]))
        sections += rep.sections
    return Report(f"sins-testbed studies ({len(reports)})", reports[0].subtitle, sections)


def write_report(directory):
    """Write ``report.html`` and ``report.pdf`` into ``directory``; returns both paths."""
    from reports.html import write_html
    from reports.pdf import write_pdf

    d = Path(directory)
    # Every figure stays open until both files are written (a combined report has ~100).
    with plt.rc_context({"figure.max_open_warning": 0}):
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
