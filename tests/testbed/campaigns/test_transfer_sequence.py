"""The transfer run kind on a manoeuvre sequence: its record length and wing-rock overrides
reach the phases, and a run describes the phases it flew."""

import numpy as np
import pytest

from testbed.campaigns.kinds.transfer import TransferParams, run_transfer_kind, scenario_spec


def test_record_length_and_rocking_reach_every_wing_rock_phase():
    p = TransferParams(scenario="wing-rock-s-turn", duration_s=120.0, wing_rock_hz=0.15,
                       wing_rock_deg=25.0)
    spec = scenario_spec(p)
    rock, turns = spec.sequence
    assert spec.duration_s == 120.0
    assert (rock.wing_rock.frequency_hz, rock.wing_rock.amplitude_deg) == (0.15, 25.0)
    assert turns.s_turn == scenario_spec(TransferParams(scenario="wing-rock-s-turn")
                                         ).sequence[1].s_turn


def test_rocking_of_a_scenario_without_wing_rock_is_refused_in_one_line():
    with pytest.raises(ValueError, match="scenario 's-turn' is s-turn, with no wing rock"):
        TransferParams(scenario="s-turn", wing_rock_hz=0.3)


@pytest.mark.slow
def test_a_run_on_the_sequence_describes_its_phases():
    p = TransferParams(scenario="wing-rock-s-turn", duration_s=20.0, vibration="none")
    out = run_transfer_kind(p, np.random.default_rng(0))
    assert out.info["phases"] == ["wing rock 20 deg at 0.2 Hz for 300 s",
                                  "S-turns +-30 deg every 30 s (rolling at 10 deg/s) for 300 s"]
    assert out.info["wing_rock"] == {"amplitude_deg": 20.0, "frequency_hz": 0.2}
    assert out.info["s_turn"] == {"bank_deg": 30.0, "half_period_s": 30.0, "roll_rate_dps": 10.0}
    assert np.isfinite(out.metrics["mu_err_norm_arcmin"])
