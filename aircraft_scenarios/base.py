"""What every scenario model shares: strict frozen pydantic models and per-axis vectors."""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict

__all__ = ["Model", "Vec3"]


def _broadcast3(value: Any) -> Any:
    """A scalar given for a per-axis vector applies to all three axes."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return (value, value, value)
    return value


#: A per-axis vector [x, y, z]; a scalar applies to all three axes.
Vec3 = Annotated[tuple[float, float, float], BeforeValidator(_broadcast3)]


class Model(BaseModel):
    """Base of the scenario models: unknown keys are errors, values are validated and frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)
