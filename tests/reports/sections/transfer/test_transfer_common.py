"""Shared helpers of the transfer report: factors, slices and the settling time."""

import numpy as np
import pandas as pd
import pytest

from reports.sections.transfer.common import (FACTORS, label_runs, reference_slice,
                                              settle_text, settling_time, varying)
from testbed.campaigns.kinds import TransferParams


class Histories:
    """A stand-in for CampaignData holding each run's error history."""

    def __init__(self, histories):
        self.histories = histories

    def table(self, run_id, name):
        assert name == "history"
        return self.histories[run_id]


def _history(t, err_x):
    zero = np.zeros_like(t)
    return pd.DataFrame({"t_s": t, "mu_err_x_arcmin": err_x, "mu_err_y_arcmin": zero,
                         "mu_err_z_arcmin": zero})


def _runs(n):
    return pd.DataFrame({"run_id": [f"r{i}" for i in range(n)]})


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


def test_settling_time_of_an_exponential_decay():
    """RMS 10 exp(-t/5): it settles where it first reaches 1.5 times its last-tenth mean."""
    t = np.arange(0.0, 100.0 + 1e-9, 0.5)
    curve = 10.0 * np.exp(-t / 5.0)
    data = Histories({"r0": _history(t, curve), "r1": _history(t, -curve)})
    final = curve[t >= 90.0].mean()
    t_star = -5.0 * np.log(1.5 * final / 10.0)
    got = settling_time(data, _runs(2))
    assert t_star <= got < t_star + 0.5


def test_settling_time_not_within_the_record():
    """A curve above its bound at the last sample has not settled: NaN, said in words."""
    t = np.arange(0.0, 100.0 + 1e-9, 0.5)
    err = np.ones_like(t)
    err[-1] = 10.0
    got = settling_time(Histories({"r0": _history(t, err)}), _runs(1))
    assert np.isnan(got)
    assert settle_text(got) == "not within the record"
    assert settle_text(12.34) == "12.3 s"


def test_settling_time_of_a_flat_curve_is_the_start():
    t = np.arange(2.0, 50.0 + 1e-9, 1.0)
    assert settling_time(Histories({"r0": _history(t, np.ones_like(t))}), _runs(1)) == 2.0


@pytest.mark.parametrize("factor", ["scheme", "filter_period_s"])
def test_reference_is_the_default_when_present(factor):
    from reports.sections.transfer.common import reference

    ok = pd.DataFrame({"scheme": ["velocity", FACTORS["scheme"]],
                       "filter_period_s": [0.5, FACTORS["filter_period_s"]]})
    assert reference(ok, factor) == FACTORS[factor]
