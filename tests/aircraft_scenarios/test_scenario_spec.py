"""The scenario specification: defaults and validation against the envelope (errors name
the field)."""

import pytest

from aircraft_scenarios import (ScenarioError, ScenarioSpec, apply_overrides, bundled_aircraft,
                                load_scenario)

BASE = dict(name="t", aircraft="737", manoeuvre="level", lat_deg=45.0, alt_m=3000.0,
            speed_mps=200.0, duration_s=10.0)


def test_defaults():
    spec = ScenarioSpec(**BASE)
    assert spec.rate_hz == 200.0
    assert spec.wing_rock.amplitude_deg == 20.0
    assert spec.s_turn.bank_deg == 30.0
    assert spec.sensors.lever_arm_m == (5.0, 0.0, 0.0)
    assert spec.sensors.mu_arcmin == (10.0, 20.0, 30.0)
    assert spec.sensors.master_grade == "navigation"
    assert spec.sensors.slave_grade == "tactical"
    assert spec.sensors.imu_errors is True
    assert all(5 <= m.freq_hz <= 30 for m in spec.sensors.vibration.modes)
    assert load_scenario("parked").gusts.enabled is False


def test_bundled_aircraft_list():
    names = bundled_aircraft()
    assert "737" in names and "c172p" in names and "f16" in names


def _err(**kw) -> str:
    data = {**BASE, **kw}
    with pytest.raises(ValueError) as info:
        ScenarioSpec(**data)
    return str(info.value)


def test_unknown_aircraft_named():
    msg = _err(aircraft="Spitfire9")
    assert "aircraft" in msg and "Spitfire9" in msg


def test_untuned_aircraft_named():
    msg = _err(aircraft="B747")
    assert "aircraft" in msg and "B747" in msg


def test_negative_duration_named():
    assert "duration_s" in _err(duration_s=-1.0)


def test_rate_below_100_named():
    assert "rate_hz" in _err(rate_hz=50.0)


def test_impossible_wing_rock_frequency_named():
    msg = _err(manoeuvre="wing-rock", wing_rock={"amplitude_deg": 20.0, "frequency_hz": 1.0})
    assert "wing_rock.frequency_hz" in msg
    assert "roll rate" in msg


def test_wing_rock_amplitude_limit_named():
    msg = _err(manoeuvre="wing-rock", wing_rock={"amplitude_deg": 55.0, "frequency_hz": 0.01})
    assert "wing_rock.amplitude_deg" in msg


def test_s_turn_half_period_too_short_named():
    assert "s_turn.half_period_s" in _err(manoeuvre="s-turn", s_turn={"half_period_s": 5.0})


def test_unknown_key_named():
    assert "wingspan_m" in _err(wingspan_m=30.0)


def test_speed_out_of_envelope_named():
    assert "speed_mps" in _err(speed_mps=60.0)


def test_parked_must_not_move():
    msg = _err(aircraft="c172p", manoeuvre="parked", alt_m=100.0, speed_mps=3.0)
    assert "speed_mps" in msg


def test_taxi_speed_and_turn_limits_named():
    kw = dict(aircraft="c172p", manoeuvre="taxi", alt_m=100.0)
    assert "speed_mps" in _err(speed_mps=25.0, **kw)
    assert "taxi.turn_rate_dps" in _err(speed_mps=15.0, taxi={"turn_rate_dps": 30.0}, **kw)


def test_scenario_error_is_input_error():
    """The command line turns InputError into exit 2 and one line: so must a bad scenario."""
    from sinsalign.errors import InputError

    assert issubclass(ScenarioError, InputError)
    with pytest.raises(InputError) as info:
        load_scenario("no-such-scenario")
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("base, overrides, message", [
    ("level", ["speed_mps=250"], "speed_mps: 250 m/s is outside 130..240 m/s for 737"),
    ("level", ["alt_m=100"], "alt_m: 100 m is outside 500..10000 m for airborne 737"),
    ("level", ["manoeuvre=wing-rock", "wing_rock.amplitude_deg=50"],
     "wing_rock.amplitude_deg: 50 deg exceeds the 45 deg bank limit of 737"),
    ("level", ["manoeuvre=s-turn", "s_turn.bank_deg=50"],
     "s_turn.bank_deg: 50 deg exceeds the 45 deg bank limit of 737"),
    ("level", ["manoeuvre=s-turn", "s_turn.roll_rate_dps=40"],
     "s_turn.roll_rate_dps: 40 deg/s exceeds 30 deg/s for 737"),
    ("level", ["manoeuvre=accel-decel", "accel_decel.accel_mps2=2.0"],
     "accel_decel.accel_mps2: 2 m/s^2 exceeds 1 m/s^2 for 737"),
    ("taxi", ["speed_mps=20"], "speed_mps: taxi speed 20 m/s is outside 3..15 m/s for c172p"),
])
def test_envelope_messages_name_field_value_and_limit(base, overrides, message):
    """Each envelope check gives one line: the field, its value and the limit it breaks."""
    with pytest.raises(ScenarioError) as info:
        apply_overrides(load_scenario(base), overrides)
    msg = str(info.value)
    assert msg.endswith(message) and "\n" not in msg
