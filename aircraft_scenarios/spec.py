"""The scenario: what to fly, where, and with which sensors.

A scenario is a TOML file (or a built-in name, see :mod:`aircraft_scenarios.loading`)
validated into a :class:`ScenarioSpec`. Every value is checked on load, including whether the
aircraft's tuned controllers can fly it (:mod:`aircraft_scenarios.envelope`); an invalid one
raises :class:`ScenarioError` whose one-line message starts with the dotted name of the
offending field (``wing_rock.frequency_hz: ...``).

``manoeuvre = "sequence"`` flies the airborne manoeuvres of its ``[[sequence]]`` phases
(:class:`~aircraft_scenarios.manoeuvres.Phase`) one after the other; each phase is checked
against the envelope as a single manoeuvre would be (its fields named ``sequence.<i>.``).
The phases must last at least ``duration_s`` in all: the record flies the first
``duration_s`` of the sequence, so a shorter ``duration_s`` (``--set duration_s=60``, a
campaign's record length) flies its beginning.

SI units unless the name carries a unit suffix; body vectors in Right-Forward-Up (RFU) axes;
headings clockwise from North in degrees (conventions: docs/conventions.md).
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, model_validator

from aircraft_scenarios.base import Model
from aircraft_scenarios.envelope import ENVELOPES, bundled_aircraft, envelope_for
from aircraft_scenarios.environment import Gusts, Turbulence, Wind
from aircraft_scenarios.manoeuvres import (GROUND_MANOEUVRES, MANOEUVRES, AccelDecel, Phase,
                                           STurn, Taxi, WingRock)
from aircraft_scenarios.sensors import MasterBus, Sensors
from sinsalign.errors import InputError

__all__ = ["ScenarioError", "ScenarioSpec"]


class ScenarioError(InputError):
    """A scenario could not be loaded or is invalid; the message is one line naming the field."""


def _at_most(field: str, value: float, limit: float, unit: str, limit_text: str) -> None:
    """Raise ``field: value unit exceeds limit_text`` when ``value > limit``."""
    if value > limit:
        raise ValueError(f"{field}: {value:g} {unit} exceeds {limit_text}")


def _inside(field: str, what: str, value: float, lo: float, hi: float, unit: str,
            where: str) -> None:
    """Raise ``field: what value unit is outside lo..hi unit for where`` outside [lo, hi]."""
    if not lo <= value <= hi:
        raise ValueError(f"{field}: {what}{value:g} {unit} is outside {lo:g}..{hi:g} {unit} "
                         f"for {where}")


class ScenarioSpec(Model):
    """A complete flight scenario.

    Attributes
    ----------
    name : str
        Scenario name.
    description : str
    aircraft : str
        JSBSim model bundled with the jsbsim package (``737``, ``c172p``, ...).
    manoeuvre : {'parked', 'taxi', 'level', 's-turn', 'wing-rock', 'accel-decel', 'sequence'}
    lat_deg, lon_deg : float
        Geodetic latitude and longitude of the start, deg.
    alt_m : float
        Airborne: initial height of the CG above the WGS-84 ellipsoid, m (held by the
        altitude controller). Ground manoeuvres: terrain elevation above the WGS-84 ellipsoid,
        m (the CG then sits the gear height above it).
    heading_deg : float
        Initial true heading, clockwise from North, deg.
    speed_mps : float
        Airborne: true airspeed, m/s. Taxi: ground speed, m/s. Parked: must be 0.
    duration_s : float
        Length of the logged record, s (> 0).
    rate_hz : float
        JSBSim integration and logging rate, Hz (>= 100).
    settle_s : float or None
        Time flown after trim and before logging starts (lets engine spool-down and gear
        transients die out; taxi accelerates from rest during it); None picks 30 s parked,
        10 s + speed_mps / taxi.accel_mps2 for taxi and 5 s in the air.
    wind, gusts, turbulence : environment
    wing_rock, s_turn, taxi, accel_decel : manoeuvre parameters (only the one named by
        ``manoeuvre`` is used)
    sequence : tuple of Phase
        The phases of ``manoeuvre = "sequence"`` (empty otherwise), lasting at least
        ``duration_s`` in all.
    sensors : Sensors
    master : MasterBus
        The master navigation's data bus (rate and latency), if any.
    """

    name: str = Field(min_length=1, max_length=100)
    description: str = ""
    aircraft: str
    manoeuvre: Literal[MANOEUVRES]
    lat_deg: float = Field(ge=-89.0, le=89.0)
    lon_deg: float = Field(0.0, ge=-180.0, le=180.0)
    alt_m: float = Field(0.0, ge=-400.0, le=15000.0)
    heading_deg: float = Field(0.0, ge=0.0, lt=360.0)
    speed_mps: float = Field(0.0, ge=0.0, le=400.0)
    duration_s: float = Field(gt=0.0, le=7200.0)
    rate_hz: float = Field(200.0, ge=100.0, le=2000.0)
    settle_s: float | None = Field(None, ge=0.0, le=600.0)
    wind: Wind = Wind()
    gusts: Gusts = Gusts()
    turbulence: Turbulence = Turbulence()
    wing_rock: WingRock = WingRock()
    s_turn: STurn = STurn()
    taxi: Taxi = Taxi()
    accel_decel: AccelDecel = AccelDecel()
    sequence: tuple[Phase, ...] = ()
    sensors: Sensors = Sensors()
    master: MasterBus = MasterBus()

    @model_validator(mode="after")
    def _bus_rate_divides(self) -> "ScenarioSpec":
        bus = self.master.bus_rate_hz
        if bus is not None:
            k = self.rate_hz / bus
            if k < 1.0 - 1e-9 or abs(k - round(k)) > 1e-9 * k:
                raise ValueError(f"master.bus_rate_hz: {bus:g} Hz does not divide the "
                                 f"{self.rate_hz:g} Hz logging rate (rate_hz) by a whole number")
        return self

    @property
    def phases(self) -> tuple[Phase, ...]:
        """The airborne phases flown: the sequence's, or the single airborne manoeuvre as one
        phase of ``duration_s``; empty on the ground."""
        if self.manoeuvre == "sequence":
            return self.sequence
        if self.on_ground:
            return ()
        return (Phase(manoeuvre=self.manoeuvre, duration_s=self.duration_s,
                      wing_rock=self.wing_rock, s_turn=self.s_turn,
                      accel_decel=self.accel_decel),)

    @property
    def on_ground(self) -> bool:
        """True for the ground manoeuvres (parked, taxi)."""
        return self.manoeuvre in GROUND_MANOEUVRES

    @property
    def settle_time_s(self) -> float:
        """Resolved settle time, s."""
        if self.settle_s is not None:
            return float(self.settle_s)
        if self.manoeuvre == "taxi":
            return 10.0 + self.speed_mps / self.taxi.accel_mps2
        return 30.0 if self.on_ground else 5.0

    @property
    def dt_s(self) -> float:
        """JSBSim step, s."""
        return 1.0 / self.rate_hz

    @model_validator(mode="after")
    def _feasible(self) -> "ScenarioSpec":
        self._check_sequence()
        known = bundled_aircraft()
        if self.aircraft not in known:
            raise ValueError(f"aircraft: {self.aircraft!r} is not an aircraft bundled with "
                             f"jsbsim (e.g. {', '.join(known[:8])}, ...)")
        env = envelope_for(self.aircraft)
        kind = "ground" if self.on_ground else "airborne"
        if env is None or not (env.ground if self.on_ground else env.airborne):
            tuned = sorted(n for n, e in ENVELOPES.items()
                           if (e.ground if self.on_ground else e.airborne))
            raise ValueError(f"aircraft: no {kind} controllers are tuned for {self.aircraft!r} "
                             f"(manoeuvre {self.manoeuvre!r} can be flown by: "
                             f"{', '.join(tuned)})")
        if self.on_ground:
            self._check_ground(env)
        else:
            self._check_air(env)
        return self

    def _check_ground(self, env) -> None:
        if self.manoeuvre == "parked":
            if self.speed_mps != 0.0:
                raise ValueError("speed_mps: must be 0 for manoeuvre 'parked'")
            return
        _inside("speed_mps", "taxi speed ", self.speed_mps, env.v_taxi_min_mps,
                env.v_taxi_max_mps, "m/s", self.aircraft)
        lat_acc = self.speed_mps * math.radians(self.taxi.turn_rate_dps)
        if lat_acc > env.max_taxi_lat_accel_mps2:
            raise ValueError(f"taxi.turn_rate_dps: {self.taxi.turn_rate_dps:g} deg/s at "
                             f"{self.speed_mps:g} m/s needs {lat_acc:.2f} m/s^2 lateral "
                             f"acceleration, more than {env.max_taxi_lat_accel_mps2:g} m/s^2")
        ends = []
        for i, turn in enumerate(self.taxi.turns):
            start = turn.at_s
            if ends and start < ends[-1]:
                raise ValueError(f"taxi.turns.{i}.at_s: turn starts at {start:g} s, before "
                                 f"the previous turn ends at {ends[-1]:g} s")
            ends.append(start + abs(turn.delta_deg) / self.taxi.turn_rate_dps)

    def _check_air(self, env) -> None:
        ac = self.aircraft
        _inside("speed_mps", "", self.speed_mps, env.v_air_min_mps, env.v_air_max_mps, "m/s",
                ac)
        _inside("alt_m", "", self.alt_m, env.alt_air_min_m, env.alt_air_max_m, "m",
                f"airborne {ac}")
        if self.manoeuvre != "sequence":
            _check_manoeuvre(env, self.aircraft, self.speed_mps, self, "")
            return
        for i, phase in enumerate(self.sequence):
            _check_manoeuvre(env, ac, self.speed_mps, phase, f"sequence.{i}.")
            shortest, why = phase.min_duration_s()
            if phase.duration_s < shortest:
                raise ValueError(f"sequence.{i}.duration_s: {phase.duration_s:g} s is shorter "
                                 f"than the {shortest:g} s a {phase.manoeuvre} phase needs "
                                 f"({why})")

    def _check_sequence(self) -> None:
        if self.manoeuvre != "sequence":
            if self.sequence:
                raise ValueError(f"sequence: phases are flown only with manoeuvre = "
                                 f"'sequence' (manoeuvre is {self.manoeuvre!r})")
            return
        if not self.sequence:
            raise ValueError("sequence: manoeuvre 'sequence' needs at least one "
                             "[[sequence]] phase")
        total = sum(p.duration_s for p in self.sequence)
        if total < self.duration_s - 1e-6:
            raise ValueError(f"sequence: the phases last {total:g} s in all, less than "
                             f"duration_s = {self.duration_s:g} s")


def _check_manoeuvre(env, ac: str, speed_mps: float, m, prefix: str) -> None:
    """Envelope checks of one airborne manoeuvre ``m.manoeuvre`` with the parameter tables of
    ``m`` (a scenario or a phase); field names get ``prefix`` (``sequence.<i>.``)."""
    bank_limit = f"the {env.max_bank_deg:g} deg bank limit of {ac}"
    if m.manoeuvre == "wing-rock":
        wr = m.wing_rock
        _at_most(f"{prefix}wing_rock.amplitude_deg", wr.amplitude_deg, env.max_bank_deg,
                 "deg", bank_limit)
        rate = 2.0 * math.pi * wr.frequency_hz * wr.amplitude_deg
        if rate > env.max_roll_rate_dps:
            fmax = env.max_roll_rate_dps / (2.0 * math.pi * wr.amplitude_deg)
            raise ValueError(f"{prefix}wing_rock.frequency_hz: {wr.frequency_hz:g} Hz at "
                             f"{wr.amplitude_deg:g} deg needs a {rate:.1f} deg/s roll rate, "
                             f"more than {env.max_roll_rate_dps:g} deg/s for "
                             f"{ac} (max {fmax:.3f} Hz at this amplitude)")
        if wr.frequency_hz > env.roll_bandwidth_hz:
            raise ValueError(f"{prefix}wing_rock.frequency_hz: {wr.frequency_hz:g} Hz is above "
                             f"the {env.roll_bandwidth_hz:g} Hz roll bandwidth of {ac}")
    elif m.manoeuvre == "s-turn":
        st = m.s_turn
        _at_most(f"{prefix}s_turn.bank_deg", st.bank_deg, env.max_bank_deg, "deg", bank_limit)
        _at_most(f"{prefix}s_turn.roll_rate_dps", st.roll_rate_dps, env.max_roll_rate_dps,
                 "deg/s", f"{env.max_roll_rate_dps:g} deg/s for {ac}")
        t_roll = 2.0 * st.bank_deg / st.roll_rate_dps
        if st.half_period_s < t_roll + 5.0:
            raise ValueError(f"{prefix}s_turn.half_period_s: {st.half_period_s:g} s leaves "
                             f"less than 5 s at bank after the {t_roll:.1f} s roll reversal")
    elif m.manoeuvre == "accel-decel":
        ad = m.accel_decel
        _at_most(f"{prefix}accel_decel.accel_mps2", ad.accel_mps2, env.max_accel_mps2, "m/s^2",
                 f"{env.max_accel_mps2:g} m/s^2 for {ac}")
        v_hi = speed_mps + ad.speed_change_mps
        if v_hi > env.v_air_max_mps:
            raise ValueError(f"{prefix}accel_decel.speed_change_mps: {speed_mps:g} + "
                             f"{ad.speed_change_mps:g} m/s exceeds {env.v_air_max_mps:g} "
                             f"m/s for {ac}")
