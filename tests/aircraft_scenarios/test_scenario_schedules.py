"""Bank, speed and heading schedules of the manoeuvres."""

import math

import pytest

from aircraft_scenarios import load_scenario
from aircraft_scenarios.schedules import BankSchedule, HeadingSchedule, SpeedSchedule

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
