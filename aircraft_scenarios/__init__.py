"""What to fly: scenario specifications (TOML) and the manoeuvre controllers.

A scenario (:class:`ScenarioSpec`) is built from its environment
(:mod:`~aircraft_scenarios.environment`), its manoeuvre parameters
(:mod:`~aircraft_scenarios.manoeuvres`) and its sensors (:mod:`~aircraft_scenarios.sensors`),
and loaded, listed and overridden by :mod:`~aircraft_scenarios.loading`. Invalid input raises
:class:`ScenarioError` (an :class:`~sinsalign.errors.InputError`) with one line naming the field.
"""

from aircraft_scenarios.envelope import bundled_aircraft
from aircraft_scenarios.environment import Gusts, Turbulence, Wind
from aircraft_scenarios.loading import apply_overrides, builtin_path, list_builtin, load_scenario
from aircraft_scenarios.manoeuvres import (GROUND_MANOEUVRES, MANOEUVRES, AccelDecel, STurn,
                                           Taxi, TaxiTurn, WingRock)
from aircraft_scenarios.sensors import (EngineVibration, Flexure, Sensors, Vibration,
                                        VibrationMode)
from aircraft_scenarios.spec import ScenarioError, ScenarioSpec

__all__ = ["ScenarioError", "ScenarioSpec", "Wind", "Gusts", "Turbulence", "WingRock", "STurn",
           "TaxiTurn", "Taxi", "AccelDecel", "Flexure", "VibrationMode", "Vibration",
           "EngineVibration", "Sensors", "MANOEUVRES", "GROUND_MANOEUVRES", "load_scenario",
           "apply_overrides", "list_builtin", "builtin_path", "bundled_aircraft"]
