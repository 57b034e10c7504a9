"""The pilots: each starts from the controls it should hold before any feedback acts."""

import math

import pytest

from aircraft_scenarios import load_scenario
from aircraft_scenarios.controllers import AIR_GAINS, Controls, Trim, make_pilot
from aircraft_scenarios.envelope import ENVELOPES


def test_air_pilot_starts_at_the_trim():
    trim = Trim(aileron=0.01, elevator=-0.2, rudder=0.03, throttle=0.6, theta=0.04)
    pilot = make_pilot(load_scenario("level"), trim)
    assert pilot.c == Controls(aileron=0.01, elevator=-0.2, rudder=0.03, throttle=0.6)


def test_parked_pilot_holds_the_brakes_at_idle():
    c = make_pilot(load_scenario("parked"), Trim()).update(None)
    assert (c.brake_left, c.brake_right, c.throttle) == (1.0, 1.0, 0.0)


def test_every_airborne_aircraft_has_its_gains():
    airborne = {name for name, env in ENVELOPES.items() if env.airborne}
    assert airborne == set(AIR_GAINS)
    pilot = make_pilot(load_scenario("fighter-wing-rock"), Trim())
    assert pilot.roll_ff == pytest.approx(1.0 / math.radians(AIR_GAINS["A4"].roll_gain_dps))
