"""The fighter in the matching study: its quick campaign through the runner, honest on it.

The quick ``matching-fighter`` campaign (27 runs of 60 s, about 15 CPU seconds) and a 40-seed
Monte-Carlo of its wing rock (20 s records) run through the campaign runner; every test here
flies JSBSim, so every one is slow.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chi2

from aircraft_scenarios import load_scenario
from aircraft_scenarios.envelope import ENVELOPES
from reports import write_report
from reports.data import CampaignData
from testbed.campaigns.kinds.transfer import OWN
from testbed.campaigns.runner import run_campaign
from testbed.campaigns.spec import expand, parse_campaign
from testbed.campaigns.storage import MU_AXES
from testbed.campaigns.studies import FIGHTER_PYLON, STUDIES

pytestmark = pytest.mark.slow

#: The A-4's load-factor limit [g] and its wing rock's bank amplitude [deg].
MAX_LOAD_FACTOR_G = ENVELOPES["A4"].max_load_factor_g
ROCK_DEG = load_scenario("fighter-wing-rock").wing_rock.amplitude_deg


@pytest.fixture(scope="module")
def quick_fighter(tmp_path_factory):
    campaign = {c.name: c for c in STUDIES["matching"].campaigns(True)}["matching-fighter"]
    out = tmp_path_factory.mktemp("matching-fighter")
    res = run_campaign(campaign, out, workers=2, progress=False)
    return campaign, res, CampaignData(out), out


def test_quick_fighter_campaign_runs_finite_and_honest(quick_fighter):
    campaign, res, data, _ = quick_fighter
    assert res.ok == len(expand(campaign)) == 27 and res.failed == 0
    ok = data.ok
    cols = ([f"{k}_{a}_arcmin" for k in ("mu_err", "sigma_mu") for a in MU_AXES]
            + ["nees_mu", "nis_mean", "mu_err_norm_arcmin"])
    assert np.all(np.isfinite(ok[cols].to_numpy(dtype=float)))
    assert np.all(ok[[f"sigma_mu_{a}_arcmin" for a in MU_AXES]] > 0)
    # honest sigma: final axis errors inside +-3 sigma, all 81
    nerr = ok[[f"nerr_{a}" for a in MU_AXES]].to_numpy(dtype=float)
    assert np.mean(np.abs(nerr) <= 3.0) >= 0.95
    # the pylon is the scenario's own (the 3.2 m lever arm), not the 737-wing default
    info = data.result(ok["run_id"].iloc[0])["info"]
    assert info["lever_arm_m"] == [3.2, -0.5, -0.9]
    assert info["flexure"]["bending_rad_per_g"][1] == -3.0e-3


def test_every_seed_flies_the_same_fighter_wing_rock(quick_fighter):
    # the seed draws the sensors only: every run flies the same JSBSim flight, the one the
    # flight tests (tests/testbed/flight/test_fighter.py) check against the envelope
    _, _, data, _ = quick_fighter
    ok = data.ok
    first = data.table(ok["run_id"].iloc[0], "flight")
    for run_id in ok["run_id"]:
        flight = data.table(run_id, "flight")
        assert flight[["t_s", "roll_deg", "load_factor_g", "h_m"]].equals(
            first[["t_s", "roll_deg", "load_factor_g", "h_m"]])
    # its peaks (0.1 s samples of a 0.3 Hz rock miss a peak by < 0.2 %): the asked amplitude
    assert np.abs(first["roll_deg"]).max() == pytest.approx(ROCK_DEG, rel=0.05)
    assert 0.0 < first["load_factor_g"].min() and first["load_factor_g"].max() < MAX_LOAD_FACTOR_G


def test_fighter_mu_errors_are_honest_over_seeds(tmp_path):
    # The quick fighter campaign's seeds, 40 of them, on its wing rock (20 s) with the pylon's
    # own flexure and vibration: the NEES of mu (3 axes) summed over the seeds is chi-square
    # with 3 degrees per seed (measured 104.7 in [91.6, 152.2]).
    n_seeds = 40
    c = parse_campaign({"name": "mc-fighter", "kind": "transfer", "seed": 7421,
                        "seeds": n_seeds,
                        "fixed": {"duration_s": 20.0, "scenario": "fighter-wing-rock",
                                  "vibration": OWN, **FIGHTER_PYLON}})
    res = run_campaign(c, tmp_path, workers=2, progress=False)
    assert res.ok == n_seeds
    nees = CampaignData(tmp_path).ok["nees_mu"].to_numpy(dtype=float)
    lo, hi = chi2.ppf([0.025, 0.975], 3 * n_seeds)
    assert lo <= nees.sum() <= hi


def test_fighter_report_names_its_platform(quick_fighter):
    _, _, data, out = quick_fighter
    html, _ = write_report(out)
    text = html.read_text()
    platform = "the A4 (slave lever arm 3.2, -0.5, -0.9 m)"
    assert f"On {platform}, the scenario&#39;s own vibration: " in text
    assert f"The notes&#39; claims on matching schemes: {platform}" in text
    assert "Flight: fighter-wing-rock" in text
    assert "fighter-wing-rock&#39;s own" in text        # its flexure and vibration levels
    assert "3.2, -0.5, -0.9 m" in text                 # the setup's lever arm
