"""Manoeuvre sequences: validation (one-line errors naming the phase's field), the joins of
the bank, speed and heading schedules, and the built-in ``wing-rock-s-turn``."""

import math

import numpy as np
import pytest

from aircraft_scenarios import ScenarioError, ScenarioSpec, apply_overrides, load_scenario
from aircraft_scenarios.schedules import BankSchedule, HeadingSchedule, SpeedSchedule
from sinsalign.units import G0


def _seq(*overrides):
    """wing-rock-s-turn with overrides (raises ScenarioError)."""
    return apply_overrides(load_scenario("wing-rock-s-turn"), list(overrides))


def _msg(*overrides):
    with pytest.raises(ScenarioError) as info:
        _seq(*overrides)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def test_builtin_is_a_600_s_737_wing_rock_then_s_turns_described_by_its_parameters():
    spec = load_scenario("wing-rock-s-turn")
    assert (spec.aircraft, spec.manoeuvre, spec.duration_s) == ("737", "sequence", 600.0)
    assert [p.manoeuvre for p in spec.phases] == ["wing-rock", "s-turn"]
    assert spec.sensors == load_scenario("wing-rock").sensors      # its light flexure
    text = "; then ".join(p.text() for p in spec.phases)
    assert text == ("wing rock 20 deg at 0.2 Hz for 300 s; then S-turns +-30 deg every 30 s "
                    "(rolling at 10 deg/s) for 300 s")
    assert text in " ".join(spec.description.split())


@pytest.mark.parametrize("overrides, message", [
    (["sequence.1.manoeuvre=barrel-roll"],
     "sequence.1.manoeuvre: unknown manoeuvre 'barrel-roll' (phases: level, wing-rock, "
     "s-turn, accel-decel)"),
    (["sequence.0.manoeuvre=taxi"],
     "sequence.0.manoeuvre: 'taxi' is a ground manoeuvre; a sequence flies airborne ones "
     "(level, wing-rock, s-turn, accel-decel)"),
    (["sequence.0.manoeuvre=sequence"],
     "sequence.0.manoeuvre: a sequence cannot contain a sequence (phases: level, wing-rock, "
     "s-turn, accel-decel)"),
    (["sequence.1.duration_s=290"],
     "sequence: the phases last 590 s in all, less than duration_s = 600 s"),
    (["sequence.0.duration_s=15", "duration_s=300"],
     "sequence.0.duration_s: 15 s is shorter than the 20 s a wing-rock phase needs (4 periods "
     "at 0.2 Hz: one to ramp in, two steady, one to ramp out)"),
    (["sequence.1.duration_s=50", "sequence.0.duration_s=550"],
     "sequence.1.duration_s: 50 s is shorter than the 60 s a s-turn phase needs (a turn each "
     "way, 2 half periods)"),
    (["sequence.1.s_turn.bank_deg=50"],
     "sequence.1.s_turn.bank_deg: 50 deg exceeds the 45 deg bank limit of 737"),
    (["sequence.0.wing_rock.frequency_hz=0.3"],
     "sequence.0.wing_rock.frequency_hz: 0.3 Hz at 20 deg needs a 37.7 deg/s roll rate, more "
     "than 30 deg/s for 737 (max 0.239 Hz at this amplitude)"),
    (["sequence.1.manoeuvre=accel-decel", "sequence.1.accel_decel.accel_mps2=2"],
     "sequence.1.accel_decel.accel_mps2: 2 m/s^2 exceeds 1 m/s^2 for 737"),
    (["manoeuvre=level"],
     "sequence: phases are flown only with manoeuvre = 'sequence' (manoeuvre is 'level')"),
])
def test_sequence_errors_are_one_line_naming_the_phase_field(overrides, message):
    assert _msg(*overrides).endswith(message)


def test_empty_sequence_and_phase_outside_a_sequence_refused():
    with pytest.raises(ScenarioError, match="needs at least one"):
        apply_overrides(load_scenario("level"), ["manoeuvre=sequence"])


def test_shorter_record_flies_the_start_of_the_sequence():
    spec = _seq("duration_s=60")
    assert spec.duration_s == 60.0 and len(spec.phases) == 2
    bank, full = BankSchedule(spec), BankSchedule(load_scenario("wing-rock-s-turn"))
    assert all(bank(t) == full(t) for t in np.linspace(-5.0, 60.0, 131))


def test_single_manoeuvre_is_one_phase_and_its_schedule_is_unchanged():
    spec = load_scenario("wing-rock")
    assert [(p.manoeuvre, p.duration_s) for p in spec.phases] == [("wing-rock", 120.0)]
    assert load_scenario("taxi").phases == ()
    bank = BankSchedule(spec)
    A, w = math.radians(20.0), 2 * math.pi * 0.2
    assert bank(119.9)[0] == pytest.approx(A * math.sin(w * 119.9), abs=1e-12)  # no ramp out


def _sampled(schedule, t0, t1, step=1e-3):
    t = np.arange(t0, t1, step)
    return t, np.array([schedule(x) for x in t])


def _assert_continuous(schedule, t0, t1, value_step, step=1e-3):
    """Values change by less than value_step per step (no jump), and the rate is the value's
    derivative (to a step's change where the rate steps: kinks of the S-turn and the
    accel-decel, where the rate changes sign at most)."""
    t, y = _sampled(schedule, t0, t1, step)
    assert np.max(np.abs(np.diff(y[:, 0]))) < value_step
    err = np.abs(np.diff(y[:, 0]) - 0.5 * (y[1:, 1] + y[:-1, 1]) * step)
    assert np.max(err) < value_step and np.median(err) < 1e-6 * value_step
    return t, y


def test_wing_rock_ramps_out_to_wings_level_and_s_turns_start_there():
    spec = load_scenario("wing-rock-s-turn")
    bank = BankSchedule(spec)
    rate_max = math.radians(2 * math.pi * 0.2 * 20.0)                  # A w
    t, y = _assert_continuous(bank, 280.0, 320.0, value_step=rate_max * 1e-3 * 1.001)
    assert bank(300.0) == (0.0, 0.0)
    A, w = math.radians(20.0), 2 * math.pi * 0.2
    assert bank(294.5)[0] == pytest.approx(A * math.sin(w * 294.5), abs=1e-12)  # steady until
    assert abs(bank(297.5)[0]) < 0.5 * A                                # the last period
    assert np.max(np.abs(y[:, 1])) <= rate_max * (1 + 1e-12)          # the ramp needs no more roll rate
    assert bank(303.0)[0] == pytest.approx(math.radians(30.0))         # rolled in at 10 deg/s
    assert bank.kind_at(299.99) == "wing-rock" and bank.kind_at(300.0) == "s-turn"
    assert bank.accel(297.0) == 0.0 and bank.accel(150.0) != 0.0


def test_later_wing_rock_ramps_in_and_s_turn_rolls_out_before_level():
    data = load_scenario("wing-rock-s-turn").model_dump()
    data["sequence"] = [
        {"manoeuvre": "level", "duration_s": 100.0},
        {"manoeuvre": "wing-rock", "duration_s": 100.0},
        {"manoeuvre": "s-turn", "duration_s": 100.0},
        {"manoeuvre": "accel-decel", "duration_s": 200.0,
         "accel_decel": {"speed_change_mps": 10.0, "accel_mps2": 0.5, "hold_s": 20.0}},
        {"manoeuvre": "level", "duration_s": 100.0},
    ]
    spec = ScenarioSpec.model_validate(data)
    bank, speed = BankSchedule(spec), SpeedSchedule(spec)
    assert [bank.active_at(t) for t in (50, 150, 250, 350, 550)] == [False, True, True, False,
                                                                      False]
    rate = math.radians(10.0)
    _assert_continuous(bank, 95.0, 105.0, value_step=math.radians(25.2) * 1e-3)
    assert abs(bank(101.0)[0]) < math.radians(20.0) * 0.1             # still ramping in
    _, y = _assert_continuous(bank, 280.0, 300.0, value_step=rate * 1.001e-3)
    assert y[-1, 0] == pytest.approx(0.0, abs=rate * 1.1e-3)           # wings level at 300 s
    assert bank(299.0)[0] == pytest.approx(-rate * 1.0)                # rolling out at 10 deg/s
    # the accel-decel phase ends back at speed_mps (its 60 s cycle is cut at 200 s)
    _, v = _assert_continuous(speed, 300.0, 510.0, value_step=0.5 * 1.001e-3)
    assert speed(500.0) == (200.0, 0.0) and np.max(v[:, 0]) == pytest.approx(210.0)
    assert speed(495.0)[0] == pytest.approx(202.5)


def test_heading_after_an_s_turn_phase_is_the_turn_it_made():
    """An S-turn of two half periods turns by g/v 2 B tan(B) / r (the roll-ins and roll-out
    are the only asymmetric parts); the level phase after it holds that heading."""
    spec = apply_overrides(load_scenario("wing-rock-s-turn"),
                           ["sequence.0.manoeuvre=s-turn", "sequence.0.duration_s=60",
                            "sequence.1.manoeuvre=level", "sequence.1.duration_s=540"])
    heading = HeadingSchedule(spec)
    B, r = math.radians(30.0), math.radians(10.0)
    turn = G0 / 200.0 * 2.0 * B * math.tan(B) / r
    assert heading(30.0)[0] == pytest.approx(math.radians(90.0), abs=1e-12)
    assert heading(100.0)[0] == pytest.approx(math.radians(90.0) + turn, abs=1e-5)
    assert heading(100.0)[1] == 0.0
