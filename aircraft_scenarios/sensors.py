"""The scenario's sensors: where the IMUs sit, their grades, the flexure and the vibration.

The truth and IMU models live in ``testbed``; the values live here. Body vectors in
Right-Forward-Up (RFU) master-body axes (conventions: docs/conventions.md).
"""

from __future__ import annotations

from pydantic import Field, model_validator

from aircraft_scenarios.base import GradeName, Model, Vec3
from sinsalign import vibration as si_vibration
from sinsalign.units import ARCSEC, DEG

__all__ = ["Flexure", "VibrationMode", "Vibration", "EngineVibration", "Sensors", "MasterBus"]


class Flexure(Model):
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


class VibrationMode(Model):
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


class _VibrationEnvironment(Model):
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


class Sensors(Model):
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
    master_grade, slave_grade : str
        IMU grades, keys of :data:`sinsalign.sensors.GRADES` ('navigation', 'tactical',
        'mems').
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
    master_grade: GradeName = "navigation"
    slave_grade: GradeName = "tactical"
    imu_errors: bool = True
    seed: int = Field(0, ge=0)


class MasterBus(Model):
    """The master INS's navigation as the aircraft's data bus delivers it (``[master]``).

    Attributes
    ----------
    bus_rate_hz : float or None
        Rate the master navigation is sent at, Hz (1 to 1000, and the logging rate
        ``rate_hz`` must be a whole multiple of it: the bus sends every k-th solution).
        None: no bus; the run directory holds only the master INS at the logging rate.
    latency_s : float
        Transport delay, s (0 to 1): each bus sample is stamped with its receive time,
        ``latency_s`` after the time it is valid at.
    """

    bus_rate_hz: float | None = Field(None, ge=1.0, le=1000.0)
    latency_s: float = Field(0.0, ge=0.0, le=1.0)
