"""IMU grades: the one table of sensor classes, from which every filter's priors derive.

Public names
------------
ImuGrade
    1-sigma error statistics of a sensor class, with the SI views the filters use.
GRADES
    The presets ``navigation``, ``tactical``, ``mems``.
get_grade
    A preset by name.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from sinsalign.errors import InputError
from sinsalign.sensors.instrument import ImuErrors
from sinsalign.units import ARCSEC, DEG, DPH, UG

#: sqrt(1 h / 1 s): a density per sqrt(h) is this many times the same density per sqrt(s).
_SQRT_H_IN_SQRT_S = 60.0


@dataclass(frozen=True)
class ImuGrade:
    """1-sigma error statistics of an IMU class (per axis).

    Attributes are in the units their names state: ``_dph`` deg/h,
    ``_deg_rth`` deg/sqrt(h), ``_dph_rth`` deg/h/sqrt(h), ``_ug`` micro-g,
    ``_ug_rthz`` micro-g/sqrt(Hz), ``_ug_rts`` micro-g/sqrt(s),
    ``_ppm`` parts per million, ``_arcsec`` arc-seconds, ``_s`` seconds,
    ``_rad`` radians per pulse, ``_mps`` m/s per pulse (0 means no quantiser).
    """

    name: str
    gyro_bias_dph: float
    gyro_bias_instability_dph: float
    gyro_bias_corr_s: float
    arw_deg_rth: float
    rrw_dph_rth: float
    gyro_scale_ppm: float
    gyro_misalign_arcsec: float
    accel_bias_ug: float
    accel_bias_instability_ug: float
    accel_bias_corr_s: float
    vrw_ug_rthz: float
    accel_rw_ug_rts: float
    accel_scale_ppm: float
    accel_misalign_arcsec: float
    gyro_quant_rad: float
    accel_quant_mps: float

    def __post_init__(self):
        for f in fields(self):
            if f.name == "name":
                continue
            value = getattr(self, f.name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f"IMU grade field {f.name} must be finite and >= 0, got {value}")
        for name in ("gyro_bias_corr_s", "accel_bias_corr_s"):
            if getattr(self, name) <= 0:
                raise ValueError(f"IMU grade field {name} must be > 0")

    # SI views used by the filters.
    @property
    def gyro_bias_rad_s(self):
        return self.gyro_bias_dph * DPH

    @property
    def accel_bias_mps2(self):
        return self.accel_bias_ug * UG

    @property
    def arw_rad_rts(self):
        """Angle random walk [rad/sqrt(s)] (white rate noise PSD sqrt)."""
        return self.arw_deg_rth * DEG / _SQRT_H_IN_SQRT_S

    @property
    def vrw_mps_rts(self):
        """Velocity random walk [(m/s)/sqrt(s)] (white specific-force noise PSD sqrt)."""
        return self.vrw_ug_rthz * UG

    @property
    def rrw_rad_s_rts(self):
        """Rate random walk [rad/s/sqrt(s)]."""
        return self.rrw_dph_rth * DPH / _SQRT_H_IN_SQRT_S

    @property
    def accel_rw_mps2_rts(self):
        """Acceleration random walk [m/s^2/sqrt(s)]."""
        return self.accel_rw_ug_rts * UG

    @property
    def gyro_instability_rad_s(self):
        return self.gyro_bias_instability_dph * DPH

    @property
    def accel_instability_mps2(self):
        return self.accel_bias_instability_ug * UG

    @property
    def gyro_instability_rw(self):
        """Density of the random walk that stands for the gyro bias instability in a filter
        [rad/s/sqrt(s)]: ``sigma sqrt(2 / tau)``, the Gauss-Markov growth over times short
        against its correlation time tau."""
        return self.gyro_instability_rad_s * np.sqrt(2.0 / self.gyro_bias_corr_s)

    @property
    def accel_instability_rw(self):
        """As :attr:`gyro_instability_rw`, for the accelerometers [m/s^2/sqrt(s)]."""
        return self.accel_instability_mps2 * np.sqrt(2.0 / self.accel_bias_corr_s)

    def bias_sigmas(self, gyro_input_rad_s=0.0, accel_input_mps2=0.0):
        """1-sigma of the constant biases a filter carries, gyro [rad/s] and accel [m/s^2].

        The turn-on bias and the bias instability, plus the scale-factor and
        non-orthogonality errors as the biases ``(S + M) |input|`` they make under a constant
        input, for filters without scale states (the static filter: the Earth rate and g).
        With zero inputs, bias and instability alone.
        """
        def one(bias, instability, scale_ppm, misalign_arcsec, u):
            return float(np.linalg.norm([bias, instability, scale_ppm * 1e-6 * u,
                                         misalign_arcsec * ARCSEC * u]))
        return (one(self.gyro_bias_rad_s, self.gyro_instability_rad_s, self.gyro_scale_ppm,
                    self.gyro_misalign_arcsec, gyro_input_rad_s),
                one(self.accel_bias_mps2, self.accel_instability_mps2, self.accel_scale_ppm,
                    self.accel_misalign_arcsec, accel_input_mps2))

    def scaled(self, **changes):
        """A copy with some fields changed (e.g. ``scaled(gyro_bias_dph=1.0)``)."""
        return replace(self, **changes)

    def draw(self, rng):
        """One instrument's constant errors, drawn from this grade's statistics."""
        def misalign(sigma_arcsec):
            M = rng.normal(0.0, sigma_arcsec * ARCSEC, (3, 3))
            np.fill_diagonal(M, 0.0)
            return M

        return ImuErrors(
            gyro_bias=rng.normal(0.0, self.gyro_bias_rad_s, 3),
            accel_bias=rng.normal(0.0, self.accel_bias_mps2, 3),
            gyro_scale=rng.normal(0.0, self.gyro_scale_ppm * 1e-6, 3),
            accel_scale=rng.normal(0.0, self.accel_scale_ppm * 1e-6, 3),
            gyro_misalign=misalign(self.gyro_misalign_arcsec),
            accel_misalign=misalign(self.accel_misalign_arcsec),
        )


GRADES = {
    "navigation": ImuGrade(
        name="navigation",
        gyro_bias_dph=0.01, gyro_bias_instability_dph=0.002, gyro_bias_corr_s=600.0,
        arw_deg_rth=0.001, rrw_dph_rth=0.0, gyro_scale_ppm=5.0, gyro_misalign_arcsec=2.0,
        accel_bias_ug=50.0, accel_bias_instability_ug=5.0, accel_bias_corr_s=600.0,
        vrw_ug_rthz=10.0, accel_rw_ug_rts=0.0, accel_scale_ppm=20.0,
        accel_misalign_arcsec=2.0, gyro_quant_rad=1e-7, accel_quant_mps=1e-5,
    ),
    "tactical": ImuGrade(
        name="tactical",
        gyro_bias_dph=10.0, gyro_bias_instability_dph=1.0, gyro_bias_corr_s=300.0,
        arw_deg_rth=0.1, rrw_dph_rth=0.0, gyro_scale_ppm=100.0, gyro_misalign_arcsec=20.0,
        accel_bias_ug=1000.0, accel_bias_instability_ug=50.0, accel_bias_corr_s=300.0,
        vrw_ug_rthz=100.0, accel_rw_ug_rts=0.0, accel_scale_ppm=300.0,
        accel_misalign_arcsec=20.0, gyro_quant_rad=1e-6, accel_quant_mps=1e-4,
    ),
    "mems": ImuGrade(
        name="mems",
        gyro_bias_dph=50.0, gyro_bias_instability_dph=10.0, gyro_bias_corr_s=100.0,
        arw_deg_rth=0.3, rrw_dph_rth=0.0, gyro_scale_ppm=1000.0, gyro_misalign_arcsec=100.0,
        accel_bias_ug=5000.0, accel_bias_instability_ug=200.0, accel_bias_corr_s=100.0,
        vrw_ug_rthz=200.0, accel_rw_ug_rts=0.0, accel_scale_ppm=1000.0,
        accel_misalign_arcsec=100.0, gyro_quant_rad=0.0, accel_quant_mps=0.0,
    ),
}


def get_grade(name):
    """The preset called ``name``, or the grade in the file ``name`` when it ends in ``.toml``.

    Parameters
    ----------
    name : str
        One of the keys of :data:`GRADES`, or the path of a grade file
        (:func:`sinsalign.sensors.grade_file.read_grade`).

    Returns
    -------
    ImuGrade

    Raises
    ------
    InputError
        An unknown name (the message lists the choices) or a bad grade file.
    """
    if str(name).lower().endswith(".toml"):
        from sinsalign.sensors.grade_file import read_grade   # it imports this module

        return read_grade(name)
    try:
        return GRADES[name]
    except (KeyError, TypeError):
        raise InputError(f"unknown IMU grade {name!r}; use one of "
                         f"{', '.join(map(repr, GRADES))} or a grade file FILE.toml") from None
