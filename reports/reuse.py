"""A study's findings, drawn once: ``study all`` puts them in its summary report again.

When a study's report is written, its findings section (paragraphs and figures as the SVG
drawn for that report) is saved as ``DIR/report.findings.json`` with a key of what made
it: the stored results (``study.json``, each campaign's ``campaign.json`` and index) and
the report code (every file of this package). The ``study all`` report reads it back when
the key still matches, instead of computing the findings from the runs and drawing their
figures again; otherwise it builds them afresh.
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

from reports.document import Figure, Section, outline
from sinsalign.io import atomic_path
from testbed.campaigns.storage import CAMPAIGN_FILE, INDEX_FILE, STUDY_FILE

FINDINGS_FILE = "report.findings.json"
_PACKAGE = Path(__file__).resolve().parent


def findings_key(directory, campaigns):
    """SHA-256 (hex) of the study's stored results and of the report code."""
    digest = hashlib.sha256()
    files = [Path(directory) / STUDY_FILE]
    files += [c.path / name for c in campaigns for name in (CAMPAIGN_FILE, INDEX_FILE)]
    files += sorted(p for p in _PACKAGE.rglob("*") if p.suffix in (".py", ".j2"))
    for path in files:
        digest.update(str(path.name).encode() + b"\0")
        digest.update((path.read_bytes() if path.is_file() else b"-") + b"\0")
    return digest.hexdigest()


def save_findings(report, view, directory, key):
    """Save the findings sections of a study's ``report`` with the SVG of their figures
    from its :func:`reports.html.page` ``view``; nothing when a findings section holds
    anything but figures (then ``study all`` builds it afresh). Returns the path or None."""
    sections = []
    for h, v in zip(outline(report), view["headings"]):
        if h.kind != "findings":
            continue
        if not all(isinstance(b.item, Figure) for b in h.blocks):
            return None
        sections.append({"title": h.title, "paragraphs": h.paragraphs,
                         "figures": [{"title": b.item.title, "caption": b.item.caption,
                                      "svg": vb["svg"]} for b, vb in zip(h.blocks, v["blocks"])]})
    if not sections:
        return None
    path = Path(directory) / FINDINGS_FILE
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps({"key": key, "sections": sections}), encoding="utf-8")
    return path


def load_findings(directory, key):
    """The saved findings sections (figures as SVG text) if their key is ``key``, else None."""
    path = Path(directory) / FINDINGS_FILE
    try:
        saved = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if saved.get("key") != key:
        return None
    return [Section(s["title"], s["paragraphs"],
                    [Figure(f["title"], f["svg"], f["caption"]) for f in s["figures"]],
                    kind="findings") for s in saved["sections"]]


#: Where an SVG names or references an element id.
_ID = re.compile(r'(\bid="|url\(#|href="#)')


def resalt(svg_text, salt):
    """An SVG drawn for another page with every element id (and every reference to one)
    prefixed by ``salt``, so ids stay unique among the figures of one HTML page."""
    return _ID.sub(rf"\g<1>{salt}-", svg_text)
