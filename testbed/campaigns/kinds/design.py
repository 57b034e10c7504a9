"""The ``design`` run kind: one design candidate flown and aligned (:mod:`testbed.design`).

A run flies the candidate's manoeuvre in JSBSim (cached per worker: the flight does not
depend on the seed), checks the flown record against the aircraft's limits, synthesises the
IMUs and transfer-aligns the slave with the candidate's filter settings. ``imu_errors = false``
is the *screening* run: error-free instruments, so the result is the filter's covariance on
that flight (its σ); with errors, a Monte-Carlo seed whose error is compared with the truth.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pandas as pd
from pydantic import Field

from aircraft_scenarios.base import GradeName
from sinsalign.units import ARCMIN
from testbed.campaigns.kinds.base import RunOutput
from testbed.campaigns.storage import MU_AXES
from testbed.design.candidate import Candidate, candidate_scenario

__all__ = ["DesignParams", "run_design_kind"]

#: Step of the stored error history [s].
HISTORY_STEP_S = 1.0


class DesignParams(Candidate):
    """A :class:`~testbed.design.candidate.Candidate` with the slave grade, the accuracy
    target [arcmin] and whether the instruments have errors (False: screening)."""

    slave_grade: GradeName = "tactical"
    target_arcmin: float = Field(1.0, gt=0.0, le=60.0)
    imu_errors: bool = True


@lru_cache(maxsize=4)
def _cached_flight(candidate_json):
    """The JSBSim flight of a candidate (per process; the sensors do not change it)."""
    from testbed.flight.simulate import fly_truth

    return fly_truth(candidate_scenario(Candidate.model_validate_json(candidate_json)))


def _history(res):
    """μ error and σ per axis [arcmin] every :data:`HISTORY_STEP_S`."""
    from testbed.campaigns.kinds.transfer import thin

    k = thin(res.t, HISTORY_STEP_S)
    table = {"t_s": res.t[k]}
    for i, a in enumerate(MU_AXES):
        table[f"mu_err_{a}_arcmin"] = res.mu_error[k, i] / ARCMIN
        table[f"sigma_mu_{a}_arcmin"] = res.sigma_mu[k, i] / ARCMIN
    return pd.DataFrame(table)


def run_design_kind(p, rng):
    """Fly (cached), check flyability, synthesise, align; times to the target [s]."""
    from aircraft_scenarios.envelope import envelope_for
    from testbed.commands.transfer import run_transfer
    from testbed.commands.transfer_inputs import inputs_from_products
    from testbed.design.flyability import flyability
    from testbed.synth.run import synthesize_run

    seed = int(rng.integers(0, 2**62))
    candidate = Candidate(**{k: getattr(p, k) for k in Candidate.model_fields})
    spec = candidate_scenario(candidate, p.slave_grade, seed, p.imu_errors)
    flight = _cached_flight(candidate.model_dump_json()).copy()
    fly = flyability(flight, envelope_for(spec.aircraft))
    res = run_transfer(inputs_from_products(synthesize_run(spec, flight), spec), p.scheme,
                       p.filter_period_s, flexure_handling=p.flexure_handling)
    target = p.target_arcmin * ARCMIN
    t_sigma = res.time_to_reach(target, "sigma")
    t_err = res.time_to_reach(target, "error")
    metrics = {**fly.metrics(),
               # every axis: the slowest; NaN (not within the record) when one never gets there
               "t_target_sigma_s": float(np.max(t_sigma)), "t_target_err_s": float(np.max(t_err))}
    for i, a in enumerate(MU_AXES):
        metrics[f"t_target_sigma_{a}_s"] = float(t_sigma[i])
        metrics[f"mu_err_{a}_arcmin"] = float(res.mu_error[-1, i] / ARCMIN)
        metrics[f"sigma_mu_{a}_arcmin"] = float(res.sigma_mu[-1, i] / ARCMIN)
    info = {"candidate": candidate.text(), "scenario": spec.description,
            "sensor_seed": seed, "model": res.model}
    return RunOutput(metrics, info, {"history": _history(res)})
