"""Built-in studies: named sets of campaigns, each followed by a report.

A study directory ``DIR`` holds ``study.json``, one campaign directory per
campaign (``DIR/<campaign name>/``, see :mod:`testbed.runner`) and the report
(``DIR/report.html``, ``DIR/report.pdf``). ``study all`` puts each study in
``DIR/<study name>/``. Rerunning a study resumes its campaigns.

Studies are registered in :data:`STUDIES`; the transfer-alignment studies
(``matching``, ``motion``, ``vibration``, ``filter-period``, ``flexure``) are
added here once :mod:`sinsalign.transfer` and its run kind exist.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from sinsalign.io import InputError

from .campaign import parse_campaign
from .manifest import provenance
from .runner import run_campaign

STUDY_FILE = "study.json"


@dataclass(frozen=True)
class Study:
    """A built-in study.

    Attributes
    ----------
    name, title : str
    campaigns : callable
        ``campaigns(quick) -> list of Campaign``; ``quick`` gives a size that
        runs in well under a minute on two cores.
    """

    name: str
    title: str
    campaigns: Callable


def static_campaigns(quick):
    """Course notes 7.2: coarse vs parameter identification vs Kalman, the physical
    limit, two-position and forward-backward alignment, and the observability behind them."""
    seeds, duration_s = (4, 300.0) if quick else (20, 600.0)
    monte_carlo = parse_campaign({
        "name": "static-alignment",
        "kind": "static",
        "description": "static-base self-alignment, Monte-Carlo over instruments and noise",
        "seed": 7201,
        "seeds": seeds,
        "fixed": {"duration_s": duration_s, "lat_deg": 34.0, "lon_deg": 108.0, "h_m": 400.0,
                  "attitude_deg": [1.0, -2.0, 30.0], "conv_tol_arcmin": [0.1, 0.1, 2.0]},
        "grid": [
            {"method": ["coarse", "pi", "kf"], "grade": ["navigation", "tactical"]},
            {"method": ["kf"], "passes": [3]},
            {"method": ["kf"], "two_position": [True], "passes": [1, 3]},
            {"method": ["coarse", "pi", "kf"], "sway": [True]},
        ],
    }, "study static")
    observability = parse_campaign({
        "name": "static-observability",
        "kind": "observability",
        "description": "rank and degrees of observability, static vs two-position",
        "fixed": {"duration_s": duration_s, "lat_deg": 34.0, "attitude_deg": [1.0, -2.0, 30.0]},
        "grid": {"case": ["static", "two-position"]},
    }, "study static")
    return [monte_carlo, observability]


STUDIES = {s.name: s for s in (
    Study("static", "Static-base initial alignment (course notes 7.2)", static_campaigns),
)}


def get_study(name):
    try:
        return STUDIES[name]
    except KeyError:
        raise InputError(f"unknown study {name!r}; use one of {', '.join(STUDIES)} "
                         f"or 'all'") from None


def run_study(name, out_dir, quick=False, workers=None, cluster=None, progress=True):
    """Run the study ``name`` (or ``'all'``) into ``out_dir`` and write its report(s).

    Returns
    -------
    list of pathlib.Path
        The study directories written (each with report.html and report.pdf).
    """
    from reports import write_report

    studies = list(STUDIES.values()) if name == "all" else [get_study(name)]
    out = Path(out_dir)
    written = []
    for study in studies:
        sdir = out / study.name if name == "all" else out
        campaigns = study.campaigns(quick)
        sdir.mkdir(parents=True, exist_ok=True)
        (sdir / STUDY_FILE).write_text(json.dumps({
            "study": study.name, "title": study.title, "quick": quick,
            "campaigns": [c.name for c in campaigns], **provenance()}, indent=1) + "\n")
        for campaign in campaigns:
            run_campaign(campaign, sdir / campaign.name, workers=workers, cluster=cluster,
                         progress=progress)
        write_report(sdir)
        written.append(sdir)
    return written
