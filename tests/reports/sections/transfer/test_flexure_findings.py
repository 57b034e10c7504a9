"""The flexure findings: the floor, times to a multiple of it, coverage and paired verdicts,
on synthetic indices whose answer is known."""

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from reports.sections.transfer.flexure import (FLOOR_MULTIPLE, flexure_findings, flexure_floor,
                                               flexure_section, flexure_table)
from sinsalign.gauss_markov import BETA_PER_TAU
from test_period_findings import Campaign

LIGHT = np.array([1.5, 2.5, 1.0])


def test_flexure_floor_closed_form():
    """sigma sqrt(4 tau / (BETA_PER_TAU T)) for a record many tau long; sigma when short."""
    sigma, tau = np.array([1.0, 2.0, 1.0]), np.array([0.5, 0.5, 2.0])
    long = flexure_floor(sigma, tau, 600.0)
    assert long == pytest.approx(sigma * np.sqrt(4.0 * tau / (BETA_PER_TAU * 600.0)), rel=1e-12)
    assert flexure_floor(sigma, tau, 0.1) == pytest.approx(sigma, rel=1e-12)


def _campaign(states_effect, seeds=8, seed=0):
    """Rigid and light x (scale 1, 3) x (tau 0.5, 8 s) x handling: 'states' is
    ``states_effect`` times 'none' seed by seed, 'noise' equals 'none'; 'none' claims a σ
    ten times too small. Each history decays as 20' exp(-t / 10 s)."""
    rng = np.random.default_rng(seed)
    rows, info, hist = [], {}, {}
    t = np.arange(0.0, 60.01, 0.5)
    configs = [("rigid", "none", np.nan, np.nan)] + [
        ("light", h, sc, tau) for sc in (1.0, 3.0) for tau in (0.5, 8.0)
        for h in ("none", "noise", "states")]
    base = 2.0 * np.exp(0.3 * rng.normal(size=seeds))
    for flex, handling, scale, tau in configs:
        for s in range(seeds):
            run = f"{flex}-{handling}-{scale}-{tau}-{s}"
            effect = states_effect if handling == "states" else 1.0
            err = base[s] * effect * np.exp(0.1 * rng.normal())
            nerr = 10.0 if handling == "none" and flex != "rigid" else 1.0
            rows.append({"run_id": run, "flexure": flex, "flexure_handling": handling,
                         "flexure_sigma_scale": scale, "flexure_tau_s": tau, "seed_index": s,
                         "scheme": "velocity+attitude", "duration_s": 60.0,
                         "mu_err_norm_arcmin": err, "t_1mrad_err_s": 20.0,
                         **{f"nerr_{a}": nerr for a in "xyz"}})
            sigma = (0.0 * LIGHT) if flex == "rigid" else scale * LIGHT
            info[run] = {"flexure": {"sigma_arcmin": list(sigma),
                                     "tau_s": [0.5 if flex == "rigid" else tau] * 3}}
            hist[run] = pd.DataFrame({"t_s": t, "mu_err_x_arcmin": 20.0 * np.exp(-t / 10.0),
                                      "mu_err_y_arcmin": 0.0 * t, "mu_err_z_arcmin": 0.0 * t})
    return Campaign(pd.DataFrame(rows), info, hist)


def test_table_floor_coverage_and_time_to_twice_the_floor():
    data = _campaign(0.3)
    table = flexure_table(data, data.ok)
    assert len(table) == 13 and set(table["seeds"]) == {8}
    row = table[(table["sigma_arcmin"] > 9) & (table["tau_s"] == 8.0) &
                (table["flexure_handling"] == "none")].iloc[0]
    floor = np.linalg.norm(flexure_floor(3 * LIGHT, [8.0] * 3, 60.0))
    assert row["sigma_arcmin"] == pytest.approx(3 * np.linalg.norm(LIGHT))
    assert row["floor_arcmin"] == pytest.approx(floor)
    # 20' exp(-t / 10) falls below 2 floors at 10 ln(20 / (2 floor)); the next 0.5 s sample
    t_cross = 10.0 * np.log(20.0 / (FLOOR_MULTIPLE * floor))
    assert t_cross < row["t_floor"].value <= t_cross + 0.5
    assert row["inside3"].value == 0.0 and row["inside3"].hi < 0.2
    rigid = table[table["flexure"] == "rigid"].iloc[0]
    assert rigid["floor_arcmin"] == 0.0 and rigid["t_floor"].n == 0
    assert rigid["inside3"].value == 1.0


@pytest.mark.parametrize("effect, expected", [(0.3, "supported"), (1.0, "inconclusive"),
                                              (3.0, "refuted")])
def test_states_against_ignored_gets_its_verdict(effect, expected):
    data = _campaign(effect)
    section = flexure_findings([data])
    assert section.kind == "findings" and section.title == "Findings: flexure"
    assert section.paragraphs[0].startswith("Question (course notes 7.4.6)")
    (acc,) = [p for p in section.paragraphs if p.startswith("Accuracy at the largest")]
    for part in acc.split("τ = ")[1:]:
        states = part.split("as states against ignored ")[1].split(";")[0]
        assert states.endswith(f"({expected})")
        noise = part.split("as noise against ignored ")[1].split(";")[0]
        assert noise.endswith("(inconclusive)")
    (cover,) = [p for p in section.paragraphs if p.startswith("Share of the axis errors")]
    assert cover.count("ignored 0 % (95 % CI 0 to") == 2 and cover.count("% refuted") == 2
    assert cover.count("% not refuted") == 4
    assert len(section.items) == 3
    for item in section.items:
        assert len(item.figure.axes) == 2   # one panel per correlation time
        plt.close(item.figure)


def test_appendix_keeps_the_whole_index():
    data = _campaign(0.3)
    section = flexure_section(data, data.ok)
    assert section.kind == "appendix"
    (table,) = section.items
    assert table.data is data.ok and len(table.frame) == 13
