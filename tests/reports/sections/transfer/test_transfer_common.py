"""Shared helpers of the transfer report: factors, slices and times as text."""

import numpy as np
import pandas as pd
import pytest

from reports.sections.transfer.common import (FACTORS, label_runs, reference_slice,
                                              time_text, varying)
from testbed.campaigns.kinds import TransferParams


class Histories:
    """A stand-in for CampaignData holding each run's error history."""

    def __init__(self, histories):
        self.histories = histories

    def table(self, run_id, name):
        assert name == "history"
        return self.histories[run_id]


def test_factors_are_the_transfer_params_defaults():
    defaults = TransferParams()
    assert FACTORS == {name: getattr(defaults, name) for name in FACTORS}
    assert FACTORS["scheme"] == "velocity+attitude" and FACTORS["filter_period_s"] == 0.1
    assert list(FACTORS)[:3] == ["scheme", "scenario", "vibration"]


def test_varying_reference_slice_and_labels():
    ok = pd.DataFrame({"scheme": ["velocity", "velocity+attitude", "velocity", "velocity+attitude"],
                       "filter_period_s": [0.1, 0.1, 0.5, 0.5], "flexure": ["light"] * 4})
    assert varying(ok) == ["scheme", "filter_period_s"]
    ref = reference_slice(ok, ["scheme"])
    assert list(ref["filter_period_s"]) == [0.1, 0.1]
    assert list(label_runs(ok, ["scheme", "filter_period_s"])) == [
        "velocity, T = 0.1 s", "velocity+attitude, T = 0.1 s", "velocity, T = 0.5 s",
        "velocity+attitude, T = 0.5 s"]


def test_time_text_says_not_within_the_record_for_nan_and_inf():
    assert time_text(np.nan) == "not within the record"
    assert time_text(np.inf) == "not within the record"
    assert time_text(12.34) == "12.3 s"


@pytest.mark.parametrize("factor", ["scheme", "filter_period_s"])
def test_reference_is_the_default_when_present(factor):
    from reports.sections.transfer.common import reference

    ok = pd.DataFrame({"scheme": ["velocity", FACTORS["scheme"]],
                       "filter_period_s": [0.5, FACTORS["filter_period_s"]]})
    assert reference(ok, factor) == FACTORS[factor]
