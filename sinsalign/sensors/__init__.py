"""IMU sensor models: grades (the one table of sensor classes) and instrument errors.

Public names
------------
ImuGrade, GRADES, get_grade
    Sensor classes (:mod:`sinsalign.sensors.grades`).
ImuErrors, corrupt
    One instrument's errors and their application (:mod:`sinsalign.sensors.instrument`).
"""

from sinsalign.sensors.grades import GRADES, ImuGrade, get_grade
from sinsalign.sensors.instrument import ImuErrors, corrupt

__all__ = ["GRADES", "ImuErrors", "ImuGrade", "corrupt", "get_grade"]
