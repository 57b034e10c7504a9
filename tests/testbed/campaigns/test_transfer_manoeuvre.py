"""The manoeuvre parameters of a transfer run (wing rock, S-turns): they reach every matching
phase, key the cached flight, are flown, and impossible values are refused in one line."""

import numpy as np
import pytest

from testbed.campaigns.kinds.transfer import (TransferParams, _cached_flight,
                                              _flight_overrides, scenario_spec)
from testbed.campaigns.spec import CampaignError, expand, parse_campaign
from testbed.campaigns.studies import MOTION_SWEEPS, STUDIES


def _overrides(**kw):
    p = TransferParams(**kw)
    return _flight_overrides(p, scenario_spec(p))


def test_without_manoeuvre_parameters_the_flight_is_the_one_flown_before():
    # the overrides key the cached flight; runs of the earlier parameters fly what they flew
    assert _overrides(scenario="s-turn") == ["duration_s=60.0"]
    assert _overrides(wing_rock_hz=0.3, wing_rock_deg=10.0) == [
        "duration_s=60.0", "wing_rock.frequency_hz=0.3", "wing_rock.amplitude_deg=10.0"]


def test_s_turn_parameters_reach_the_flight_and_its_cache_key():
    spec = scenario_spec(TransferParams(scenario="s-turn", s_turn_bank_deg=20.0,
                                        s_turn_half_period_s=15.0))
    assert (spec.s_turn.bank_deg, spec.s_turn.half_period_s, spec.s_turn.roll_rate_dps) == (
        20.0, 15.0, 10.0)
    assert _overrides(scenario="s-turn", s_turn_bank_deg=20.0) == [
        "duration_s=60.0", "s_turn.bank_deg=20.0"]


def test_every_s_turn_phase_of_a_sequence_gets_the_parameters():
    p = TransferParams(scenario="wing-rock-s-turn", duration_s=600.0, s_turn_bank_deg=40.0,
                       s_turn_half_period_s=20.0)
    rock, turns = scenario_spec(p).sequence
    assert (turns.s_turn.bank_deg, turns.s_turn.half_period_s) == (40.0, 20.0)
    assert rock == scenario_spec(TransferParams(scenario="wing-rock-s-turn",
                                                duration_s=600.0)).sequence[0]


@pytest.mark.parametrize("grid, message", [
    # the 737's envelope: 45 deg bank, 30 deg/s roll rate, 0.4 Hz roll bandwidth, 5 s at bank
    ({"scenario": ["s-turn"], "s_turn_bank_deg": [50.0]},
     "s_turn.bank_deg: 50 deg exceeds the 45 deg bank limit of 737"),
    ({"scenario": ["s-turn"], "s_turn_half_period_s": [10.0]},
     "s_turn.half_period_s: 10 s leaves less than 5 s at bank after the 6.0 s roll reversal"),
    ({"scenario": ["wing-rock"], "wing_rock_deg": [20.0], "wing_rock_hz": [0.4]},
     "needs a 50.3 deg/s roll rate, more than 30 deg/s"),
    ({"scenario": ["level"], "s_turn_bank_deg": [20.0]},
     "s_turn_bank_deg: scenario 'level' is level, with no S-turn"),
    ({"scenario": ["wing-rock"], "s_turn_half_period_s": [20.0], "s_turn_bank_deg": [20.0]},
     "s_turn_bank_deg / s_turn_half_period_s: scenario 'wing-rock' is wing-rock, with no "
     "S-turn"),
    ({"scenario": ["s-turn"], "s_turn_bank_deg": [-5.0]},
     "grid[0].s_turn_bank_deg: Input should be greater than 0"),
    ({"scenario": ["s-turn"], "s_turn_half_period_s": [1000.0]},
     "grid[0].s_turn_half_period_s: Input should be less than or equal to 600"),
])
def test_impossible_manoeuvres_are_one_line_errors(grid, message):
    with pytest.raises(CampaignError) as info:
        parse_campaign({"name": "bad", "kind": "transfer", "grid": grid})
    assert message in str(info.value) and "\n" not in str(info.value)


def test_motion_study_sweeps_the_parameters_inside_the_envelope():
    for quick, seeds, n_values, n_schemes in ((True, 4, 3, 3), (False, 20, 5, 4)):
        (campaign,) = STUDIES["motion"].campaigns(quick)
        specs = expand(campaign)  # every point passed the envelope checks
        assert campaign.seeds == seeds
        points = {s.point_id for s in specs}
        assert len(specs) == seeds * len(points)
        for name, sizes in MOTION_SWEEPS.items():
            flown = {s.params[name] for s in specs} - {None}
            assert sorted(flown) == sizes[0 if quick else 1] and len(flown) == n_values
        # the sweeps fly one scheme; the reference flights (level, taxi, the built-in wing
        # rock and S-turns) the key schemes
        schemes = {}
        for s in specs:
            p = s.params
            key = (p["scenario"], p["wing_rock_deg"], p["wing_rock_hz"], p["s_turn_bank_deg"],
                   p["s_turn_half_period_s"])
            schemes.setdefault(key, set()).add(p["scheme"])
        n_flights = 2 + 2 * (2 * n_values - 1)
        assert sorted(map(len, schemes.values())) == [1] * (n_flights - 4) + [n_schemes] * 4
        assert {k[0] for k, v in schemes.items() if len(v) > 1} == {
            "level", "taxi", "wing-rock", "s-turn"}


def _flight(**kw):
    p = TransferParams(**kw)
    return _cached_flight(p.scenario, tuple(_flight_overrides(p, scenario_spec(p))))


@pytest.mark.slow
def test_the_rock_amplitude_and_frequency_are_flown():
    # 12 deg at 0.3 Hz (22.6 deg/s): the roll's least-squares sinusoid at 0.3 Hz over the
    # whole record has the commanded amplitude within the controllers' 10 % (envelope.py)
    truth = _flight(duration_s=30.0, wing_rock_deg=12.0, wing_rock_hz=0.3)
    t, roll = truth["t_s"].to_numpy(), truth["roll_deg"].to_numpy()
    w = 2 * np.pi * 0.3
    basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(basis, roll, rcond=None)
    assert np.hypot(*coef[:2]) == pytest.approx(12.0, rel=0.10)
    residual = roll - basis @ coef
    assert np.sqrt(np.mean(residual**2)) < 0.1 * 12.0   # it is that sinusoid, not another


@pytest.mark.slow
def test_the_s_turn_bank_and_half_period_are_flown():
    # +-20 deg every 15 s, rolled at 10 deg/s: held banks within 10 % of 20 deg, the first
    # reversal crosses wings level 15 s + 20 deg / (10 deg/s) = 17 s into the record
    truth = _flight(scenario="s-turn", duration_s=40.0, s_turn_bank_deg=20.0,
                    s_turn_half_period_s=15.0)
    t, roll = truth["t_s"].to_numpy(), truth["roll_deg"].to_numpy()
    for lo, hi, sign in ((6.0, 15.0, 1.0), (21.0, 30.0, -1.0), (36.0, 40.0, 1.0)):
        held = sign * roll[(t >= lo) & (t <= hi)]
        assert held.min() > 18.0 and held.max() < 22.0
    crossing = t[np.flatnonzero((t > 5.0) & (roll < 0.0))[0]]
    assert crossing == pytest.approx(17.0, abs=1.0)
    assert np.abs(truth["load_factor_g"]).max() < 2.0    # the 737's load-factor limit
