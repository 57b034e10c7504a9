"""Report sections of the ``transfer`` run kind (course notes 7.4), one module per study.

Which sections appear depends on what the campaign varies (scheme, manoeuvre, vibration,
filter period, flexure, ...): :mod:`.matching` (schemes and the notes' claims), :mod:`.motion`,
:mod:`.vibration`, :mod:`.period`, :mod:`.flexure`, :mod:`.master`, on the shared :mod:`.common`,
:mod:`.setup`, :mod:`.results` and :mod:`.histories`. Every number and every sentence is
computed from the stored runs. The study findings (``matching_findings``,
``vibration_findings``, ...) take all of a study's campaigns; the per-configuration tables
end each campaign as an appendix.
"""

from __future__ import annotations

from reports.document import Section
from reports.sections.transfer.common import FACTORS, label_runs, varying
from reports.sections.transfer.flexure import flexure_floor, flexure_section
from reports.sections.transfer.histories import history_section
from reports.sections.transfer.master import master_error_section
from reports.sections.transfer.matching import (claim_verdicts, claims_section,
                                                matching_findings, scheme_sentences)
from reports.sections.transfer.motion import motion_sentences
from reports.sections.transfer.period import period_section
from reports.sections.transfer.results import honesty_sentence, results_section, summary
from reports.sections.transfer.setup import setup_section
from reports.sections.transfer.vibration import vibration_findings

__all__ = ["transfer_sections", "FACTORS", "claim_verdicts", "flexure_floor", "label_runs",
           "matching_findings", "summary", "varying", "vibration_findings"]


def transfer_sections(data):
    """Report sections of a ``transfer`` campaign (:class:`~reports.data.CampaignData`)."""
    ok = data.ok
    if not len(ok):
        return []
    ok = ok.assign(configuration=label_runs(ok, varying(ok)))
    conclusions = scheme_sentences(data, ok) + motion_sentences(ok) + [honesty_sentence(ok)]
    sections = [Section(f"{data.spec['name']}: conclusions", conclusions)]
    sections += [s for s in (claims_section(data, ok), setup_section(data, ok),
                             period_section(data, ok), flexure_section(data, ok),
                             master_error_section(data, ok), history_section(data, ok)) if s]
    # the per-configuration tables last, as an appendix
    return sections + [results_section(data, ok)]
