"""Study reports from stored campaign results: one HTML file and one PDF, same content.

``write_report(DIR)`` reads a study or campaign directory (see
:mod:`testbed.campaigns.runner`), opens with the study's findings (the builder
registered for its name in :data:`FINDINGS`), builds the sections of each campaign
with the builder registered for its run kind in :data:`SECTION_BUILDERS` (falling
back to a per-metric statistics table) and writes ``DIR/report.html``,
``DIR/report.pdf`` and the raw data of its tables in ``DIR/tables/``. A ``study all``
directory gets one report of all its studies, one part per study, with the findings each
study's report saved (:mod:`reports.reuse`). Nothing here flies or simulates anything.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import matplotlib.pyplot as plt

from reports.data import load, study_dirs
from reports.document import Report, Section, arrange, close_figures
from reports.reuse import findings_key, load_findings, save_findings
from reports.sections.generic import failed_section, generic_sections
from reports.sections.static import observability_sections, static_findings, static_sections
from reports.sections.transfer import transfer_sections
from reports.sections.transfer.flexure import flexure_findings
from reports.sections.transfer.master import master_findings
from reports.sections.transfer.matching import matching_findings
from reports.sections.transfer.motion import motion_findings
from reports.sections.transfer.period import period_findings
from reports.sections.transfer.vibration import vibration_findings
from testbed.campaigns.storage import STUDY_FILE

#: Run kind -> function(CampaignData) -> list of Section.
SECTION_BUILDERS = {"static": static_sections, "observability": observability_sections,
                    "transfer": transfer_sections}

#: Study name (``study.json`` "study") -> function(list of CampaignData) -> the study's
#: findings Section (or None): the question, the answer with its 95 % CIs, the figures
#: that show it. It opens the study's report.
FINDINGS: dict[str, Callable] = {
    "static": static_findings, "matching": matching_findings, "motion": motion_findings,
    "vibration": vibration_findings,
    "filter-period": period_findings, "flexure": flexure_findings,
    "master-error": master_findings}


def _findings(meta, campaigns):
    """The study's findings section, first in reading order (none for a campaign)."""
    findings = FINDINGS.get(meta.get("study"))
    section = findings(campaigns) if findings is not None else None
    return [replace(section, kind="findings")] if section is not None else []


def _provenance(campaigns):
    """Run counts, failures and code versions: read after the results."""
    return [replace(failed_section(data), kind="appendix") for data in campaigns]


def _findings_part(directory):
    """A study's part of a ``study all`` report: its findings (as its own report saved
    them, when they are still those of its results and of this code) and provenance; its
    whole report (every table and figure) is the study directory's own."""
    title, meta, campaigns = load(directory)
    d = Path(directory)
    findings = load_findings(d, findings_key(d, campaigns))
    if findings is None:
        findings = _findings(meta, campaigns)
    pointer = Section("The whole study", [
        f"Every table and figure of this study is in its own report: {d.name}/report.html "
        f"and {d.name}/report.pdf, with the tables' whole data in {d.name}/tables/."])
    return Report(title, _subtitle(meta),
                  arrange(findings + [pointer] + _provenance(campaigns)))


def _subtitle(meta):
    git = meta.get("git", {})
    return (f"sins-testbed {meta.get('versions', {}).get('sins-testbed')}, git "
            f"{(git.get('revision') or 'unknown')[:12]}"
            + (" (modified)" if git.get("dirty") else ""))


def build_report(directory):
    """The :class:`~reports.document.Report` of a study, campaign or ``study all`` directory.

    Its sections are in reading order (the findings, the body, the appendix); sections
    with neither paragraphs nor items are left out. A ``study all`` report holds each
    study's findings and provenance and points to the study's own report for the rest (so
    the main job's summary renders in seconds, not again the whole of every study).
    """
    studies = study_dirs(directory)
    if studies:
        parts = [_findings_part(d) for d in studies]
        return Report(f"sins-testbed studies ({len(parts)})", parts[0].subtitle, [], parts)
    title, meta, campaigns = load(directory)
    sections = _findings(meta, campaigns)
    for data in campaigns:
        sections += SECTION_BUILDERS.get(data.kind, generic_sections)(data)
    sections += _provenance(campaigns)
    return Report(title, _subtitle(meta), arrange(sections))


def write_report(directory):
    """Write ``report.html``, ``report.pdf`` and ``tables/`` into ``directory`` (a study's
    also its findings for ``study all``, :data:`reports.reuse.FINDINGS_FILE`); returns the
    paths of the HTML and the PDF."""
    d = Path(directory)
    # Every figure stays open until it is drawn (a combined report has ~100).
    with plt.rc_context({"figure.max_open_warning": 0}):
        report = build_report(d)
    key = None
    if not study_dirs(d) and (d / STUDY_FILE).exists():
        key = findings_key(d, load(d)[2])
    return write_document(report, d, findings=key)


def write_document(report, directory, findings=None):
    """Write a :class:`~reports.document.Report` as ``report.html``, ``report.pdf`` and
    ``tables/`` into ``directory`` (any report: a study's, a design's); closes its figures.
    ``findings``: the key under which to save its findings sections with their drawn
    figures (:func:`reports.reuse.save_findings`). Returns the paths of the HTML and the PDF."""
    from reports.html import page, write_html
    from reports.pdf import write_pdf

    d = Path(directory)
    try:
        view = page(report)   # every figure drawn once, for both files
        html = write_html(report, d / "report.html", view)
        pdf = write_pdf(report, d / "report.pdf", view)
        if findings is not None:
            save_findings(report, view, d, findings)
    finally:
        close_figures(report)
    return html, pdf
