"""What to fly: scenario specifications (TOML) and the manoeuvre controllers.

Public API: :class:`ScenarioSpec`, :func:`load_scenario`, :func:`apply_overrides`,
:func:`list_builtin`, :class:`ScenarioError`.
"""

from aircraft_scenarios.spec import (MANOEUVRES, ScenarioError, ScenarioSpec, apply_overrides,
    list_builtin, load_scenario)
from aircraft_scenarios.envelope import bundled_aircraft

__all__ = ["MANOEUVRES", "ScenarioError", "ScenarioSpec", "apply_overrides", "list_builtin",
           "load_scenario", "bundled_aircraft"]
