"""The matching study's ranks and the vibration ratios behind the notes' claims."""

import numpy as np
import pandas as pd
import pytest

from reports.sections.transfer.common import value_text
from reports.sections.transfer.matching import _rank, _slowest, platform_text
from reports.sections.transfer.vibration import vibration_hurts, vibration_ratios
from testbed.campaigns.kinds.transfer import OWN


def test_ranks_share_ties_and_put_unsettled_last():
    st = {"a": {"t": 10.0}, "b": {"t": 10.0}, "c": {"t": np.nan}, "d": {"t": 5.0}}
    assert _rank(st, "t", "d") == (1.0, 4)
    assert _rank(st, "t", "a") == (2.5, 4)
    assert _rank(st, "t", "c") == (4.0, 4)
    passed, numbers = _slowest(st, "c")
    assert passed and "settling time not within the record, rank 4 of 4" == numbers


def _vib_frame(errors):
    rows = [{"scheme": s, "vibration": v, "mu_err_norm_arcmin": e}
            for (s, v), es in errors.items() for e in es]
    return pd.DataFrame(rows)


def test_vibration_ratio_is_strong_over_none_rms():
    """Hurt by vibration: ratio above VIBRATION_RATIO and above velocity matching's."""
    ok = _vib_frame({("velocity", "none"): [1.0, 1.0], ("velocity", "strong"): [2.0, 2.0],
                     ("angular-rate", "none"): [1.0, 1.0],
                     ("angular-rate", "strong"): [3.0, 4.0]})
    ratios = vibration_ratios(ok, ["velocity", "angular-rate"])
    assert ratios["velocity"] == pytest.approx(2.0, rel=1e-12)
    assert ratios["angular-rate"] == pytest.approx(np.sqrt(12.5), rel=1e-12)
    st = {s: {"vib": r} for s, r in ratios.items()}
    assert vibration_hurts(st, "angular-rate")[0]
    assert not vibration_hurts(st, "velocity")[0]


def test_vibration_ratio_needs_none_and_strong():
    ok = _vib_frame({("velocity", "none"): [1.0], ("velocity", "nominal"): [2.0]})
    assert np.isnan(vibration_ratios(ok, ["velocity"])["velocity"])


class Results:
    """A stand-in for CampaignData: each run's stored ``info``."""

    def __init__(self, infos):
        self.infos = infos

    def result(self, run_id):
        return {"info": self.infos[run_id]}


def test_platform_is_the_reference_runs_aircraft_and_pylon():
    # the reference slice (the scenario's own vibration) names the platform; runs stored
    # before the lever arm was recorded give the parameter's
    ok = pd.DataFrame({"run_id": ["b", "a", "c"], "scheme": ["velocity"] * 3,
                       "vibration": ["none", OWN, OWN], "lever_arm_m": [OWN, OWN, "[5, 0, 0]"],
                       "scenario": ["fighter-wing-rock"] * 2 + ["wing-rock"]})
    fighter = {"scenario": {"aircraft": "A4"}, "lever_arm_m": [3.2, -0.5, -0.9]}
    data = Results({"a": fighter, "b": {"scenario": {"aircraft": "wrong"}},
                    "c": {"scenario": {"aircraft": "737"}}})
    assert platform_text(data, ok.iloc[:2]) == "the A4 (slave lever arm 3.2, -0.5, -0.9 m)"
    assert platform_text(data, ok.iloc[2:]) == "the 737 (slave lever arm 5, 0, 0 m)"
    assert value_text("vibration", OWN) == "the scenario's own vibration"
    assert value_text("flexure", OWN) == "the scenario's own flexure"
