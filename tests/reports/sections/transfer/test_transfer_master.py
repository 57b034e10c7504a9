"""The master-error findings: coverage and NEES at the check times with their intervals, on
histories of known statistics."""

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from scipy.stats import chi2

from reports.sections.transfer.master import (check_rows, master_error_section, master_findings,
                                              master_table, nees_ratio)
from test_period_findings import Campaign


def _history(rng, scale, duration_s=600.0):
    """Errors of sigma 0.5' drawn at scale x sigma: scale 1 is an honest filter."""
    t = np.arange(10.0, duration_s + 1e-9, 10.0)
    sig = np.full((len(t), 3), 0.5)
    err = rng.normal(0.0, 0.5 * scale, (len(t), 3))
    frame = {"t_s": t, "nees_mu": np.sum((err / sig) ** 2, axis=1)}
    for i, a in enumerate("xyz"):
        frame[f"mu_err_{a}_arcmin"], frame[f"sigma_mu_{a}_arcmin"] = err[:, i], sig[:, i]
    return pd.DataFrame(frame)


def _campaign(seeds, duration_s=600.0, seed=0):
    rng = np.random.default_rng(seed)
    rows, hist = [], {}
    for model, scale in (("own", 1.0), ("white", 3.0)):
        for s in range(seeds):
            run = f"{model}{s}"
            hist[run] = _history(rng, scale, duration_s)
            rows.append({"run_id": run, "master_error": model, "master_grade": "navigation",
                         "seed_index": s, "duration_s": duration_s,
                         "scenario": "wing-rock-s-turn"})
    return Campaign(pd.DataFrame(rows), {}, hist)


def test_nees_ratio_is_the_exact_chi_square_interval_of_three_dof_per_seed():
    nees = np.array([2.0, 3.5, 4.0, 1.0])
    est = nees_ratio(nees)
    total = nees.sum()
    assert est.value == pytest.approx(nees.mean() / 3.0) and est.n == 4
    assert est.lo == pytest.approx(total / chi2.ppf(0.975, 12))
    assert est.hi == pytest.approx(total / chi2.ppf(0.025, 12))


def test_honest_and_overconfident_models_get_their_verdicts():
    data = _campaign(50)
    table = master_table(data, data.ok)
    assert list(table["t_s"]) == [60.0, 300.0, 600.0] * 2 and set(table["seeds"]) == {50}
    own = table[table["master_error"] == "own"]
    for e in own["nees"]:   # honest: NEES / 3 near 1, the interval inside the 1.5x margin
        assert e.lo < 1.0 < e.hi and 1 / 1.5 < e.lo and e.hi < 1.5
    for e in own["inside3"]:
        assert e.hi >= 0.9973
    white = table[table["master_error"] == "white"]
    for e in white["nees"]:   # errors three times their sigma: NEES / 3 about 9
        assert e.lo < 9.0 < e.hi and e.lo > 1.5
    section = master_findings([data])
    assert section.kind == "findings" and section.title == "Findings: master-error"
    text = " ".join(section.paragraphs)
    assert "own model, at 600 s (50 seeds): mean NEES / 3" in text
    (own_600,) = [p for p in section.paragraphs if "own model, at 600 s" in p]
    assert "honest (within 1.5x): supported" in own_600 and "99.7 % not refuted" in own_600
    (white_600,) = [p for p in section.paragraphs if "white model, at 600 s" in p]
    assert "honest (within 1.5x): refuted" in white_600 and "99.7 % refuted" in white_600
    (paired_text,) = [p for p in section.paragraphs if "paired by seed" in p]
    assert paired_text.endswith("more over-confident -- supported.")
    assert len(section.items) == 3
    # the history figure: RMS over seeds of |μ error| (solid) and |σ_μ| (dashed) at the end
    own_err, own_sig = section.items[2].figure.axes[0].lines[:2]
    final = [data.histories[f"own{s}"].iloc[-1] for s in range(50)]
    assert own_err.get_ydata()[-1] == pytest.approx(np.sqrt(np.mean(
        [sum(r[f"mu_err_{a}_arcmin"] ** 2 for a in "xyz") for r in final])))
    assert own_sig.get_ydata()[-1] == pytest.approx(np.sqrt(3 * 0.5 ** 2))
    for item in section.items:
        plt.close(item.figure)


def test_two_seeds_cannot_call_an_honest_filter_honest():
    data = _campaign(2)
    section = master_findings([data])
    (own_600,) = [p for p in section.paragraphs if "own model, at 600 s" in p]
    assert "honest (within 1.5x): inconclusive" in own_600
    for item in section.items:
        plt.close(item.figure)


def test_check_times_scale_with_the_record():
    data = _campaign(3, duration_s=300.0)
    table = master_table(data, data.ok)
    assert sorted(set(table["t_s"])) == [30.0, 150.0, 300.0]


def test_runs_shorter_than_a_check_time_are_left_out():
    rng = np.random.default_rng(1)
    data = Campaign(None, {}, {"a": _history(rng, 1.0, duration_s=120.0)})
    rows = check_rows(data, pd.DataFrame({"run_id": ["a"], "seed_index": [0]}), 300.0)
    assert len(rows) == 0
    rows = check_rows(data, pd.DataFrame({"run_id": ["a"], "seed_index": [4]}), 61.0)
    assert list(rows["t_s"]) == [60.0] and list(rows["seed_index"]) == [4]


def test_appendix_keeps_the_whole_index():
    data = _campaign(3)
    section = master_error_section(data, data.ok)
    assert section.kind == "appendix"
    (table,) = section.items
    assert table.data is data.ok and list(table.frame["t [s]"]) == ["60", "300", "600"] * 2
