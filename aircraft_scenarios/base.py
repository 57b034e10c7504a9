"""What every scenario model shares: strict frozen pydantic models, per-axis vectors and
IMU grade names."""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict

__all__ = ["GradeName", "Model", "Vec3"]


def _broadcast3(value: Any) -> Any:
    """A scalar given for a per-axis vector applies to all three axes."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return (value, value, value)
    return value


#: A per-axis vector [x, y, z]; a scalar applies to all three axes.
Vec3 = Annotated[tuple[float, float, float], BeforeValidator(_broadcast3)]


def _known_grade(name: str) -> str:
    # sinsalign.sensors loads scipy.signal: imported when a grade is checked, not at start-up.
    from sinsalign.sensors import get_grade

    get_grade(name)  # raises InputError (a ValueError), listing the grades
    return name


#: The name of an IMU grade: a key of :data:`sinsalign.sensors.GRADES`.
GradeName = Annotated[str, AfterValidator(_known_grade)]


class Model(BaseModel):
    """Base of the scenario models: unknown keys are errors, values are validated and frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)
