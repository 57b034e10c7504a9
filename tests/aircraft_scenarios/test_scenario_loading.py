"""Loading scenarios: built-ins, TOML files, --set overrides; errors are one line naming
the field."""

import pytest

from aircraft_scenarios import (MANOEUVRES, ScenarioError, apply_overrides, list_builtin,
                                load_scenario)

BUILTIN = ["parked", "parked-gusty", "taxi", "level", "s-turn", "wing-rock", "accel-decel",
           "fighter-wing-rock", "fighter-s-turn", "wing-rock-s-turn"]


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
