"""Design candidates: every suggestion of the search space is a scenario the envelope accepts,
the scenario TOML round-trips, and the flown record is judged against the aircraft's limits."""

import numpy as np
import optuna
import pandas as pd
import pytest

from aircraft_scenarios import ScenarioError, load_scenario
from aircraft_scenarios.envelope import envelope_for
from testbed.design.candidate import Candidate, candidate_scenario, scenario_toml
from testbed.design.flyability import HEIGHT_TOL_M, flyability
from testbed.design.space import space_for, suggest


@pytest.mark.parametrize("platform", ["737", "A4"])
def test_every_suggestion_is_inside_the_envelope(platform):
    """200 random draws of the space: each builds a valid scenario (no ScenarioError)."""
    space = space_for(platform, 300.0)
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=3))
    patterns = set()
    for _ in range(200):
        trial = study.ask()
        cand = suggest(trial, space)
        spec = candidate_scenario(cand)
        patterns.add(cand.pattern)
        assert spec.duration_s == 300.0
        assert sum(p.duration_s for p in spec.phases) >= spec.duration_s - 1e-6
        study.tell(trial, 0.0)
    assert patterns == {"wing-rock", "s-turn", "rock-then-s-turn"}


@pytest.mark.parametrize("pattern", ["wing-rock", "s-turn", "rock-then-s-turn"])
def test_scenario_toml_round_trip(tmp_path, pattern):
    spec = candidate_scenario(Candidate(pattern=pattern, duration_s=200.0), "mems", seed=5)
    path = tmp_path / "best.toml"
    path.write_text(scenario_toml(spec))
    back = load_scenario(path)
    assert back == spec
    assert back.sensors.slave_grade == "mems" and back.sensors.seed == 5


def test_default_candidate_is_the_builtin_wing_rock_flight():
    """The 737 wing-rock candidate flies what the built-in wing rock flies."""
    spec = candidate_scenario(Candidate(duration_s=120.0))
    builtin = load_scenario("wing-rock")
    for key in ("aircraft", "manoeuvre", "speed_mps", "alt_m", "heading_deg", "wing_rock",
                "lat_deg", "lon_deg", "duration_s"):
        assert getattr(spec, key) == getattr(builtin, key), key


def test_candidate_outside_the_envelope_is_one_line():
    with pytest.raises(ScenarioError, match=r"30 deg/s for 737") as exc:
        candidate_scenario(Candidate(rock_deg=40.0, rock_hz=0.4))
    assert "\n" not in str(exc.value)


def _flight(n_peak=1.2, roll_amp=20.0, lag_deg=0.0, dh_m=0.0):
    t = np.arange(0.0, 60.0, 0.01)
    cmd = roll_amp * np.sin(2 * np.pi * 0.2 * t)
    roll = cmd + lag_deg * np.cos(2 * np.pi * 0.2 * t)
    rate = np.gradient(np.radians(roll), t)
    return pd.DataFrame({"t_s": t, "load_factor_g": 1.0 + (n_peak - 1.0) * np.abs(np.sin(t)),
                         "roll_deg": roll, "omega_eb_y_radps": rate, "cmd_roll_deg": cmd,
                         "h_m": 3000.0 + dh_m * np.sin(0.1 * t)})


def test_flyability_inside_the_limits():
    fly = flyability(_flight(), envelope_for("737"))
    assert fly.flyable and fly.reason == ""
    # peak roll rate of a 20 deg, 0.2 Hz rock: 2 pi 0.2 20 = 25.1 deg/s
    assert fly.peak_roll_rate_dps == pytest.approx(2 * np.pi * 0.2 * 20.0, rel=1e-3)
    assert fly.peak_load_factor_g == pytest.approx(1.2, abs=1e-3)


@pytest.mark.parametrize("kw, words", [
    ({"n_peak": 2.3}, "load factor 2.3 g above 2 g"),
    ({"lag_deg": 3.0}, "RMS bank tracking error"),
    ({"dh_m": 1.5 * HEIGHT_TOL_M}, "height excursion"),
])
def test_flyability_names_the_limit_exceeded(kw, words):
    fly = flyability(_flight(**kw), envelope_for("737"))
    assert not fly.flyable and words in fly.reason
