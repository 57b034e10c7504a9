"""The master-error section: coverage and NEES at the check times, on histories of known
statistics."""

import numpy as np
import pandas as pd
import pytest
from scipy.stats import chi2

from reports.sections.transfer.master import coverage_at, master_error_section, nees_band
from test_transfer_common import Histories as _Data


def _history(rng, scale, duration_s=600.0):
    """Errors of sigma 0.5' drawn at scale x sigma: scale 1 is an honest filter."""
    t = np.arange(10.0, duration_s + 1e-9, 10.0)
    sig = np.full((len(t), 3), 0.5)
    err = rng.normal(0.0, 0.5 * scale, (len(t), 3))
    frame = {"t_s": t, "nees_mu": np.sum((err / sig) ** 2, axis=1)}
    for i, a in enumerate("xyz"):
        frame[f"mu_err_{a}_arcmin"], frame[f"sigma_mu_{a}_arcmin"] = err[:, i], sig[:, i]
    return pd.DataFrame(frame)


def test_nees_band_is_the_chi_square_band_of_the_mean():
    lo, hi = nees_band(50)
    assert lo == pytest.approx(chi2.ppf(0.025, 150) / 50) and hi == pytest.approx(
        chi2.ppf(0.975, 150) / 50)
    assert 2.3 < lo < 2.4 and 3.7 < hi < 3.8


def test_honest_and_overconfident_models_get_their_verdicts():
    rng = np.random.default_rng(0)
    runs = [(f"own{i}", "own", _history(rng, 1.0)) for i in range(50)]
    runs += [(f"white{i}", "white", _history(rng, 3.0)) for i in range(50)]
    data = _Data({r: h for r, _, h in runs})
    ok = pd.DataFrame({"run_id": [r for r, _, _ in runs],
                       "master_error": [m for _, m, _ in runs], "master_grade": "navigation"})
    inside, nees, n = coverage_at(data, ok[ok.master_error == "own"], 300.0)
    assert n == 50 and np.all(inside >= 0.94)
    lo, hi = nees_band(50)
    assert lo <= nees <= hi
    section = master_error_section(data, ok)
    table = section.items[0].frame
    assert list(table["t [s]"]) == ["60", "300", "600"] * 2
    assert set(table[table["master error model"] == "own"]["verdict"]) == {"inside the band"}
    assert set(table[table["master error model"] == "white"]["verdict"]) == {
        "above the band: over-confident"}
    assert section.paragraphs[0].startswith("Navigation-grade master, master-error model 'own'")
    assert "at 600 s" in section.paragraphs[0]


def test_runs_shorter_than_a_check_time_are_left_out():
    rng = np.random.default_rng(1)
    data = _Data({"a": _history(rng, 1.0, duration_s=120.0)})
    inside, nees, n = coverage_at(data, pd.DataFrame({"run_id": ["a"]}), 300.0)
    assert n == 0 and np.isnan(nees) and np.all(np.isnan(inside))
