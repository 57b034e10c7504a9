"""The matching study's ranks and the vibration ratios behind the notes' claims."""

import numpy as np
import pandas as pd
import pytest

from reports.sections.transfer.matching import _rank, _slowest
from reports.sections.transfer.vibration import vibration_hurts, vibration_ratios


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
