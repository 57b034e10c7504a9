"""Scenario sensors: engine vibration (errors name the field) and IMU grade names."""

import pytest

from aircraft_scenarios import ScenarioError, ScenarioSpec, apply_overrides, load_scenario

BASE = dict(name="t", aircraft="737", manoeuvre="level", lat_deg=45.0, alt_m=3000.0,
            speed_mps=200.0, duration_s=10.0)


@pytest.mark.parametrize("key, value, field", [
    ("wobble", "1", "sensors.engine_vibration.wobble: unknown key"),
    ("broadband_accel_rms_mps2", "-0.1", "sensors.engine_vibration.broadband_accel_rms_mps2"),
    ("broadband_gyro_rms_dps", "2", "sensors.engine_vibration.broadband_gyro_rms_dps"),
    ("modes", "[{freq_hz = 40.0}]", "sensors.engine_vibration.modes.0.freq_hz"),
    ("modes", "[{freq_hz = 12.0, accel_amplitude_mps2 = -1}]",
     "sensors.engine_vibration.modes.0.accel_amplitude_mps2"),
    ("modes", "[{freq_hz = 12.0, rpm = 700}]", "sensors.engine_vibration.modes.0.rpm"),
])
def test_engine_vibration_errors_name_the_field(tmp_path, key, value, field):
    """Engine vibration is off by default; the c172p built-ins carry the idle modes."""
    assert ScenarioSpec(**BASE).sensors.engine_vibration.modes == ()
    idle = load_scenario("parked").sensors.engine_vibration
    assert [m.freq_hz for m in idle.modes] == [12.83, 25.67]
    path = tmp_path / "s.toml"
    path.write_text('name = "t"\naircraft = "c172p"\nmanoeuvre = "parked"\nlat_deg = 45.0\n'
                    f'duration_s = 10.0\n[sensors.engine_vibration]\n{key} = {value}\n')
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert field in str(info.value)


def test_grade_names_are_the_sensor_grades():
    """A scenario accepts exactly the grades of sinsalign.sensors.GRADES."""
    from aircraft_scenarios import Sensors
    from sinsalign.sensors import GRADES

    for name in GRADES:
        assert Sensors(slave_grade=name).slave_grade == name
    with pytest.raises(ScenarioError) as info:
        apply_overrides(load_scenario("wing-rock"), ["sensors.slave_grade=consumer"])
    msg = str(info.value)
    assert msg.count("\n") == 0 and "sensors.slave_grade" in msg
    assert all(repr(name) in msg for name in GRADES)


def test_vibration_to_si_units():
    """arcsec and deg/s in the scenario become rad and rad/s in the SI model."""
    from aircraft_scenarios import Vibration, VibrationMode
    from sinsalign.units import ARCSEC, DEG

    si = Vibration(modes=(VibrationMode(freq_hz=12.0, accel_amplitude_mps2=0.2,
                                        angular_amplitude_arcsec=5.0),),
                   broadband_accel_rms_mps2=0.05, broadband_gyro_rms_dps=0.5).to_si()
    mode = si.modes[0]
    assert mode.freq_hz == 12.0 and mode.accel_amplitude_mps2 == 0.2
    assert mode.angular_amplitude_rad == pytest.approx(5.0 * ARCSEC, rel=1e-15)
    assert si.broadband_rate_rms_rad_s == pytest.approx(0.5 * DEG, rel=1e-15)
