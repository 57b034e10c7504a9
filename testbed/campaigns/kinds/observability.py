"""The ``observability`` run kind: static vs two-position observability analysis.

Ranks, SVD and covariance degrees of observability of the 12-state static alignment
model; deterministic, so it ignores the seed.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import pandas as pd
from pydantic import Field, model_validator

from aircraft_scenarios.base import GradeName
from testbed.campaigns.kinds.base import KindParams, RunOutput
from testbed.campaigns.kinds.static import TURN_S


class ObservabilityParams(KindParams):
    """Parameters of an ``observability`` run."""

    case: Literal["static", "two-position"]
    grade: GradeName = "navigation"
    lat_deg: float = Field(34.0, gt=-89.0, lt=89.0)
    attitude_deg: tuple[float, float, float] = (1.0, -2.0, 30.0)
    duration_s: float = Field(600.0, ge=2.0 * TURN_S + 2.0, le=86400.0)
    filter_period_s: float = Field(0.1, gt=0.0, le=60.0)
    heading_change_deg: float = Field(180.0, gt=0.0, le=360.0)

    @model_validator(mode="after")
    def _consistent(self):
        if self.case == "static" and self.heading_change_deg != 180.0:
            raise ValueError("heading_change_deg applies to case 'two-position' only")
        return self


def run_observability(p, rng):
    """Ranks and degrees of observability of the 12-state static model (rng unused)."""
    from sinsalign.static.observability import static_base_analysis, two_position_analysis
    from sinsalign.static.priors import AlignmentPriors
    from sinsalign.units import ARCMIN
    from sinsalign.sensors import get_grade

    priors = AlignmentPriors.from_grade(get_grade(p.grade))
    lat, att = np.radians(p.lat_deg), np.radians(p.attitude_deg)
    if p.case == "static":
        res = static_base_analysis(lat, att, priors, p.duration_s, p.filter_period_s)
    else:
        res = two_position_analysis(lat, att, priors, np.radians(p.heading_change_deg),
                                    position_s=0.5 * (p.duration_s - TURN_S), turn_s=TURN_S,
                                    filter_period_s=p.filter_period_s)
    states = res.table.reset_index()
    metrics = {"rank": int(res.svd.rank), "n_states": len(states)}
    for row in states.itertuples():
        metrics[f"sv_{row.state}"] = float(row.sv_degree)
        metrics[f"eta_{row.state}"] = float(row.eta_cov)
    sigma = pd.DataFrame({"t_s": np.arange(len(res.sigma)) * p.filter_period_s})
    for i, name in enumerate(states["state"]):
        scale = 1.0 / ARCMIN if name.startswith("phi") else 1.0
        sigma[f"sigma_{name}" + ("_arcmin" if scale != 1.0 else "")] = res.sigma[:, i] * scale
    return RunOutput(metrics, {"case": res.case, "directions": list(res.directions)},
                     {"states": states, "sigma": sigma})

