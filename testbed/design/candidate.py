"""One design candidate: a flyable manoeuvre and the filter settings that align on it.

A candidate is a manoeuvre *pattern* with its parameters -- a wing rock, S-turns, or a wing rock
then S-turns -- on a *platform* (the 737's wing or the A-4's pylon, with the sensors the
campaigns use there), plus the transfer filter's matching scheme, period and flexure handling.
:func:`candidate_scenario` turns it into the :class:`~aircraft_scenarios.ScenarioSpec` that is
flown; :func:`scenario_toml` writes that scenario as a file ``fly`` and ``transfer`` take.

Angles in deg, rates in deg/s, frequencies in Hz, times in s (conventions: docs/conventions.md).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

__all__ = ["PLATFORMS", "REFERENCE", "PATTERNS", "Candidate", "candidate_scenario", "scenario_toml"]

#: Platform -> (built-in scenario whose aircraft, flight condition and sensors are kept,
#: flexure preset or None for the scenario's own, vibration preset or None, lever arm or None).
PLATFORMS = {
    "737": ("level", "light", "nominal", (5.0, 0.0, 0.0)),
    "A4": ("fighter-wing-rock", None, None, None),
}
#: Platform -> its built-in wing rock, the reference a design is measured against.
REFERENCE = {"737": "wing-rock", "A4": "fighter-wing-rock"}
#: The manoeuvre patterns a candidate may fly.
PATTERNS = ("wing-rock", "s-turn", "rock-then-s-turn")


class Candidate(BaseModel):
    """A manoeuvre and filter settings to align on it (a misspelt field is an error naming it;
    the ``design`` run kind's parameters extend it).

    Attributes
    ----------
    platform : {'737', 'A4'}
        Aircraft and slave station (:data:`PLATFORMS`).
    pattern : {'wing-rock', 's-turn', 'rock-then-s-turn'}
    duration_s : float
        Record length [s].
    rock_deg, rock_hz : float
        Wing-rock amplitude [deg] and frequency [Hz].
    rock_s : float
        Length of the wing rock before the S-turns [s] (``rock-then-s-turn`` only).
    bank_deg, half_period_s, roll_rate_dps : float
        S-turn bank [deg], time per bank [s], roll rate of the reversals [deg/s].
    scheme : str
        Matching scheme (:data:`sinsalign.transfer.SCHEMES`).
    filter_period_s : float
        Filter period [s].
    flexure_handling : {'none', 'noise', 'states'}
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    platform: Literal["737", "A4"] = "737"
    pattern: Literal["wing-rock", "s-turn", "rock-then-s-turn"] = "wing-rock"
    duration_s: float = Field(120.0, gt=0.0, le=1800.0)
    rock_deg: float = Field(20.0, gt=0.0, le=60.0)
    rock_hz: float = Field(0.2, gt=0.0, le=2.0)
    rock_s: float = Field(40.0, gt=0.0, le=1800.0)
    bank_deg: float = Field(30.0, gt=0.0, le=60.0)
    half_period_s: float = Field(30.0, gt=0.0, le=600.0)
    roll_rate_dps: float = Field(10.0, gt=0.0, le=90.0)
    scheme: str = "velocity+attitude"
    filter_period_s: float = Field(0.1, ge=0.01, le=2.0)
    flexure_handling: Literal["none", "noise", "states"] = "noise"

    @field_validator("scheme")
    @classmethod
    def _known_scheme(cls, value):
        from sinsalign.transfer import parse_scheme

        parse_scheme(value)          # an InputError (a ValueError) names the schemes
        return value

    def text(self):
        """The candidate in words: its manoeuvre and filter settings."""
        rock = f"wing rock {self.rock_deg:.3g} deg at {self.rock_hz:.3g} Hz"
        turn = (f"S-turns +-{self.bank_deg:.3g} deg every {self.half_period_s:.3g} s "
                f"(rolling at {self.roll_rate_dps:.3g} deg/s)")
        manoeuvre = {"wing-rock": rock, "s-turn": turn,
                     "rock-then-s-turn": f"{rock} for {self.rock_s:.3g} s, then {turn}"}
        return (f"{manoeuvre[self.pattern]}; {self.scheme} matching every "
                f"{self.filter_period_s:g} s, flexure {self.flexure_handling}")


def _phases(c):
    """The scenario overrides of the candidate's manoeuvre."""
    rock = {"amplitude_deg": c.rock_deg, "frequency_hz": c.rock_hz}
    turn = {"bank_deg": c.bank_deg, "half_period_s": c.half_period_s,
            "roll_rate_dps": c.roll_rate_dps}
    if c.pattern == "wing-rock":
        return {"manoeuvre": "wing-rock", "wing_rock": rock}
    if c.pattern == "s-turn":
        return {"manoeuvre": "s-turn", "s_turn": turn}
    # The S-turn phase lasts at least the rest of the record and two half periods.
    rest = max(c.duration_s - c.rock_s, 2.0 * c.half_period_s)
    return {"manoeuvre": "sequence", "sequence": [
        {"manoeuvre": "wing-rock", "duration_s": c.rock_s, "wing_rock": rock},
        {"manoeuvre": "s-turn", "duration_s": rest, "s_turn": turn}]}


def candidate_scenario(c, slave_grade="tactical", seed=0, imu_errors=True):
    """The scenario flown for candidate ``c``: its platform's built-in with the candidate's
    manoeuvre and record length and the platform's sensors.

    Raises
    ------
    aircraft_scenarios.ScenarioError
        The manoeuvre is outside the aircraft's envelope (the message names the limit).
    """
    from pydantic import ValidationError

    from aircraft_scenarios import ScenarioError, ScenarioSpec, load_scenario
    from aircraft_scenarios.loading import format_validation_error
    from testbed.campaigns.kinds.transfer import FLEXURE_PRESETS, VIBRATION_PRESETS

    base, flexure, vibration, lever_arm = PLATFORMS[c.platform]
    data = load_scenario(base).model_dump(mode="json")
    data.update(name=f"design-{c.platform}-{c.pattern}", duration_s=c.duration_s,
                description=f"{c.platform} design candidate: {c.text()}", **_phases(c))
    sensors = {"slave_grade": slave_grade, "seed": int(seed), "imu_errors": imu_errors,
               "mu_arcmin": [10.0, 20.0, 30.0], "lever_arm_m": lever_arm,
               "flexure": FLEXURE_PRESETS.get(flexure), "vibration": VIBRATION_PRESETS.get(vibration)}
    data["sensors"].update({k: v.model_dump(mode="json") if hasattr(v, "model_dump") else v
                            for k, v in sensors.items() if v is not None})
    try:
        return ScenarioSpec.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(f"design candidate ({c.text()}): "
                            f"{format_validation_error(err)}") from None


def _drop_none(obj):
    if isinstance(obj, dict):
        return {k: _drop_none(v) for k, v in obj.items() if v is not None}
    if isinstance(obj, list):
        return [_drop_none(v) for v in obj]
    return obj


def scenario_toml(spec):
    """A scenario as TOML text that ``fly`` and ``transfer`` read back to the same spec
    (TOML has no null: unset optional values are left out, which restores their defaults)."""
    import tomli_w

    return tomli_w.dumps(_drop_none(spec.model_dump(mode="json")))
