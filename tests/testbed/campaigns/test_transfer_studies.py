"""The ``transfer`` run kind, the transfer-alignment studies and their report sections."""

from __future__ import annotations

import math
from html import unescape

import numpy as np
import pandas as pd
import pytest
from scipy.stats import chi2

from reports import write_report
from reports.data import CampaignData
from reports.sections.transfer import claim_verdicts, flexure_floor
from reports.stats import ratio_ci, rms_ci
from testbed.campaigns.kinds import KINDS, get_kind
from aircraft_scenarios import load_scenario
from sinsalign.transfer import SCHEMES
from testbed.campaigns.kinds import TransferParams
from testbed.campaigns.kinds.transfer import (FLEXURE_PRESETS, OWN, VIBRATION_PRESETS,
                                              _cached_flight, scenario_spec)
from testbed.campaigns.runner import run_campaign
from testbed.campaigns.spec import CampaignError, expand, parse_campaign
from testbed.campaigns.studies import BEAT_ROCK_HZ, STUDIES

TRANSFER_STUDIES = ("matching", "motion", "vibration", "filter-period", "flexure")


def _same(a, b):
    return all(x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
               for x, y in zip(a.values(), b.values())) and list(a) == list(b)


@pytest.fixture(scope="module")
def short_run():
    kind = get_kind("transfer")
    params = kind.params.model_validate({"duration_s": 20.0, "vibration": "none",
                                         "flexure": "rigid", "flexure_handling": "none"})
    return kind, params, kind.run(params, np.random.default_rng(5))


@pytest.mark.slow
def test_transfer_kind_sane_metrics(short_run):
    _, params, out = short_run
    m = out.metrics
    # velocity+attitude on wing rock, rigid wing: the 60 arcmin prior shrinks to a few arcmin
    assert m["mu_err_norm_arcmin"] < 6.0
    for a in "xyz":
        assert 0.0 < m[f"sigma_mu_{a}_arcmin"] < 0.25 * params.sigma_mu0_arcmin
        assert m[f"nerr_{a}"] == pytest.approx(m[f"mu_err_{a}_arcmin"] / m[f"sigma_mu_{a}_arcmin"])
        t = m[f"t_1mrad_sigma_{a}_s"]
        assert math.isnan(t) or 0.0 <= t <= 20.0
    assert m["nees_mu"] == pytest.approx(sum(m[f"nerr_{a}"] ** 2 for a in "xyz"))
    assert 0.05 < m["nis_mean"] < 20.0
    # the slowest axis sets the all-axes time
    times = [m[f"t_1mrad_err_{a}_s"] for a in "xyz"]
    assert (math.isnan(m["t_1mrad_err_s"]) and any(map(math.isnan, times))) or \
        m["t_1mrad_err_s"] == max(times)
    assert m["theta_flex_rms_x_arcmin"] == 0.0  # rigid and no vibration


@pytest.mark.slow
def test_transfer_kind_tables(short_run):
    _, _, out = short_run
    hist, flight = out.tables["history"], out.tables["flight"]
    assert np.all(np.diff(hist["t_s"]) > 0) and hist["t_s"].iloc[-1] == pytest.approx(20.0)
    assert np.median(np.diff(hist["t_s"])) == pytest.approx(0.5)
    assert {"mu_err_x_arcmin", "sigma_mu_z_arcmin", "phi_err_U_arcmin"} <= set(hist)
    assert hist["mu_err_x_arcmin"].iloc[-1] == pytest.approx(out.metrics["mu_err_x_arcmin"])
    # the wing rock of the built-in scenario: roll +-20 deg
    assert 15.0 < flight["roll_deg"].max() < 25.0
    assert flight["heading_deg"].between(80.0, 100.0).all()


@pytest.mark.slow
def test_transfer_kind_independent_of_the_flight_cache(short_run):
    kind, params, out = short_run
    _cached_flight.cache_clear()
    again = kind.run(params, np.random.default_rng(5))
    assert _same(out.metrics, again.metrics)
    other = kind.run(params, np.random.default_rng(6))
    assert other.metrics["mu_err_x_arcmin"] != out.metrics["mu_err_x_arcmin"]


@pytest.mark.slow
def test_transfer_kind_mu_errors_are_honest_over_seeds():
    # The matching study's first 40 seeds of the short rigid run: the NEES of mu (3 axes)
    # summed over the seeds is chi-square with 3 degrees per seed.
    n_seeds = 40
    c = parse_campaign({"name": "mc", "kind": "transfer", "seed": 7420, "seeds": n_seeds,
                        "fixed": {"duration_s": 20.0, "vibration": "none", "flexure": "rigid",
                                  "flexure_handling": "none"}})
    kind = get_kind("transfer")
    nees = [kind.run(kind.params.model_validate(s.params), s.rng()).metrics["nees_mu"]
            for s in expand(c)]
    lo, hi = chi2.ppf([0.025, 0.975], 3 * n_seeds)
    assert lo <= sum(nees) <= hi


@pytest.mark.parametrize("raw, field", [
    ({"scheme": "velocty"}, "scheme"),
    ({"scenario": "loop"}, "scenario"),
    ({"scenario": "level", "wing_rock_hz": 0.3}, "wing_rock_hz"),
    ({"filter_period_s": 5.0}, "filter_period_s"),
    ({"vibration": "huge"}, "vibration"),
    ({"flexure": "pylon"}, "flexure"),
    ({"lever_arm_m": "wing"}, "lever_arm_m"),
])
def test_bad_params_name_the_field(raw, field):
    with pytest.raises(CampaignError, match=field) as info:
        parse_campaign({"name": "bad", "kind": "transfer", "grid": {k: [v] for k, v in
                                                                     raw.items()}})
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("name", TRANSFER_STUDIES)
def test_studies_validate_and_expand(name):
    # quick: 3-6 seeds, the fighter's 2 (matching-fighter, to keep study all --quick short)
    for quick, seeds, duration in ((True, (2, 6), 60.0), (False, (20, 30), 120.0)):
        campaigns = STUDIES[name].campaigns(quick)
        for c in campaigns:
            specs = expand(c)
            assert c.kind == "transfer" and c.seeds in range(seeds[0], seeds[1] + 1)
            assert {s.params["duration_s"] for s in specs} == {duration}
            assert len({s.run_id for s in specs}) == len(specs)


def test_own_sensors_keep_the_scenario_pylon():
    # "scenario" keeps the built-in's own lever arm, flexure and vibration; the presets
    # (and the default lever arm) replace them
    own = {"lever_arm_m": OWN, "flexure": OWN, "vibration": OWN}
    for name in ("fighter-wing-rock", "fighter-s-turn", "wing-rock"):
        built = load_scenario(name).sensors
        got = scenario_spec(TransferParams(scenario=name, **own), seed=3).sensors
        assert (got.lever_arm_m, got.flexure, got.vibration) == (
            built.lever_arm_m, built.flexure, built.vibration)
        assert got.seed == 3
        preset = scenario_spec(TransferParams(scenario=name, flexure="heavy",
                                              vibration="none")).sensors
        assert preset.flexure == FLEXURE_PRESETS["heavy"]
        assert preset.vibration == VIBRATION_PRESETS["none"]
        assert preset.lever_arm_m == (5.0, 0.0, 0.0)
    # on the 737 the scenario's own lever arm and vibration are the defaults
    assert load_scenario("wing-rock").sensors.vibration == VIBRATION_PRESETS["nominal"]
    assert load_scenario("fighter-wing-rock").sensors.lever_arm_m == (3.2, -0.5, -0.9)


def test_fighter_matching_campaign():
    for quick in (True, False):
        fighter = {c.name: c for c in STUDIES["matching"].campaigns(quick)}["matching-fighter"]
        specs = expand(fighter)
        assert {(s.params["lever_arm_m"], s.params["flexure"]) for s in specs} == {(OWN, OWN)}
        rock = [s for s in specs if s.params["scenario"] == "fighter-wing-rock"]
        assert {s.params["vibration"] for s in rock} == ({OWN} if quick else
                                                         {OWN, "none", "strong"})
        assert {s.params["scheme"] for s in rock} == set(SCHEMES)
        turns = {s.params["scenario"] for s in specs} - {"fighter-wing-rock"}
        assert turns == (set() if quick else {"fighter-s-turn"})


def test_quick_sizes_fit_the_budget():
    # ~0.7 s per run on one core: every transfer study together well inside 15 min on two
    runs = sum(len(expand(c)) for n in TRANSFER_STUDIES for c in STUDIES[n].campaigns(True))
    assert runs < 800


def test_filter_period_grid_holds_the_beat_periods_and_their_neighbours():
    for quick, shortest in ((True, 0.02), (False, 0.01)):
        periods = STUDIES["filter-period"].campaigns(quick)[0].grid[0]["filter_period_s"]
        for beat in (1 / (4 * BEAT_ROCK_HZ), 1 / (2 * BEAT_ROCK_HZ)):
            i = [j for j, p in enumerate(periods) if np.isclose(p, beat)][0]
            assert 0 < i < len(periods) - 1
        assert min(periods) == shortest and max(periods) == 2.0


def test_flexure_floor_closed_form():
    # long record: sigma sqrt(4 / (beta T)); short record: sigma itself
    beta = 2.146 / 8.0
    assert flexure_floor(8.0, 8.0, 60.0) == pytest.approx(8.0 * np.sqrt(4 / (beta * 60.0)))
    assert flexure_floor(8.0, 8.0, 1.0) == pytest.approx(8.0)
    assert np.all(flexure_floor([1, 2, 3], [0.5, 0.5, 0.5], 120.0) < [1, 2, 3])


def test_kind_is_registered():
    assert "transfer" in KINDS and KINDS["transfer"].seeded


@pytest.mark.slow
def test_tiny_study_end_to_end(tmp_path):
    campaign = parse_campaign({
        "name": "tiny", "kind": "transfer", "seed": 3, "seeds": 2,
        "fixed": {"duration_s": 15.0, "history_step_s": 1.0, "flight_step_s": 0.5},
        "grid": {"scheme": ["velocity", "attitude", "velocity+attitude"],
                 "vibration": ["none", "strong"]}})
    res = run_campaign(campaign, tmp_path, workers=2, progress=False)
    assert res.ok == 12 and res.failed == 0
    html, pdf = write_report(tmp_path)
    text = html.read_text()
    for title in ("tiny: conclusions", "The notes&#39; claims", "Setup", "Flight: wing-rock",
                  "Appendix: tiny, every configuration", "Error histories"):
        assert title in text
    assert pdf.stat().st_size > 20_000
    # a number of the conclusions, recomputed from the index
    data = CampaignData(tmp_path)
    ok = data.ok
    base = ok[ok["vibration"] == "none"] if "nominal" not in set(ok["vibration"]) else ok
    best = base.groupby("scheme")["mu_err_norm_arcmin"].apply(rms_ci)
    name = min(best.index, key=lambda s: best[s].value)
    assert (f"{name} is the most accurate, RMS final |μ error| "
            f"{best[name].text('arcmin')}") in unescape(text)
    verdicts = claim_verdicts(ok)
    assert set(verdicts["scheme"]) <= {"velocity", "attitude", "velocity+attitude"}
    assert set(verdicts["verdict"]) <= {"supported", "refuted", "inconclusive"}
    row = verdicts[(verdicts["scheme"] == "velocity") & (verdicts["claim"] == "accurate")]
    a, b = (base.loc[base["scheme"] == s].sort_values("seed_index")["mu_err_norm_arcmin"]
            for s in ("velocity", "attitude"))
    others = np.sqrt(b.to_numpy() * base.loc[base["scheme"] == "velocity+attitude"]
                     .sort_values("seed_index")["mu_err_norm_arcmin"].to_numpy())
    assert row["value"].iloc[0] == pytest.approx(ratio_ci(a, others).value, rel=1e-9)
    assert isinstance(pd.read_parquet(tmp_path / "index.parquet"), pd.DataFrame)
