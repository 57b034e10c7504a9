"""What every run kind shares: the output type, the parameter base, TOML literals."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pydantic import BaseModel, ConfigDict


@dataclass
class RunOutput:
    """What a run returns.

    Attributes
    ----------
    metrics : dict of str -> float, int, bool or str
        Flat scalar results; they become columns of the campaign index.
    info : dict
        Nested, JSON-serialisable details (stored in ``result.json`` only).
    tables : dict of str -> pandas.DataFrame
        Time series and tables, stored as ``<name>.parquet``.
    """

    metrics: dict
    info: dict = field(default_factory=dict)
    tables: dict = field(default_factory=dict)


class KindParams(BaseModel):
    """Base of the run kinds' parameter models: a misspelt field is an error naming it."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def toml_literal(value):
    """A TOML literal of a number, bool, string, list, table or pydantic model.

    Scenario overrides (``aircraft_scenarios.apply_overrides``) take their values as TOML;
    a model is written as the table of its fields.
    """
    if isinstance(value, BaseModel):
        return toml_literal(value.model_dump(mode="json"))
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_literal(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {toml_literal(v)}" for k, v in value.items()) + "}"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(float(value))
