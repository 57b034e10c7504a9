"""Scenario specification: what to fly, where, and with which sensors.

A scenario is a TOML file (or a built-in name) validated into a :class:`ScenarioSpec`.
Every value is checked on load; an invalid one raises :class:`ScenarioError` whose one-line
message starts with the dotted name of the offending field (``wing_rock.frequency_hz: ...``).

Conventions (see DESIGN.md): SI units unless the name carries a unit suffix; body vectors in
Right-Forward-Up (RFU) axes; headings clockwise from North in degrees.
"""

from __future__ import annotations

import copy
import math
import tomllib
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (BaseModel, BeforeValidator, ConfigDict, Field, ValidationError,
                      model_validator)

from aircraft_scenarios.envelope import ENVELOPES, bundled_aircraft, envelope_for
from sinsalign import vibration as si_vibration
from sinsalign.errors import InputError
from sinsalign.units import ARCSEC, DEG

__all__ = [
    "ScenarioError", "ScenarioSpec", "Wind", "Gusts", "Turbulence", "WingRock", "STurn",
    "TaxiTurn", "Taxi", "AccelDecel", "Flexure", "VibrationMode", "Vibration", "EngineVibration",
    "Sensors",
    "MANOEUVRES", "GROUND_MANOEUVRES", "load_scenario", "apply_overrides", "list_builtin",
    "builtin_path",
]

MANOEUVRES = ("parked", "taxi", "level", "s-turn", "wing-rock", "accel-decel")
GROUND_MANOEUVRES = ("parked", "taxi")
GRADES = ("navigation", "tactical", "mems")



def _broadcast3(value: Any) -> Any:
    """A scalar given for a per-axis vector applies to all three axes."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return (value, value, value)
    return value


Vec3 = Annotated[tuple[float, float, float], BeforeValidator(_broadcast3)]


class ScenarioError(InputError):
    """A scenario could not be loaded or is invalid; the message is one line."""


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)


# --------------------------------------------------------------------------------------------
# environment

class Wind(_Model):
    """Steady wind, constant with height.

    Attributes
    ----------
    speed_mps : float
        Wind speed, m/s, 0..30.
    from_deg : float
        Direction the wind blows FROM, clockwise from North, deg (meteorological), 0..360.
    """

    speed_mps: float = Field(0.0, ge=0.0, le=30.0)
    from_deg: float = Field(0.0, ge=0.0, lt=360.0)


class Gusts(_Model):
    """Random gusts added to the wind (first-order Gauss-Markov per NED axis, set each step).

    Works on the ground (unlike JSBSim's MIL-F-8785C turbulence, which needs airspeed).

    Attributes
    ----------
    enabled : bool
        Gusts on/off. Off by default (parked, taxi and airborne alike).
    sigma_mps : float
        Standard deviation of each horizontal gust component, m/s (vertical: half of it).
    tau_s : float
        Correlation time, s.
    seed : int
        Seed of the gust generator and of JSBSim's turbulence random generator.
    """

    enabled: bool = False
    sigma_mps: float = Field(2.0, gt=0.0, le=15.0)
    tau_s: float = Field(2.0, gt=0.0, le=100.0)
    seed: int = Field(1, ge=0)


class Turbulence(_Model):
    """JSBSim MIL-F-8785C turbulence (``atmosphere/turb-type`` 3), airborne manoeuvres only.

    Attributes
    ----------
    severity : int
        Probability-of-exceedance index 0..7 (0 = off, 3 = moderate, 6 = severe).
    windspeed_at_20ft_mps : float
        Wind speed 20 ft above ground that scales low-altitude turbulence, m/s.
    """

    severity: int = Field(0, ge=0, le=7)
    windspeed_at_20ft_mps: float = Field(7.7, ge=0.0, le=40.0)


# --------------------------------------------------------------------------------------------
# manoeuvre parameters

class WingRock(_Model):
    """Bank schedule roll(t) = amplitude * sin(2 pi frequency t), heading held on average."""

    amplitude_deg: float = Field(20.0, gt=0.0, le=60.0)
    frequency_hz: float = Field(0.2, gt=0.0, le=2.0)


class STurn(_Model):
    """Alternating banks +bank, -bank, each held for ``half_period_s`` (transition included)."""

    bank_deg: float = Field(30.0, gt=0.0, le=60.0)
    half_period_s: float = Field(30.0, gt=0.0, le=600.0)
    roll_rate_dps: float = Field(10.0, gt=0.0, le=90.0)


class TaxiTurn(_Model):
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


class Taxi(_Model):
    """Straight runs and turns on the ground at ``speed_mps``; turns at ``turn_rate_dps``."""

    turns: tuple[TaxiTurn, ...] = (
        TaxiTurn(at_s=20.0, delta_deg=90.0),
        TaxiTurn(at_s=45.0, delta_deg=-90.0),
        TaxiTurn(at_s=70.0, delta_deg=-45.0),
        TaxiTurn(at_s=95.0, delta_deg=45.0),
    )
    turn_rate_dps: float = Field(10.0, gt=0.0, le=30.0)
    accel_mps2: float = Field(0.5, gt=0.0, le=2.0)


class AccelDecel(_Model):
    """Level flight: hold, accelerate by ``speed_change_mps``, hold, decelerate back, repeat."""

    speed_change_mps: float = Field(20.0, gt=0.0, le=100.0)
    accel_mps2: float = Field(0.5, gt=0.0, le=5.0)
    hold_s: float = Field(15.0, ge=0.0, le=600.0)


# --------------------------------------------------------------------------------------------
# sensors (models implemented in testbed; the values live here)

class Flexure(_Model):
    """Wing flexure between master and slave, per master-body axis [x, y, z] (RFU).

    Attributes
    ----------
    bending_rad_per_g : (3,) float
        Quasi-static bending rotation vector per g of load factor above 1 g, master
        body axes (RFU), rad/g. A right-wing station (lever arm x > 0) whose tip
        bends up under load rotates negatively about y (forward): hence the default.
    sigma_arcmin : (3,) float
        Standard deviation of the dynamic flexure angle, arcmin.
    tau_s : (3,) float
        Correlation time of the dynamic flexure (second-order Markov), s.
    """

    bending_rad_per_g: Vec3 = (0.0, -1.0e-3, 0.0)
    sigma_arcmin: Vec3 = (1.0, 2.0, 1.0)
    tau_s: Vec3 = (0.5, 0.5, 0.5)

    @model_validator(mode="after")
    def _check(self) -> "Flexure":
        if any(s < 0 for s in self.sigma_arcmin):
            raise ValueError("sensors.flexure.sigma_arcmin: must be >= 0")
        if any(t <= 0 for t in self.tau_s):
            raise ValueError("sensors.flexure.tau_s: must be > 0")
        return self


class VibrationMode(_Model):
    """One sinusoidal vibration mode (of the wing, :class:`Vibration`, or of the airframe
    driven by the engine, :class:`EngineVibration`).

    Attributes
    ----------
    freq_hz : float
        Frequency, Hz, 5..30.
    accel_amplitude_mps2 : float
        Amplitude of the linear vibration, m/s^2.
    angular_amplitude_arcsec : float
        Amplitude of the angular vibration, arcsec.
    """

    freq_hz: float = Field(ge=5.0, le=30.0)
    accel_amplitude_mps2: float = Field(0.0, ge=0.0, le=50.0)
    angular_amplitude_arcsec: float = Field(0.0, ge=0.0, le=3600.0)


class _VibrationEnvironment(_Model):
    """Fields and SI conversion shared by :class:`Vibration` and :class:`EngineVibration`."""

    def to_si(self) -> si_vibration.Vibration:
        """The same environment as the SI model the truth and the filters use."""
        modes = tuple(si_vibration.VibrationMode(m.freq_hz, m.accel_amplitude_mps2,
                                                 m.angular_amplitude_arcsec * ARCSEC)
                      for m in self.modes)
        return si_vibration.Vibration(modes, self.broadband_accel_rms_mps2,
                                      self.broadband_gyro_rms_dps * DEG)


class Vibration(_VibrationEnvironment):
    """Vibration environment: sinusoidal modes plus broadband noise.

    Attributes
    ----------
    modes : tuple of VibrationMode
        Discrete modes.
    broadband_accel_rms_mps2 : float
        RMS of white broadband linear vibration at the JSBSim rate, m/s^2.
    broadband_gyro_rms_dps : float
        RMS of white broadband angular-rate vibration at the JSBSim rate, deg/s.
    """

    modes: tuple[VibrationMode, ...] = (VibrationMode(freq_hz=12.0, accel_amplitude_mps2=0.2,
                                                      angular_amplitude_arcsec=5.0),)
    broadband_accel_rms_mps2: float = Field(0.05, ge=0.0, le=50.0)
    broadband_gyro_rms_dps: float = Field(0.0, ge=0.0, le=10.0)


class EngineVibration(_VibrationEnvironment):
    """Airframe vibration driven by the running engine(s), at the master IMU.

    A small rigid-body oscillation of the fuselage at the master IMU, angular and linear,
    per master-body axis; the slave, on the wing attached to the fuselage, inherits it
    (plus its own wing :class:`Vibration`). Off (no modes, no broadband) unless the scenario
    sets it: the built-in scenarios carry their engine's values.

    Attributes
    ----------
    modes : tuple of VibrationMode
        Discrete modes, e.g. the propeller's 1P and 2P (blade-pass) frequencies.
    broadband_accel_rms_mps2 : float
        RMS of the broadband linear vibration per axis, m/s^2, 0..5.
    broadband_gyro_rms_dps : float
        RMS of the broadband angular-rate vibration per axis, deg/s, 0..1.
    """

    modes: tuple[VibrationMode, ...] = ()
    broadband_accel_rms_mps2: float = Field(0.0, ge=0.0, le=5.0)
    broadband_gyro_rms_dps: float = Field(0.0, ge=0.0, le=1.0)


class Sensors(_Model):
    """Where the IMUs sit, how they are mounted, and what they are.

    Attributes
    ----------
    master_offset_m : (3,) float
        Master IMU position relative to the CG, body RFU axes, m.
    lever_arm_m : (3,) float
        Master-to-slave lever arm, master-body RFU axes, m (default 5 m out on the right wing).
    mu_arcmin : (3,) float
        Constant mounting misalignment of slave vs master, [x, y, z], arcmin.
    flexure : Flexure
    vibration : Vibration
        Wing vibration of the slave relative to the master.
    engine_vibration : EngineVibration
        Airframe (engine) vibration at the master, inherited by the slave.
    master_grade, slave_grade : {'navigation', 'tactical', 'mems'}
    imu_errors : bool
        Apply IMU error models (bias, noise, scale factor ...); False gives ideal IMUs.
    seed : int
        Seed of the sensor synthesis.
    """

    master_offset_m: Vec3 = (0.0, 0.0, 0.0)
    lever_arm_m: Vec3 = (5.0, 0.0, 0.0)
    mu_arcmin: Vec3 = (10.0, 20.0, 30.0)
    flexure: Flexure = Flexure()
    vibration: Vibration = Vibration()
    engine_vibration: EngineVibration = EngineVibration()
    master_grade: Literal["navigation", "tactical", "mems"] = "navigation"
    slave_grade: Literal["navigation", "tactical", "mems"] = "tactical"
    imu_errors: bool = True
    seed: int = Field(0, ge=0)


# --------------------------------------------------------------------------------------------
# the scenario

class ScenarioSpec(_Model):
    """A complete flight scenario.

    Attributes
    ----------
    name : str
        Scenario name.
    description : str
    aircraft : str
        JSBSim model bundled with the jsbsim package (``737``, ``c172p``, ...).
    manoeuvre : {'parked', 'taxi', 'level', 's-turn', 'wing-rock', 'accel-decel'}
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
    sensors : Sensors
    """

    name: str = Field(min_length=1, max_length=100)
    description: str = ""
    aircraft: str
    manoeuvre: Literal["parked", "taxi", "level", "s-turn", "wing-rock", "accel-decel"]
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
    sensors: Sensors = Sensors()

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
        if not env.v_taxi_min_mps <= self.speed_mps <= env.v_taxi_max_mps:
            raise ValueError(f"speed_mps: taxi speed {self.speed_mps:g} m/s is outside "
                             f"{env.v_taxi_min_mps:g}..{env.v_taxi_max_mps:g} m/s for "
                             f"{self.aircraft}")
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
        if not env.v_air_min_mps <= self.speed_mps <= env.v_air_max_mps:
            raise ValueError(f"speed_mps: {self.speed_mps:g} m/s is outside "
                             f"{env.v_air_min_mps:g}..{env.v_air_max_mps:g} m/s for "
                             f"{self.aircraft}")
        if not env.alt_air_min_m <= self.alt_m <= env.alt_air_max_m:
            raise ValueError(f"alt_m: {self.alt_m:g} m is outside {env.alt_air_min_m:g}.."
                             f"{env.alt_air_max_m:g} m for airborne {self.aircraft}")
        if self.manoeuvre == "wing-rock":
            wr = self.wing_rock
            if wr.amplitude_deg > env.max_bank_deg:
                raise ValueError(f"wing_rock.amplitude_deg: {wr.amplitude_deg:g} deg exceeds "
                                 f"the {env.max_bank_deg:g} deg bank limit of {self.aircraft}")
            rate = 2.0 * math.pi * wr.frequency_hz * wr.amplitude_deg
            if rate > env.max_roll_rate_dps:
                fmax = env.max_roll_rate_dps / (2.0 * math.pi * wr.amplitude_deg)
                raise ValueError(f"wing_rock.frequency_hz: {wr.frequency_hz:g} Hz at "
                                 f"{wr.amplitude_deg:g} deg needs a {rate:.1f} deg/s roll rate, "
                                 f"more than {env.max_roll_rate_dps:g} deg/s for "
                                 f"{self.aircraft} (max {fmax:.3f} Hz at this amplitude)")
            if wr.frequency_hz > env.roll_bandwidth_hz:
                raise ValueError(f"wing_rock.frequency_hz: {wr.frequency_hz:g} Hz is above the "
                                 f"{env.roll_bandwidth_hz:g} Hz roll bandwidth of "
                                 f"{self.aircraft}")
        elif self.manoeuvre == "s-turn":
            st = self.s_turn
            if st.bank_deg > env.max_bank_deg:
                raise ValueError(f"s_turn.bank_deg: {st.bank_deg:g} deg exceeds the "
                                 f"{env.max_bank_deg:g} deg bank limit of {self.aircraft}")
            if st.roll_rate_dps > env.max_roll_rate_dps:
                raise ValueError(f"s_turn.roll_rate_dps: {st.roll_rate_dps:g} deg/s exceeds "
                                 f"{env.max_roll_rate_dps:g} deg/s for {self.aircraft}")
            t_roll = 2.0 * st.bank_deg / st.roll_rate_dps
            if st.half_period_s < t_roll + 5.0:
                raise ValueError(f"s_turn.half_period_s: {st.half_period_s:g} s leaves less "
                                 f"than 5 s at bank after the {t_roll:.1f} s roll reversal")
        elif self.manoeuvre == "accel-decel":
            ad = self.accel_decel
            if ad.accel_mps2 > env.max_accel_mps2:
                raise ValueError(f"accel_decel.accel_mps2: {ad.accel_mps2:g} m/s^2 exceeds "
                                 f"{env.max_accel_mps2:g} m/s^2 for {self.aircraft}")
            v_hi = self.speed_mps + ad.speed_change_mps
            if v_hi > env.v_air_max_mps:
                raise ValueError(f"accel_decel.speed_change_mps: {self.speed_mps:g} + "
                                 f"{ad.speed_change_mps:g} m/s exceeds {env.v_air_max_mps:g} "
                                 f"m/s for {self.aircraft}")


# --------------------------------------------------------------------------------------------
# loading

def _format_validation_error(err: ValidationError) -> str:
    parts = []
    for e in err.errors():
        loc = ".".join(str(p) for p in e["loc"])
        msg = e["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        elif e["type"] == "missing":
            if e["loc"] and isinstance(e["loc"][-1], int):
                msg = "expected 3 values [x, y, z]"
                loc = ".".join(str(p) for p in e["loc"][:-1])
            else:
                msg = "missing required key"
        if loc and (msg.startswith(loc + ".") or msg.startswith(loc + ":")):
            loc = ""  # the message already names the field
        parts.append(f"{loc}: {msg}" if loc else msg)
    return "; ".join(parts)


def _validate(data: dict, source: str) -> ScenarioSpec:
    try:
        return ScenarioSpec.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(f"scenario {source}: {_format_validation_error(err)}") from None


def builtin_path(name: str) -> Path | None:
    """Path of the built-in scenario file ``name`` (without ``.toml``), or None."""
    res = resources.files("aircraft_scenarios").joinpath("builtin", f"{name}.toml")
    return Path(str(res)) if res.is_file() else None


def list_builtin() -> list[dict[str, str]]:
    """Built-in scenarios.

    Returns
    -------
    list of dict
        One dict per scenario, sorted by name, with keys ``name``, ``aircraft``,
        ``manoeuvre``, ``description``.
    """
    out = []
    folder = resources.files("aircraft_scenarios").joinpath("builtin")
    for entry in sorted(folder.iterdir(), key=lambda p: p.name):
        if not entry.name.endswith(".toml"):
            continue
        spec = load_scenario(Path(str(entry)))
        out.append({"name": entry.name[:-5], "aircraft": spec.aircraft,
                    "manoeuvre": spec.manoeuvre, "description": spec.description})
    return out


def load_scenario(source: str | Path) -> ScenarioSpec:
    """Load a scenario from a TOML file or a built-in name.

    Parameters
    ----------
    source : str or Path
        A path to a ``.toml`` file, or the name of a built-in scenario (see
        :func:`list_builtin`).

    Returns
    -------
    ScenarioSpec

    Raises
    ------
    ScenarioError
        Unknown name, unreadable file, malformed TOML, or an invalid value (the message names
        the field).
    """
    path = Path(source)
    if not path.is_file():
        found = builtin_path(str(source)) if isinstance(source, str) else None
        if found is None:
            names = ", ".join(p["name"] for p in _builtin_names())
            raise ScenarioError(f"scenario: {str(source)!r} is neither a file nor a built-in "
                                f"scenario ({names})")
        path = found
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ScenarioError(f"scenario {path}: cannot read: {err.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"scenario {path}: malformed TOML: {err}") from None
    return _validate(data, str(path))


def _builtin_names() -> list[dict[str, str]]:
    folder = resources.files("aircraft_scenarios").joinpath("builtin")
    return [{"name": p.name[:-5]} for p in sorted(folder.iterdir(), key=lambda p: p.name)
            if p.name.endswith(".toml")]


def _parse_value(text: str) -> Any:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text  # a bare word: treat as a string (validation decides)


def apply_overrides(spec: ScenarioSpec, overrides: list[str] | tuple[str, ...]) -> ScenarioSpec:
    """Return a copy of ``spec`` with ``key=value`` overrides applied (the CLI's ``--set``).

    Parameters
    ----------
    spec : ScenarioSpec
    overrides : sequence of str
        ``"dotted.key=value"``; the value is a TOML literal (``3``, ``0.2``, ``true``,
        ``"text"``, ``[5.0, 0.0, 0.0]``); a bare word is taken as a string. List items are
        addressed by index (``taxi.turns.0.delta_deg=45``).

    Returns
    -------
    ScenarioSpec
        The re-validated scenario.

    Raises
    ------
    ScenarioError
        Malformed override, unknown key (named), or an invalid resulting value.
    """
    data = copy.deepcopy(spec.model_dump(mode="python"))
    data = _to_plain(data)
    for item in overrides:
        if "=" not in item:
            raise ScenarioError(f"--set {item!r}: expected key=value")
        key, _, raw = item.partition("=")
        key = key.strip()
        parts = key.split(".")
        if not key or any(not p for p in parts):
            raise ScenarioError(f"--set {item!r}: empty key")
        node: Any = data
        for depth, part in enumerate(parts):
            last = depth == len(parts) - 1
            where = ".".join(parts[:depth + 1])
            if isinstance(node, dict):
                if part not in node:
                    raise ScenarioError(f"{where}: unknown key (valid here: "
                                        f"{', '.join(sorted(node))})")
                if last:
                    value = _parse_value(raw.strip())
                    if isinstance(node[part], str) and not isinstance(value, str):
                        value = raw.strip()
                    node[part] = value
                else:
                    node = node[part]
            elif isinstance(node, list):
                if not part.isdigit() or int(part) >= len(node):
                    raise ScenarioError(f"{where}: unknown key (list index out of range)")
                if last:
                    node[int(part)] = _parse_value(raw.strip())
                else:
                    node = node[int(part)]
            else:
                raise ScenarioError(f"{where}: unknown key")
    return _validate(data, f"{spec.name!r} with overrides")


def _to_plain(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _to_plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_to_plain(v) for v in obj]
    return obj
