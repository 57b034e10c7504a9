"""IMU sensor error models and grade presets."""

from sinsalign.sensors.imu_model import GRADES, ImuErrors, ImuGrade, corrupt, get_grade
from sinsalign.units import UG

__all__ = ["GRADES", "ImuErrors", "ImuGrade", "UG", "corrupt", "get_grade"]
