"""The notes' claims as paired ratios judged on synthetic indices whose answer is known, and
the matching study's findings page."""

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from reports.sections.transfer.common import by_seed, geomean_others, value_text
from reports.sections.transfer.matching import (CLAIMS, claim_verdicts, matching_findings,
                                                platform_text, scheme_sentences)
from reports.stats import ratio_ci, rms_ci
from testbed.campaigns.kinds.transfer import OWN
from transfer_synthetic import FakeCampaign, synthetic_index

OTHERS = ("position", "attitude", "angular-rate")


def _claim(table, scheme, words):
    return table[(table["scheme"] == scheme) & (table["claim"] == words)].iloc[0]


def _configs(errors, times=None, vibration="nominal"):
    times = times or {}
    return {(s, vibration, "average"): (e, times.get(s, 30.0)) for s, e in errors.items()}


@pytest.mark.parametrize("factor, expected", [(0.3, "supported"), (1.0, "inconclusive"),
                                              (3.0, "refuted")])
def test_accuracy_claim_verdicts(factor, expected):
    """velocity 'accurate': its error against the others' geometric mean, seed by seed."""
    ok = synthetic_index(_configs({"velocity": factor, **dict.fromkeys(OTHERS, 1.0)}))
    row = _claim(claim_verdicts(ok), "velocity", "accurate")
    assert row["verdict"] == expected
    assert row["estimate"].contains(factor) and row["seeds"] == 8
    # the ratio is the geometric mean of the per-seed ratios (shared seed factors cancel)
    assert row["value"] == pytest.approx(factor, rel=0.08)


def test_identical_schemes_give_ratio_one_and_no_verdict():
    ok = synthetic_index(_configs(dict.fromkeys(("velocity", *OTHERS), 2.0)), noise=0.0)
    table = claim_verdicts(ok)
    accurate = _claim(table, "velocity", "accurate")
    assert accurate["value"] == pytest.approx(1.0, rel=1e-12)
    assert np.allclose(table["value"], 1.0, rtol=1e-12)
    # no ratio differs from 1: no claim of better or worse is decided; 'medium' (near) is
    assert set(table.loc[table["claim"] != "medium accuracy", "verdict"]) == {"inconclusive"}
    assert _claim(table, "attitude", "medium accuracy")["verdict"] == "supported"


def test_medium_accuracy_is_a_near_claim():
    near = synthetic_index(_configs({"attitude": 1.1, "velocity": 1.0, "position": 1.0}))
    far = synthetic_index(_configs({"attitude": 4.0, "velocity": 1.0, "position": 1.0}))
    assert _claim(claim_verdicts(near), "attitude", "medium accuracy")["verdict"] == "supported"
    assert _claim(claim_verdicts(far), "attitude", "medium accuracy")["verdict"] == "refuted"


def test_speed_claims_use_the_time_to_1_arcmin_and_never_flatter():
    errors = {"angular-rate": 1.0, "velocity": 1.0, "position": 1.0, "attitude": 1.0}
    fast = synthetic_index(_configs(errors, {"angular-rate": 5.0, "velocity": 20.0, "position": 20.0,
                                   "attitude": 20.0}))
    row = _claim(claim_verdicts(fast), "angular-rate", "fast")
    assert row["verdict"] == "supported" and row["value"] == pytest.approx(0.25, rel=0.1)
    # a scheme that never gets within 1′ (it plateaus above it) is not fast: censored at
    # the record length (60 s) against the others' 20 s
    plateau = synthetic_index(_configs(errors, {"angular-rate": None, "velocity": 20.0,
                                      "position": 20.0, "attitude": 20.0}))
    row = _claim(claim_verdicts(plateau), "angular-rate", "fast")
    assert row["verdict"] == "refuted"
    # ... and the reader is told the refutation rests on seeds that never get there
    assert row["reached"] == "angular-rate within 1′ in 0 of 8 seeds"
    # the others' times carry the shared seed factor, the censored one does not
    expected = ratio_ci(np.full(8, 60.0), by_seed(plateau[plateau["scheme"] == "velocity"],
                                                  "scheme", "t_1arcmin_err_s")["velocity"])
    assert row["value"] == pytest.approx(expected.value, rel=0.1)
    # nobody gets there: every pair is censored on both sides, nothing to judge
    never = synthetic_index(_configs(errors, dict.fromkeys(errors)))
    never["t_1arcmin_err_s"] = np.nan
    row = _claim(claim_verdicts(never), "angular-rate", "fast")
    assert row["verdict"] == "inconclusive" and row["seeds"] == 0


def test_slowest_is_judged_against_the_slowest_other():
    errors = {"position": 1.0, "velocity": 1.0, "attitude": 1.0}
    slow = synthetic_index(_configs(errors, {"position": 50.0, "velocity": 10.0, "attitude": 25.0}))
    row = _claim(claim_verdicts(slow), "position", "slowest")
    assert row["verdict"] == "supported" and "attitude (largest other)" in row["ratio"]
    assert row["reached"] == ("position within 1′ in 8 of 8 seeds, attitude within 1′ in 8 "
                              "of 8 seeds")
    assert _claim(claim_verdicts(slow), "velocity", "accurate")["reached"] == ""
    assert row["value"] == pytest.approx(2.0, rel=0.1)
    quick = synthetic_index(_configs(errors, {"position": 5.0, "velocity": 10.0, "attitude": 25.0}))
    assert _claim(claim_verdicts(quick), "position", "slowest")["verdict"] == "refuted"


def test_vibration_claims_compare_strong_with_none():
    configs = {}
    for level, k in (("none", 1.0), ("nominal", 1.5), ("strong", 2.0)):
        configs.update(_configs({"angular-rate": 3.0 * k, "attitude-matrix": 3.0,
                                 "velocity": 1.0}, vibration=level))
    table = claim_verdicts(synthetic_index(configs))
    hurt = _claim(table, "angular-rate", "hurt by vibration")
    assert hurt["verdict"] == "supported" and hurt["value"] == pytest.approx(2.0, rel=0.08)
    assert _claim(table, "attitude-matrix", "vibration-sensitive")["verdict"] == "inconclusive"
    # without both levels the vibration claims are not judged at all
    assert "hurt by vibration" not in set(claim_verdicts(synthetic_index(_configs(
        {"angular-rate": 1.0, "attitude-matrix": 1.0, "velocity": 1.0})))["claim"])


def test_best_overall_combines_error_and_time_against_the_best_other():
    errors = {"velocity+attitude": 0.5, "velocity": 1.0, "attitude": 2.0}
    times = {"velocity+attitude": 10.0, "velocity": 40.0, "attitude": 20.0}
    row = _claim(claim_verdicts(synthetic_index(_configs(errors, times))), "velocity+attitude",
                 "best overall")
    # sqrt(0.5 * 10) against the best other, velocity sqrt(1 * 40) (attitude: sqrt(40) too)
    assert row["verdict"] == "supported"
    assert row["value"] == pytest.approx(np.sqrt(5.0 / 40.0), rel=0.1)


def test_claims_need_three_schemes():
    assert claim_verdicts(synthetic_index(_configs({"velocity": 1.0, "attitude": 2.0}))).empty
    assert {c.side for c in CLAIMS} == {"below", "above", "near"}


def test_geometric_mean_of_the_others_with_censoring():
    table = pd.DataFrame({"a": [1.0, 2.0, np.nan], "b": [4.0, np.nan, np.nan],
                          "c": [16.0, 8.0, np.nan]})
    assert geomean_others(table, "a") == pytest.approx([8.0, 8.0, np.nan], nan_ok=True)
    got = geomean_others(table, "a", censor=32.0)
    assert got[:2] == pytest.approx([8.0, 16.0]) and np.isnan(got[2])


def test_matching_findings_page():
    wing = FakeCampaign(synthetic_index(_configs({"velocity+attitude": 0.5, "velocity": 1.0,
                                    "attitude": 2.0, "position": 4.0})))
    configs = {}
    for level in (OWN, "none", "strong"):
        configs.update(_configs({"velocity+attitude": 0.4, "velocity": 1.0, "position": 3.0},
                                vibration=level))
    pylon = FakeCampaign(synthetic_index(configs, seed=2), "A4", (3.2, -0.5, -0.9))
    section = matching_findings([wing, pylon])
    assert section.kind == "findings" and section.title == "Findings: matching"
    assert section.paragraphs[0].startswith("Question (course notes 7.4.2):")
    text = " ".join(section.paragraphs)
    base = wing.ok[wing.ok["scheme"] == "velocity+attitude"]
    assert (f"velocity+attitude is the most accurate, RMS final |μ error| "
            f"{rms_ci(base['mu_err_norm_arcmin']).text('arcmin')}") in text
    assert "the A4 (slave lever arm 3.2, -0.5, -0.9 m), the scenario's own vibration" in text
    assert "95 % CI" in text and "inconclusive" in text
    assert 2 <= len(section.items) <= 4
    for item in section.items:
        w, h = item.figure.get_size_inches()
        assert w == pytest.approx(6.5) and h <= 4.5


def test_fastest_is_never_a_scheme_that_does_not_get_there():
    ok = synthetic_index(_configs({"velocity": 1.0, "attitude": 2.0, "position": 3.0},
                        {"velocity": 40.0, "attitude": None, "position": None}))
    text = " ".join(scheme_sentences(FakeCampaign(ok), ok))
    assert "1′ on every axis: fastest velocity, median" in text
    assert "2 of 3 schemes never get there in any seed" in text


def test_platform_is_the_reference_runs_aircraft_and_pylon():
    class Results:
        def __init__(self, infos):
            self.infos = infos

        def result(self, run_id):
            return {"info": self.infos[run_id]}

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


def test_a_failed_run_is_not_a_time_not_within_the_record():
    errors = {"angular-rate": 1.0, "velocity": 1.0, "position": 1.0}
    ok = synthetic_index(_configs(errors, {"angular-rate": 10.0, "velocity": 20.0, "position": 20.0}))
    missing = ok[~((ok["scheme"] == "velocity") & (ok["seed_index"] == 0))]
    full, cut = (_claim(claim_verdicts(f), "angular-rate", "fast") for f in (ok, missing))
    assert (full["seeds"], cut["seeds"]) == (8, 7)


def test_not_within_the_record_is_drawn_on_the_record_line():
    from reports.sections.transfer.matching import time_figure

    ok = synthetic_index(_configs({"velocity": 1.0, "attitude": 2.0, "position": 3.0},
                                  {"velocity": 40.0, "attitude": None, "position": None}))
    fig = time_figure([(FakeCampaign(ok), ok, "the 737")]).figure
    (ax,) = fig.axes
    never = [line for line in ax.get_lines() if line.get_marker() == "^"]
    assert len(never) == 1 and list(never[0].get_ydata()) == [60.0, 60.0]
    assert ax.get_ylim()[1] > 60.0
    plt.close(fig)
