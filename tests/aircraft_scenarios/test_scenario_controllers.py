"""The pilots: each starts from the controls it should hold before any feedback acts."""

from aircraft_scenarios import load_scenario
from aircraft_scenarios.controllers import Controls, Trim, make_pilot


def test_air_pilot_starts_at_the_trim():
    trim = Trim(aileron=0.01, elevator=-0.2, rudder=0.03, throttle=0.6, theta=0.04)
    pilot = make_pilot(load_scenario("level"), trim)
    assert pilot.c == Controls(aileron=0.01, elevator=-0.2, rudder=0.03, throttle=0.6)


def test_parked_pilot_holds_the_brakes_at_idle():
    c = make_pilot(load_scenario("parked"), Trim()).update(None)
    assert (c.brake_left, c.brake_right, c.throttle) == (1.0, 1.0, 0.0)
