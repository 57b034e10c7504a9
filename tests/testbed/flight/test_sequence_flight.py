"""Manoeuvre sequences flown in JSBSim: every phase as commanded, smooth joins, inside the
737's envelope.

The 600 s ``wing-rock-s-turn`` flies in about 5 s of wall time (jsbsim 1.3.3, 200 Hz, one
core); every test here flies JSBSim and is marked slow.
"""

import numpy as np
import pytest

from aircraft_scenarios import ScenarioSpec, load_scenario
from testbed.flight.simulate import fly_truth
from test_fighter import assert_inside_envelope   # same directory: n, roll rate, height
from test_flight import amplitude_at, flown

#: Tolerance of the commanded bank of each phase (as for the fighter), fraction.
BANK_TOL = 0.05


def _phase_rows(df, spec):
    """Boolean row masks of the phases, in order."""
    t, start, out = df.t_s.values, 0.0, []
    for ph in spec.phases:
        out.append((t >= start) & (t < start + ph.duration_s))
        start += ph.duration_s
    return out


def _rock_amplitude(df, rows, f_hz, skip_end_s):
    """Wing-rock amplitude fitted over the phase's rows less its ramp-out period."""
    t = df.t_s.values
    keep = rows & (t < t[rows][-1] - skip_end_s)
    return amplitude_at(t[keep], df.roll_deg.values[keep], f_hz)


def _held_bank_error(df, rows, bank_deg):
    """Largest |roll - command| where the S-turn holds its bank [deg]."""
    cmd = df.cmd_roll_deg.values
    hold = rows & (np.abs(np.abs(cmd) - bank_deg) < 1e-9)
    assert np.any(hold & (cmd > 0)) and np.any(hold & (cmd < 0))
    return np.max(np.abs(df.roll_deg.values[hold] - cmd[hold]))


@pytest.mark.slow
def test_wing_rock_s_turn_flies_each_phase_as_commanded():
    # measured: rock amplitude +2.2 %, S-turn bank within 3.8 % (the roll-in overshoot),
    # n 0.97..1.17 g, roll rate 25.7 deg/s, height within 3.2 m
    spec = load_scenario("wing-rock-s-turn")
    df = flown("wing-rock-s-turn")
    assert len(df) == 600 * 200 + 1
    rock, turns = _phase_rows(df, spec)
    wr, st = spec.phases[0].wing_rock, spec.phases[1].s_turn
    amp = _rock_amplitude(df, rock, wr.frequency_hz, 1.0 / wr.frequency_hz)
    assert amp == pytest.approx(wr.amplitude_deg, rel=BANK_TOL)
    assert _held_bank_error(df, turns, st.bank_deg) < BANK_TOL * st.bank_deg
    assert_inside_envelope(df)


def _five_phases():
    data = load_scenario("wing-rock-s-turn").model_dump()
    data.update(duration_s=420.0, sequence=[
        {"manoeuvre": "level", "duration_s": 30.0},
        {"manoeuvre": "wing-rock", "duration_s": 60.0,
         "wing_rock": {"amplitude_deg": 15.0, "frequency_hz": 0.25}},
        {"manoeuvre": "s-turn", "duration_s": 90.0,
         "s_turn": {"bank_deg": 30.0, "half_period_s": 30.0, "roll_rate_dps": 10.0}},
        {"manoeuvre": "accel-decel", "duration_s": 180.0,
         "accel_decel": {"speed_change_mps": 15.0, "accel_mps2": 0.5, "hold_s": 15.0}},
        {"manoeuvre": "level", "duration_s": 60.0},
    ])
    return ScenarioSpec.model_validate(data)


@pytest.mark.slow
def test_every_join_of_a_five_phase_sequence_is_flown_smoothly():
    # measured: rock +2.7 %, S-turn bank within 3.8 %, speed within 0.45 m/s, heading
    # within 1.1 deg of the predicted one when the S-turns end (0.1 deg in the last level
    # phase), bank below 1.9 deg after them, n 0.97..1.17 g, roll rate 27.4 deg/s (the
    # rock's ramp in), height within 3.7 m
    spec = _five_phases()
    df = fly_truth(spec)
    level0, rock, turns, accel, level1 = _phase_rows(df, spec)
    wr = spec.phases[1].wing_rock
    t = df.t_s.values
    steady = rock & (t >= 30.0 + 1.0 / wr.frequency_hz)              # after its ramp in
    amp = _rock_amplitude(df, steady, wr.frequency_hz, 1.0 / wr.frequency_hz)
    assert amp == pytest.approx(wr.amplitude_deg, rel=BANK_TOL)
    assert _held_bank_error(df, turns, 30.0) < BANK_TOL * 30.0
    assert np.max(np.abs(df.airspeed_mps - df.cmd_speed_mps)) < 2.0
    assert df.cmd_speed_mps[accel].max() == 215.0
    # the S-turns rolled out to wings level; the level phases after them hold its heading
    assert np.max(np.abs(df.roll_deg[accel | level1])) < 3.0
    heading = (-df.yaw_deg.values) % 360.0
    err = (heading - df.cmd_heading_deg.values + 180.0) % 360.0 - 180.0
    assert np.max(np.abs(err[accel | level1])) < 3.0
    assert_inside_envelope(df)
