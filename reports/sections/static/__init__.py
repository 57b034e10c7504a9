"""Report sections of the static study (course notes 7.2): the findings page, the body and
appendix of the ``static`` run kind, and those of the ``observability`` run kind."""

from reports.sections.static.body import static_sections
from reports.sections.static.findings import static_findings
from reports.sections.static.observability import observability_sections

__all__ = ["static_findings", "static_sections", "observability_sections"]
