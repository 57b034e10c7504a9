"""Scenario specification: loading, validation (errors name the field), overrides, schedules."""

import math

import pytest

from aircraft_scenarios import (MANOEUVRES, ScenarioError, ScenarioSpec, apply_overrides,
    bundled_aircraft, list_builtin, load_scenario)
from aircraft_scenarios.schedules import BankSchedule, HeadingSchedule, SpeedSchedule

BUILTIN = ["parked", "parked-gusty", "taxi", "level", "s-turn", "wing-rock", "accel-decel"]

BASE = dict(name="t", aircraft="737", manoeuvre="level", lat_deg=45.0, alt_m=3000.0,
            speed_mps=200.0, duration_s=10.0)


def test_list_builtin_has_every_manoeuvre():
    items = list_builtin()
    names = [i["name"] for i in items]
    assert set(BUILTIN) <= set(names)
    assert {i["manoeuvre"] for i in items} == set(MANOEUVRES)
    assert all(i["description"] for i in items)


@pytest.mark.parametrize("name", BUILTIN)
def test_builtin_loads(name):
    spec = load_scenario(name)
    assert spec.name == name
    assert spec.rate_hz >= 100 and spec.duration_s > 0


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


def test_malformed_toml(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text('name = "x"\naircraft = 737"\n')
    with pytest.raises(ScenarioError, match="malformed TOML"):
        load_scenario(p)


def test_toml_unknown_key_and_one_line(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('name = "x"\naircraft = "737"\nmanoeuvre = "level"\nlat_deg = 45.0\n'
                 'alt_m = 3000.0\nspeed_mps = 200.0\nduration_s = 5.0\n'
                 '[sensors]\nlever_arm = [1.0, 0.0, 0.0]\n')
    with pytest.raises(ScenarioError) as info:
        load_scenario(p)
    msg = str(info.value)
    assert "sensors.lever_arm" in msg and "unknown key" in msg and "\n" not in msg


def test_unknown_scenario_name():
    with pytest.raises(ScenarioError, match="no-such-scenario"):
        load_scenario("no-such-scenario")


def test_overrides_apply_and_validate():
    spec = load_scenario("wing-rock")
    new = apply_overrides(spec, ["wing_rock.frequency_hz=0.1", "sensors.flexure.sigma_arcmin=3",
                                 "sensors.lever_arm_m=[4.0, 0.5, 0.0]", "gusts.enabled=true",
                                 "sensors.slave_grade=mems", "duration_s=30"])
    assert new.wing_rock.frequency_hz == 0.1
    assert new.sensors.flexure.sigma_arcmin == (3.0, 3.0, 3.0)
    assert new.sensors.lever_arm_m == (4.0, 0.5, 0.0)
    assert new.gusts.enabled is True
    assert new.sensors.slave_grade == "mems"
    assert new.duration_s == 30.0
    assert spec.wing_rock.frequency_hz == 0.2  # original untouched
    taxi = apply_overrides(load_scenario("taxi"), ["taxi.turns.0.delta_deg=45"])
    assert taxi.taxi.turns[0].delta_deg == 45.0


@pytest.mark.parametrize("override, field", [
    ("sensors.flexure.sigma=3", "sensors.flexure.sigma"),
    ("nosuchkey=1", "nosuchkey"),
    ("wing_rock.frequency_hz=0.9", "wing_rock.frequency_hz"),
    ("duration_s=-5", "duration_s"),
    ("aircraft=Concorde2", "aircraft"),
    ("taxi.turns.9.delta_deg=1", "taxi.turns.9"),
])
def test_override_errors_name_the_field(override, field):
    with pytest.raises(ScenarioError) as info:
        apply_overrides(load_scenario("wing-rock" if "taxi" not in override else "taxi"),
                        [override])
    assert field in str(info.value)


def test_override_needs_equals():
    with pytest.raises(ScenarioError, match="key=value"):
        apply_overrides(load_scenario("level"), ["duration_s"])


def test_wing_rock_schedule_is_sine_after_settle():
    spec = load_scenario("wing-rock")
    bank = BankSchedule(spec)
    A, w = math.radians(20.0), 2 * math.pi * 0.2
    for t in (0.0, 0.3, 1.25, 7.7):
        phi, phid = bank(t)
        assert phi == pytest.approx(A * math.sin(w * t), abs=1e-12)
        assert phid == pytest.approx(A * w * math.cos(w * t), abs=1e-12)
    assert bank(-spec.settle_time_s) == (0.0, 0.0)


def test_s_turn_schedule():
    spec = load_scenario("s-turn")
    bank = BankSchedule(spec)
    B = math.radians(30.0)
    assert bank(-1.0)[0] == 0.0
    assert bank(15.0)[0] == pytest.approx(B)
    assert bank(45.0)[0] == pytest.approx(-B)
    assert bank(30.0 + 3.0)[0] == pytest.approx(B - math.radians(10.0) * 3.0)


def test_speed_and_heading_schedules():
    ad = SpeedSchedule(load_scenario("accel-decel"))
    assert ad(5.0) == (180.0, 0.0)
    assert ad(15.0 + 20.0)[0] == pytest.approx(190.0)
    assert ad(15.0 + 40.0 + 5.0)[0] == pytest.approx(200.0)
    hd = HeadingSchedule(load_scenario("taxi"))
    assert hd(10.0)[0] == pytest.approx(0.0)
    assert hd(40.0)[0] == pytest.approx(math.radians(90.0))
    assert hd(25.0)[1] == pytest.approx(math.radians(10.0))


@pytest.mark.parametrize("key, value, field", [
    ("wobble", "1", "sensors.engine_vibration.wobble: unknown key"),
    ("broadband_accel_rms_mps2", "-0.1", "sensors.engine_vibration.broadband_accel_rms_mps2"),
    ("broadband_gyro_rms_dps", "2", "sensors.engine_vibration.broadband_gyro_rms_dps"),
    ("modes", "[{freq_hz = 40.0}]", "sensors.engine_vibration.modes.0.freq_hz"),
    ("modes", "[{freq_hz = 12.0, accel_amplitude_mps2 = -1}]",
     "sensors.engine_vibration.modes.0.accel_amplitude_mps2"),
    ("modes", "[{freq_hz = 12.0, rpm = 700}]", "sensors.engine_vibration.modes.0.rpm"),
])
def test_engine_vibration_errors_name_the_field(tmp_path, key, value, field):
    """Engine vibration is off by default; the c172p built-ins carry the idle modes."""
    assert ScenarioSpec(**BASE).sensors.engine_vibration.modes == ()
    idle = load_scenario("parked").sensors.engine_vibration
    assert [m.freq_hz for m in idle.modes] == [12.83, 25.67]
    path = tmp_path / "s.toml"
    path.write_text('name = "t"\naircraft = "c172p"\nmanoeuvre = "parked"\nlat_deg = 45.0\n'
                    f'duration_s = 10.0\n[sensors.engine_vibration]\n{key} = {value}\n')
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert field in str(info.value)
