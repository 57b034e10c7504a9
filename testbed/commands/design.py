"""The ``design`` command: search the manoeuvre and filter settings that align fastest.

Writes into ``DIR``: ``screening/`` and ``confirmation/`` (campaign directories, reused on a
rerun), ``screening.parquet`` and ``confirmed.parquet`` (the tables), ``best.toml`` (the best
design's scenario, for ``fly``), ``design.json`` (settings, the best design with the
``transfer`` options to use, the verdict) and ``report.html`` / ``report.pdf``.
"""

from __future__ import annotations

from pathlib import Path

from sinsalign.errors import InputError
from sinsalign.io import atomic_path, write_json
from testbed.design.search import DesignSettings

__all__ = ["run_design", "DesignSettings"]


def _check(settings):
    from testbed.design.candidate import PLATFORMS

    if settings.platform not in PLATFORMS:
        raise InputError(f"--aircraft: {settings.platform!r} has no design platform; use one "
                         f"of {', '.join(PLATFORMS)}")
    if settings.budget < settings.top + 1:
        raise InputError(f"--budget {settings.budget}: needs at least {settings.top + 1} "
                         "screened candidates")
    if settings.seeds < 2:
        raise InputError(f"--seeds {settings.seeds}: a Monte-Carlo RMS needs at least 2 seeds")
    if not 0.0 < settings.target_arcmin <= 60.0:
        raise InputError(f"--target-arcmin {settings.target_arcmin:g}: use 0-60 arcmin")
    if not 30.0 <= settings.duration_s <= 1800.0:
        raise InputError(f"--duration-s {settings.duration_s:g}: use 30-1800 s")


def _transfer_options(c):
    return (f"--scheme {c.scheme} --filter-period-s {c.filter_period_s:g} "
            f"--flexure {c.flexure_handling}")


def run_design(settings, out_dir, workers=None, cluster=None, reuse_older=False):
    """Screen, confirm, summarise and report a design; returns the ``design.json`` dict.
    Stored runs of other code are rerun unless ``reuse_older``."""
    from reports import write_document
    from testbed.design.candidate import candidate_scenario, scenario_toml
    from testbed.design.outcome import pareto_front, summarise
    from testbed.design.report import design_report
    from testbed.design.search import (campaign_runner, confirm, confirmation_candidates,
                                       reference_candidate, screen, screening_index)
    from testbed.manifest import provenance

    _check(settings)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    run = campaign_runner(workers, cluster, reuse_older=reuse_older)
    proposed = screen(settings, out, workers, cluster, run)
    top, sample = confirmation_candidates(
        screening_index(settings, proposed, out, workers, cluster, run), settings)
    if not top:
        raise InputError(f"none of the {len(proposed)} screened candidates stayed inside the "
                         f"{settings.platform}'s limits; raise --budget")
    reference = reference_candidate(settings, top[0])
    # The reference is screened too: its σ time belongs in the rank comparison and the front.
    screened = screening_index(settings, proposed + [reference], out, workers, cluster, run)
    screened.to_parquet(out / "screening.parquet")
    roles = [("top", c) for c in top] + [("sample", c) for c in sample]
    roles = [rc for i, rc in enumerate(roles) if rc[1] not in [c for _, c in roles[:i]]]
    roles.append(("reference", reference))
    conf_index, conf_dir = confirm(settings, [c for _, c in roles], out, workers, cluster, run)
    outcome = summarise(screened, conf_index, conf_dir, roles, reference, settings)
    outcome.confirmed.to_parquet(out / "confirmed.parquet")
    summary = {"settings": settings.__dict__, "screened": len(screened),
               "verdict_30_percent_sooner": outcome.verdict,
               "rank_correlation": {"spearman_rho": outcome.rank_rho, "p": outcome.rank_p},
               "reference": reference.model_dump(mode="json"), **provenance()}
    if outcome.best is not None:
        spec = candidate_scenario(outcome.best, settings.slave_grade, seed=settings.seed)
        with atomic_path(out / "best.toml") as tmp:
            tmp.write_text(scenario_toml(spec), encoding="utf-8")
        summary["best"] = {**outcome.best.model_dump(mode="json"), "text": outcome.best.text(),
                           "transfer_options": _transfer_options(outcome.best),
                           "is_reference": outcome.best_is_reference,
                           **outcome.confirmed[outcome.confirmed["candidate"] ==
                                               outcome.best.text()]
                           .iloc[0][["mc_rms_s", "ratio", "ratio_lo", "ratio_hi"]].to_dict()}
    write_json(summary, out / "design.json", indent=1)
    fronts = {cost: pareto_front(screened, cost)
              for cost in ("peak_load_factor_g", "peak_roll_rate_dps")}
    report = design_report(settings, screened, fronts, outcome, "best.toml")
    write_document(report, out)
    return summary
