"""The filter-period findings: intervals, paired verdicts and the beat periods, on synthetic
indices whose answer is known."""

import re

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from reports.sections.transfer.period import (beat_periods, ci_curve, period_findings,
                                              period_section, period_table)
from reports.stats import Estimate

ROCK = {"scenario": {"manoeuvre": "wing-rock"},
        "wing_rock": {"frequency_hz": 0.4, "amplitude_deg": 10.0}}
PERIODS = (0.1, 1.0, 1.25, 1.5)


class Campaign:
    """A stand-in for CampaignData: index rows, each run's info and error history."""

    kind = "transfer"

    def __init__(self, ok, info, histories=None):
        self.ok, self.info, self.histories = ok, info, histories or {}

    def result(self, run_id):
        return {"info": self.info[run_id] if run_id in self.info else self.info}

    def table(self, run_id, name):
        assert name == "history"
        return self.histories[run_id]


def _index(beat_effect, seeds=8, seed=0):
    """Two schemes x 4 periods x averaged/sampled; sampled at the half-rock period (1.25 s)
    is ``beat_effect`` times averaged, seed by seed (x exp(0.1 N)); elsewhere equal."""
    rng = np.random.default_rng(seed)
    rows = []
    for scheme in ("velocity+attitude", "velocity"):
        for s in range(seeds):
            base = 2.0 * np.exp(0.3 * rng.normal())   # shared instruments and noise
            for p in PERIODS:
                for meas in ("average", "sample"):
                    effect = beat_effect if (meas == "sample" and p == 1.25) else 1.0
                    err = base * (1 + p) * effect * np.exp(0.1 * rng.normal())
                    rows.append({"run_id": f"{scheme}-{p}-{meas}-{s}", "scheme": scheme,
                                 "filter_period_s": p, "measurement": meas, "seed_index": s,
                                 "duration_s": 60.0, "mu_err_norm_arcmin": err,
                                 "t_1arcmin_err_s": np.nan if err > 5 else 10 * err,
                                 "t_1mrad_err_s": 3 * err})
    return pd.DataFrame(rows)


def _beat_sentence(section, start):
    (text,) = [p for p in section.paragraphs if p.startswith(start)]
    return text


def test_beat_periods_are_a_quarter_and_half_the_rocking_period():
    assert sorted(beat_periods(0.4)) == pytest.approx([0.625, 1.25])


def test_table_holds_the_rms_and_the_median_with_not_within_the_record():
    ok = _index(1.0)
    table = period_table(ok)
    row = table[(table["scheme"] == "velocity") & (table["measurement"] == "sample") &
                (table["filter_period_s"] == 1.5)].iloc[0]
    g = ok[(ok["scheme"] == "velocity") & (ok["measurement"] == "sample") &
           (ok["filter_period_s"] == 1.5)]
    assert row["seeds"] == 8
    assert row["err"].value == pytest.approx(np.sqrt(np.mean(g["mu_err_norm_arcmin"] ** 2)))
    assert row["err"].lo < row["err"].value < row["err"].hi
    # errors above 5' never reach 1' in this index: more than half -> not within the record
    assert np.isinf(row["t_1arcmin_err_s"].value) == (np.mean(g["mu_err_norm_arcmin"] > 5) >= 0.5)
    assert row["t_1mrad_err_s"].value == pytest.approx(np.median(3 * g["mu_err_norm_arcmin"]))


@pytest.mark.parametrize("effect, expected", [(4.0, "supported"), (1.0, "inconclusive"),
                                              (0.25, "refuted")])
def test_sampling_at_the_beat_period_gets_its_verdict(effect, expected):
    ok = _index(effect)
    section = period_findings([Campaign(ok, ROCK)])
    assert section.kind == "findings" and section.title == "Findings: filter-period"
    assert section.paragraphs[0].startswith("Question (course notes 7.4.5)")
    text = _beat_sentence(section, "At the ½ rock period (T = 1.25 s) sampling")
    for scheme in ("velocity+attitude", "velocity"):
        part = text.split(f"{scheme} ")[1].split(";")[0]
        assert part.endswith(f"({expected})") or part.endswith(f"({expected}).")
    # against the periods either side (1 s and 1.5 s) the same verdict
    text = _beat_sentence(section, "Sampled at the ½ rock period")
    assert "(1 s and 1.5 s" in text and text.count(f"({expected})") == 2
    # away from the beat sampled and averaged are equal: the quarter period is not in the grid
    assert not any(p.startswith("At the ¼ rock period") for p in section.paragraphs)
    assert len(section.items) == 3
    for fig in section.items:
        w, h = fig.figure.get_size_inches()
        assert w == pytest.approx(6.5) and h <= 4.5
        plt.close(fig.figure)


def test_longer_period_verdict_and_times_use_the_record_as_censor():
    section = period_findings([Campaign(_index(1.0), ROCK)])
    text = _beat_sentence(section, "velocity+attitude, averaged")
    # error grows as (1 + T): 2.5 / 1.1 = 2.27 x from T = 0.1 to 1.5 s, clearly above 1
    lo, hi = map(float, re.search(r"paired ratio [0-9.]+ \(95 % CI ([0-9.]+) to ([0-9.]+)\)",
                                  text).groups())
    assert lo < 2.5 / 1.1 < hi and "less accurate -- supported" in text
    assert "record counted as 60 s" in text
    for item in section.items:
        plt.close(item.figure)


def test_no_findings_without_a_varying_period():
    ok = _index(1.0)
    assert period_findings([Campaign(ok[ok["filter_period_s"] == 0.1], ROCK)]) is None


def test_appendix_keeps_the_whole_index_and_the_beat_histories():
    ok = _index(4.0)
    t = np.arange(0.0, 60.5, 0.5)
    hist = {r: pd.DataFrame({"t_s": t, **{f"{k}_{a}_arcmin": np.full_like(t, 1.0)
                                          for k in ("mu_err", "sigma_mu") for a in "xyz"}})
            for r in ok["run_id"]}
    section = period_section(Campaign(ok, ROCK, hist), ok)
    assert section.kind == "appendix"
    table, figure = section.items
    assert table.data is ok and len(table.frame) == 2 * 2 * len(PERIODS)
    assert figure.title.endswith("sampled, periods around the beat period 1.25 s")
    labels = figure.figure.axes[0].get_legend_handles_labels()[1]
    assert [lb.split(":")[0] for lb in labels] == ["T = 1 s", "T = 1.25 s", "T = 1.5 s"]
    plt.close(figure.figure)


def test_not_within_the_record_is_drawn_in_the_band_above_the_record():
    fig, ax = plt.subplots()
    never = Estimate(np.inf, 0.0, np.inf, 4)
    ci_curve(ax, [1.0, 2.0], [Estimate(10.0, 5.0, 20.0, 4), never], "C0", "x", top=60.0)
    (triangles,) = [ln for ln in ax.lines if ln.get_marker() == "^"]
    assert list(triangles.get_xdata()) == [2.0] and list(triangles.get_ydata()) == [
        pytest.approx(1.06 * 60.0)]
    plt.close(fig)


def test_without_a_wing_rock_there_are_no_beat_periods():
    level = {"scenario": {"manoeuvre": "level", "name": "level"},
             "wing_rock": ROCK["wing_rock"]}
    section = period_findings([Campaign(_index(4.0), level)])
    assert "records of level, filter periods 0.1 to 1.5 s" in section.paragraphs[1]
    assert not any("rock period" in p for p in section.paragraphs)
    for item in section.items:
        plt.close(item.figure)
