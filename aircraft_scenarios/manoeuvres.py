"""The manoeuvre parameters of a scenario (only the one its ``manoeuvre`` names is flown).

Angles in degrees, rates in deg/s, times in s, speeds in m/s; headings clockwise from North
(conventions: docs/conventions.md).
"""

from __future__ import annotations

from pydantic import Field

from aircraft_scenarios.base import Model

__all__ = ["MANOEUVRES", "GROUND_MANOEUVRES", "WingRock", "STurn", "TaxiTurn", "Taxi",
           "AccelDecel"]

#: The manoeuvres a scenario may name.
MANOEUVRES = ("parked", "taxi", "level", "s-turn", "wing-rock", "accel-decel")
#: The manoeuvres flown on the ground.
GROUND_MANOEUVRES = ("parked", "taxi")


class WingRock(Model):
    """Bank schedule roll(t) = amplitude * sin(2 pi frequency t), heading held on average."""

    amplitude_deg: float = Field(20.0, gt=0.0, le=60.0)
    frequency_hz: float = Field(0.2, gt=0.0, le=2.0)


class STurn(Model):
    """Alternating banks +bank, -bank, each held for ``half_period_s`` (transition included)."""

    bank_deg: float = Field(30.0, gt=0.0, le=60.0)
    half_period_s: float = Field(30.0, gt=0.0, le=600.0)
    roll_rate_dps: float = Field(10.0, gt=0.0, le=90.0)


class TaxiTurn(Model):
    """One heading change of the taxi schedule.

    Attributes
    ----------
    at_s : float
        Time the turn starts (logging time), s.
    delta_deg : float
        Heading change, deg, clockwise positive (a right turn), -180..180.
    """

    at_s: float = Field(ge=0.0)
    delta_deg: float = Field(ge=-180.0, le=180.0)


class Taxi(Model):
    """Straight runs and turns on the ground at ``speed_mps``; turns at ``turn_rate_dps``."""

    turns: tuple[TaxiTurn, ...] = (
        TaxiTurn(at_s=20.0, delta_deg=90.0),
        TaxiTurn(at_s=45.0, delta_deg=-90.0),
        TaxiTurn(at_s=70.0, delta_deg=-45.0),
        TaxiTurn(at_s=95.0, delta_deg=45.0),
    )
    turn_rate_dps: float = Field(10.0, gt=0.0, le=30.0)
    accel_mps2: float = Field(0.5, gt=0.0, le=2.0)


class AccelDecel(Model):
    """Level flight: hold, accelerate by ``speed_change_mps``, hold, decelerate back, repeat."""

    speed_change_mps: float = Field(20.0, gt=0.0, le=100.0)
    accel_mps2: float = Field(0.5, gt=0.0, le=5.0)
    hold_s: float = Field(15.0, ge=0.0, le=600.0)
