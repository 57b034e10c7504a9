"""The design search: covariance screening driven by an optimiser, then Monte-Carlo confirmation.

1. **Screening.** Optuna's TPE sampler (seeded) proposes candidates (:func:`~.space.suggest`)
   in batches; each is one run of the ``design`` kind with error-free instruments, so its
   result is the filter's σ on that flight: the objective is the time at which every μ axis's
   σ reaches and stays within the target. A candidate that never gets there scores the record
   length times its worst final σ over the target (still ranked, always behind one that gets
   there); one whose flown record leaves the aircraft's limits violates the optimiser's
   constraint.
2. **Confirmation.** The best few flyable candidates, a sample spread over the screening's
   ranking and the reference manoeuvre (the platform's built-in wing rock with the best
   candidate's filter settings) fly Monte-Carlo seeds with instrument errors; the time at which
   the RMS over seeds of every μ axis's error reaches and stays within the target decides.

Runs go through the campaign runner (process pool or Dask) into ``DIR/screening`` and
``DIR/confirmation``: a rerun reuses every stored run, and because the sampler is seeded and
is told the same values, it proposes the same candidates again, so a stopped design resumes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from testbed.campaigns.spec import parse_campaign
from testbed.campaigns.storage import RUNS_DIR
from testbed.design.candidate import Candidate
from testbed.design.space import space_for, suggest

__all__ = ["DesignSettings", "campaign_runner", "screen", "screening_index", "confirm",
           "confirmation_candidates", "reference_candidate", "rms_time", "rms_over_seeds",
           "bootstrap_ratio",
           "histories_of", "candidate_rows"]

#: Screening runs proposed per optimiser batch, per worker (more: fewer pool start-ups, less
#: adaptive proposals).
BATCH_PER_WORKER = 4


@dataclass(frozen=True)
class DesignSettings:
    """What a design run searches for (see ``sins-testbed design --help``)."""

    platform: str = "737"
    slave_grade: str = "tactical"
    target_arcmin: float = 1.0
    budget: int = 60
    duration_s: float = 120.0
    seeds: int = 10
    top: int = 3
    sample: int = 5
    seed: int = 12


def _campaign(name, settings, candidates, seeds, imu_errors):
    grid = [{**{k: [v] for k, v in c.model_dump(mode="json").items()}} for c in candidates]
    return parse_campaign({
        "name": name, "kind": "design", "seed": settings.seed, "seeds": seeds,
        "description": f"design {settings.platform}, {settings.slave_grade} slave, target "
                       f"{settings.target_arcmin:g} arcmin",
        "fixed": {"slave_grade": settings.slave_grade, "target_arcmin": settings.target_arcmin,
                  "imu_errors": imu_errors},
        "grid": grid}, f"design {name}")


def _objective(row, settings):
    """Screening objective [s] of an index row (see the module docstring)."""
    t = row["t_target_sigma_s"]
    if np.isfinite(t):
        return float(t)
    worst = max(row[f"sigma_mu_{a}_arcmin"] for a in "xyz")
    return settings.duration_s * max(worst / settings.target_arcmin, 1.0) + settings.duration_s


def candidate_rows(index, candidate):
    """The index rows of one candidate's runs (every seed), whatever their status."""
    sel = index
    for k, v in candidate.model_dump(mode="json").items():
        sel = sel[sel[k] == v]
    return sel


def campaign_runner(workers, cluster, run=None, reuse_older=False):
    """``run(campaign, out_dir)``: ``run`` itself, or the campaign runner with ``workers`` /
    ``cluster`` (rerunning runs of other code unless ``reuse_older``)."""
    from testbed.campaigns.runner import run_campaign

    return run or (lambda camp, out: run_campaign(camp, out, workers=workers, cluster=cluster,
                                                  progress=False, reuse_older=reuse_older))


def _parallel_runs(workers, cluster):
    """How many runs go at once: the cluster's worker threads, or the local workers."""
    from testbed.campaigns.runner import cluster_threads, default_workers

    return cluster_threads(cluster) if cluster else max(1, workers or default_workers())


def screen(settings, out_dir, workers, cluster=None, run=None):
    """Let the optimiser propose ``settings.budget`` candidates, screening them in batches.

    ``run(campaign, out_dir)`` runs a campaign (default: the campaign runner with
    ``workers`` / ``cluster``).

    Returns
    -------
    list of Candidate
        The candidates screened, in the order proposed (their runs are in
        ``out_dir/screening``; :func:`screening_index` tabulates them).
    """
    import optuna

    run = campaign_runner(workers, cluster, run)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    space = space_for(settings.platform, settings.duration_s)
    sampler = optuna.samplers.TPESampler(seed=settings.seed, constant_liar=True,
                                         n_startup_trials=min(16, settings.budget))
    study = optuna.create_study(direction="minimize", sampler=sampler)
    out = Path(out_dir) / "screening"
    batch = BATCH_PER_WORKER * _parallel_runs(workers, cluster)
    seen = []
    while len(seen) < settings.budget:
        trials = [study.ask() for _ in range(min(batch, settings.budget - len(seen)))]
        candidates = [suggest(t, space) for t in trials]
        index = run(_campaign("screening", settings, candidates, 1, False), out).index
        for trial, cand in zip(trials, candidates):
            row = candidate_rows(index, cand).iloc[0]
            ok = row["status"] == "ok" and bool(row["flyable"])
            trial.set_constraint("flyable", 0.0 if ok else 1.0)
            study.tell(trial, _objective(row, settings) if row["status"] == "ok" else 1e9)
            seen.append(cand)
    return seen


def screening_index(settings, candidates, out_dir, workers, cluster=None, run=None):
    """The screening runs of ``candidates`` (run if missing) with their objective [s] and
    text, best first."""
    run = campaign_runner(workers, cluster, run)
    index = run(_campaign("screening", settings, candidates, 1, False),
                Path(out_dir) / "screening").index
    return _with_objective(index, settings)


def _with_objective(index, settings):
    ok = index[index["status"] == "ok"].copy()
    ok["objective_s"] = [_objective(r, settings) for _, r in ok.iterrows()]
    ok["candidate"] = [Candidate(**{k: r[k] for k in Candidate.model_fields}).text()
                       for _, r in ok.iterrows()]
    return ok.sort_values("objective_s", kind="stable").reset_index(drop=True)


def reference_candidate(settings, best):
    """The platform's built-in wing rock (:data:`~.candidate.REFERENCE`) flown with the best
    candidate's filter settings: what the design is measured against."""
    from aircraft_scenarios import load_scenario
    from testbed.design.candidate import REFERENCE

    rock = load_scenario(REFERENCE[settings.platform]).wing_rock
    return best.model_copy(update={"pattern": "wing-rock", "rock_deg": rock.amplitude_deg,
                                   "rock_hz": rock.frequency_hz})


def confirmation_candidates(screened, settings):
    """The best ``top`` flyable candidates and ``sample`` more spread over the ranking."""
    fly = screened[screened["flyable"].astype(bool)].reset_index(drop=True)
    cands = [Candidate(**{k: r[k] for k in Candidate.model_fields}) for _, r in fly.iterrows()]
    top = cands[:settings.top]
    rest = cands[settings.top:]
    pick = np.unique(np.linspace(0, len(rest) - 1, settings.sample).round().astype(int)) if (
        rest and settings.sample) else []
    return top, [rest[i] for i in pick]


def confirm(settings, candidates, out_dir, workers, cluster=None, run=None):
    """Monte-Carlo runs of ``candidates``; returns the campaign's index and its directory."""
    run = campaign_runner(workers, cluster, run)
    out = Path(out_dir) / "confirmation"
    result = run(_campaign("confirmation", settings, candidates, settings.seeds, True), out)
    return result.index, out


def rms_time(histories, target_arcmin):
    """When the RMS over seeds of every μ axis's error reaches and stays within the target.

    Parameters
    ----------
    histories : list of DataFrame
        One error history per seed (``t_s``, ``mu_err_{x,y,z}_arcmin``) on the same times.
    target_arcmin : float

    Returns
    -------
    float
        Time [s]; NaN when not within the record.
    """
    from sinsalign.convergence import time_within

    t, rms = rms_over_seeds(histories)
    return time_within(t, (rms <= target_arcmin).all(axis=0))


def rms_over_seeds(histories):
    """Times [s] (m,) and RMS over seeds of the μ error per axis [arcmin] (3, m) of per-seed
    error histories on the same times."""
    err = np.stack([[h[f"mu_err_{a}_arcmin"].to_numpy() for a in "xyz"] for h in histories])
    return histories[0]["t_s"].to_numpy(), np.sqrt(np.mean(err**2, axis=0))


def bootstrap_ratio(hist_a, hist_b, target_arcmin, n_boot=400, seed=0):
    """Ratio of the RMS times of two candidates, paired by seed, with a bootstrap interval.

    Seeds are resampled jointly (both candidates flew the same instruments and noise per
    seed). A resample in which a candidate's RMS never gets within the target takes the
    record length (censoring toward "no effect").

    Returns
    -------
    reports.stats.Estimate
    """
    from reports.stats import LEVEL, Estimate

    rng = np.random.default_rng(seed)
    n = len(hist_a)
    record = float(hist_a[0]["t_s"].iloc[-1])

    def ratio(idx):
        ta = rms_time([hist_a[i] for i in idx], target_arcmin)
        tb = rms_time([hist_b[i] for i in idx], target_arcmin)
        return np.nan_to_num(ta, nan=record) / np.nan_to_num(tb, nan=record)

    boots = np.array([ratio(rng.integers(0, n, n)) for _ in range(n_boot)])
    a = (1 - LEVEL) / 2
    return Estimate(float(ratio(np.arange(n))), float(np.quantile(boots, a)),
                    float(np.quantile(boots, 1 - a)), n)


def histories_of(campaign_dir, index, candidate):
    """The per-seed error histories of one candidate in a confirmation campaign."""
    rows = candidate_rows(index[index["status"] == "ok"], candidate).sort_values("seed_index")
    return [pd.read_parquet(Path(campaign_dir) / RUNS_DIR / r / "history.parquet")
            for r in rows["run_id"]]
