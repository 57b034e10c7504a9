"""The manoeuvre parameters of a scenario (only the one its ``manoeuvre`` names is flown),
and the phases of a manoeuvre sequence (:class:`Phase`).

Angles in degrees, rates in deg/s, times in s, speeds in m/s; headings clockwise from North
(conventions: docs/conventions.md).
"""

from __future__ import annotations

from pydantic import Field, field_validator

from aircraft_scenarios.base import Model

__all__ = ["MANOEUVRES", "GROUND_MANOEUVRES", "AIRBORNE_MANOEUVRES", "WingRock", "STurn",
           "TaxiTurn", "Taxi", "AccelDecel", "Phase"]

#: The manoeuvres a scenario may name (``sequence``: the phases of its ``[[sequence]]``).
MANOEUVRES = ("parked", "taxi", "level", "s-turn", "wing-rock", "accel-decel", "sequence")
#: The manoeuvres flown on the ground.
GROUND_MANOEUVRES = ("parked", "taxi")
#: The manoeuvres a phase of a sequence may name.
AIRBORNE_MANOEUVRES = ("level", "wing-rock", "s-turn", "accel-decel")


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


class Phase(Model):
    """One phase of a manoeuvre sequence: an airborne manoeuvre flown for ``duration_s``.

    Its own ``wing_rock``, ``s_turn`` or ``accel_decel`` table (the one ``manoeuvre`` names)
    holds its parameters; its schedule runs on the phase's own clock, which starts at 0 when
    the phase starts. How phases join (docs/architecture.md, "Manoeuvre sequences"): a
    wing rock ramps its amplitude in over its first period (the first phase: during the
    settle period, as a single wing rock) and out over its last period (unless it is the
    last phase); an S-turn starts from wings level and, unless it is the last phase, rolls
    back to wings level at ``roll_rate_dps`` by its end; an accel-decel is back at the
    scenario's ``speed_mps`` by its end; level flight holds the heading.

    Attributes
    ----------
    manoeuvre : {'level', 'wing-rock', 's-turn', 'accel-decel'}
    duration_s : float
        Length of the phase, s; at least :meth:`min_duration_s`.
    wing_rock, s_turn, accel_decel : manoeuvre parameters
    """

    manoeuvre: str
    duration_s: float = Field(gt=0.0, le=7200.0)
    wing_rock: WingRock = WingRock()
    s_turn: STurn = STurn()
    accel_decel: AccelDecel = AccelDecel()

    @field_validator("manoeuvre")
    @classmethod
    def _airborne(cls, value: str) -> str:
        airborne = ", ".join(AIRBORNE_MANOEUVRES)
        if value in GROUND_MANOEUVRES:
            raise ValueError(f"{value!r} is a ground manoeuvre; a sequence flies airborne "
                             f"ones ({airborne})")
        if value == "sequence":
            raise ValueError(f"a sequence cannot contain a sequence (phases: {airborne})")
        if value not in AIRBORNE_MANOEUVRES:
            raise ValueError(f"unknown manoeuvre {value!r} (phases: {airborne})")
        return value

    def min_duration_s(self) -> tuple[float, str]:
        """Shortest duration of this phase, s, and why (a phrase for the error message)."""
        if self.manoeuvre == "wing-rock":
            f = self.wing_rock.frequency_hz
            return 4.0 / f, (f"4 periods at {f:g} Hz: one to ramp in, two steady, one to "
                             f"ramp out")
        if self.manoeuvre == "s-turn":
            return 2.0 * self.s_turn.half_period_s, "a turn each way, 2 half periods"
        if self.manoeuvre == "accel-decel":
            ad = self.accel_decel
            return (2.0 * (ad.hold_s + ad.speed_change_mps / ad.accel_mps2),
                    "one cycle: hold, accelerate, hold, decelerate")
        return 0.0, ""

    def text(self) -> str:
        """The phase in words with all its parameters (scenario descriptions, reports)."""
        d = f"for {self.duration_s:g} s"
        if self.manoeuvre == "wing-rock":
            wr = self.wing_rock
            return f"wing rock {wr.amplitude_deg:g} deg at {wr.frequency_hz:g} Hz {d}"
        if self.manoeuvre == "s-turn":
            st = self.s_turn
            return (f"S-turns +-{st.bank_deg:g} deg every {st.half_period_s:g} s "
                    f"(rolling at {st.roll_rate_dps:g} deg/s) {d}")
        if self.manoeuvre == "accel-decel":
            ad = self.accel_decel
            return (f"accel-decel by {ad.speed_change_mps:g} m/s at {ad.accel_mps2:g} m/s^2 "
                    f"(holds {ad.hold_s:g} s) {d}")
        return f"level {d}"
