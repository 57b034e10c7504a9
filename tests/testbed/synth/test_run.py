"""Synthesis of a fly run: consistency of the truths and IMUs, engine vibration, seeds."""

import numpy as np
import pytest

from aircraft_scenarios import apply_overrides, list_builtin, load_scenario
from sinsalign.units import ARCMIN, ARCSEC, DPH
from sinsalign.rotations import dcm_to_rotvec
from sinsalign.strapdown import strapdown
from testbed.synth import run
from testbed.synth.master_ins import nav_errors

IDEAL = ["sensors.imu_errors=false"]


def _reintegration_errors(truth, imu):
    e = nav_errors(strapdown(imu.t, imu.dtheta, imu.dv, truth.at(0)), truth)
    return (np.abs(e["position_m"]).max(), np.abs(e["velocity_mps"]).max(),
            np.abs(e["phi_rad"]).max() / ARCSEC)


def _assert_consistent(p):
    """Error-free IMUs re-integrated (J2) reproduce the truths over the whole record."""
    pos, vel, att = _reintegration_errors(p.truth_master, p.imu_master)
    assert pos < 0.5 and vel < 0.01 and att < 5.0, (pos, vel, att)
    pos, vel, att = _reintegration_errors(p.truth_slave, p.imu_slave)
    assert pos < 1.0 and vel < 0.02 and att < 10.0, (pos, vel, att)


@pytest.fixture(scope="module")
def flight():
    return run.synthetic_flight(duration_s=120.0, rate_hz=200.0, rock_deg=20.0)


def test_synthetic_truth_imus_are_consistent_with_flexure_and_vibration(flight):
    spec = apply_overrides(load_scenario("wing-rock"),
                           IDEAL + ["sensors.master_offset_m=[0.5, 2.0, -0.3]",
                                    "sensors.vibration.broadband_gyro_rms_dps=0.05"])
    p = run.synthesize_run(spec, flight)
    assert p.factor == 2 and len(p.truth_slave) == 2 * (len(flight) - 1) + 1
    assert np.abs(p.flex.theta).max() > 2 * ARCMIN      # flexure really is on
    _assert_consistent(p)
    # without IMU errors the master INS is the truth, re-integrated
    e = nav_errors(p.nav_master, p.truth_master)
    assert np.abs(e["position_m"]).max() < 0.5


def test_slave_rate_factor_follows_the_vibration():
    spec = load_scenario("level")
    assert run.slave_rate_factor(spec) == 2                       # 30 Hz band at 200 Hz
    quiet = apply_overrides(spec, ["sensors.vibration.modes=[]",
                                   "sensors.vibration.broadband_accel_rms_mps2=0"])
    assert run.slave_rate_factor(quiet) == 1
    fast = apply_overrides(spec, ["rate_hz=400"])
    assert run.slave_rate_factor(fast) == 1
    # the slave also sees the airframe vibration it inherits (25.7 Hz at 200 Hz: 2)
    engine = apply_overrides(quiet, ['sensors.engine_vibration.modes=[{freq_hz = 25.67, '
                                     'accel_amplitude_mps2 = 0.1}]'])
    assert run.slave_rate_factor(engine) == 2


PARKED_MODES = ["sensors.engine_vibration.broadband_accel_rms_mps2=0"]


@pytest.fixture(scope="module")
def still():
    """A stationary CG record (100 s at 200 Hz; pitch 0.5 deg at 0.1 Hz, on an FFT bin)."""
    return run.synthetic_flight(duration_s=100.0, rate_hz=200.0, h_m=100.0, speed_mps=0.0,
                                turn_rate_dps=0.0, bank_deg=0.0, rock_deg=0.0, heave_m=0.0)


def _amplitude(x, h, f_hz):
    """Amplitude of the on-bin tone f_hz of x (n, 3) sampled at h, per axis."""
    X = np.fft.rfft(x - x.mean(axis=0), axis=0)
    k = int(round(f_hz * len(x) * h))
    return 2.0 * np.abs(X[k]) / len(x)


def test_master_imu_sees_the_configured_engine_modes(still):
    """FFT of the error-free master IMU's mean rate and specific force per increment at the
    idle modes: 0.05 / 0.1 m/s^2 and 1" / 2" (rate w A), times the increments' averaging
    sinc(f h), each axis within 1 %."""
    spec = apply_overrides(load_scenario("parked"), IDEAL + PARKED_MODES)
    p = run.synthesize_run(spec, still)
    h = 1.0 / spec.rate_hz
    for m in spec.sensors.engine_vibration.modes:
        w, sinc = 2 * np.pi * m.freq_hz, np.sinc(m.freq_hz * h)
        acc = _amplitude(p.imu_master.dv / h, h, m.freq_hz)
        rate = _amplitude(p.imu_master.dtheta / h, h, m.freq_hz)
        np.testing.assert_allclose(acc, m.accel_amplitude_mps2 * sinc, rtol=0.01)
        np.testing.assert_allclose(rate, w * m.angular_amplitude_arcsec * ARCSEC * sinc,
                                   rtol=0.01)
    # the master truth itself: attitude and displacement from the rigid body's
    alpha = p.airframe.every(p.factor).alpha
    assert np.abs(alpha).max() == pytest.approx(3.0 * ARCSEC, rel=0.01)
    quiet = run.synthesize_run(apply_overrides(spec, ["sensors.engine_vibration.modes=[]"]),
                               still)
    assert quiet.airframe is None
    assert np.abs(_amplitude(quiet.imu_master.dv / h, h, 25.67)).max() < 1e-6
    # the slave rides on the vibrating master: the same relative attitude as without it
    rel = dcm_to_rotvec(np.swapaxes(p.truth_master.C_bn, -1, -2)
                        @ p.truth_slave.C_bn[::p.factor])
    rel_quiet = dcm_to_rotvec(np.swapaxes(quiet.truth_master.C_bn, -1, -2)
                              @ quiet.truth_slave.C_bn[::quiet.factor])
    np.testing.assert_allclose(rel, rel_quiet, rtol=0, atol=0.01 * ARCSEC)


def test_master_increments_resolve_the_engine_modes_at_the_jsbsim_rate(still):
    """Master increments at 200 Hz against the exact integrals of the analytic vibration
    (increments of a 20 times finer master, summed): 25.7 Hz at 0.1 m/s^2 and 2" is 7.8
    samples per cycle; measured 0.12 ug / 1e-4 deg/h rms, 5e-4 ug / 1e-5 deg/h mean."""
    from testbed.truth.flexure import FlexureMotion
    from testbed.truth.slave import fine_times, offset_truth, slave_truth
    from sinsalign.strapdown import increments_from_trajectory

    spec = apply_overrides(load_scenario("parked"), IDEAL + ["duration_s=20"])
    p = run.synthesize_run(spec, still.iloc[:4001], factor=20)
    nav, omega, _ = run.cg_truth_from_frame(still.iloc[:4001])
    rigid = offset_truth(nav, omega, spec.sensors.master_offset_m)
    t_f = fine_times(nav.t, 20)
    z = np.zeros((len(t_f), 3))
    fine = slave_truth(rigid, omega, z[0], z[0], FlexureMotion(t_f, z, z, z, z, z), 20,
                       airframe=p.airframe)
    _, dth_f, dv_f = increments_from_trajectory(fine)
    n, h = len(p.imu_master.t), 1.0 / spec.rate_hz
    e_dv = (p.imu_master.dv - dv_f.reshape(n, 20, 3).sum(axis=1))[10:-10] / h / 9.80665e-6
    e_w = (p.imu_master.dtheta - dth_f.reshape(n, 20, 3).sum(axis=1))[10:-10] / h / DPH
    assert np.sqrt(np.mean(e_dv**2)) < 0.3 and np.abs(e_dv.mean(axis=0)).max() < 0.01
    assert np.sqrt(np.mean(e_w**2)) < 5e-4 and np.abs(e_w.mean(axis=0)).max() < 1e-4
    assert np.all(np.std(p.imu_master.dv / h, axis=0) > 0.05)          # vibration is there


def test_engine_vibration_too_fast_for_the_master_rate_is_rejected(still):
    spec = apply_overrides(load_scenario("parked"), ["rate_hz=100"])
    with pytest.raises(ValueError, match=r"sensors\.engine_vibration\.modes\.1\.freq_hz"):
        run.synthesize_run(spec, still)
    only_bb = apply_overrides(spec, ["sensors.engine_vibration.modes=[]"])
    with pytest.raises(ValueError, match="engine_vibration.broadband_accel_rms_mps2"):
        run.check_master_vibration(only_bb)
    run.check_master_vibration(load_scenario("parked"))          # 25.7 Hz at 200 Hz: fine


def test_engine_vibration_is_seeded_and_leaves_the_other_streams_alone(still):
    spec = apply_overrides(load_scenario("parked"), ["duration_s=20"])
    flight = still.iloc[:4001]
    a, b = run.synthesize_run(spec, flight), run.synthesize_run(spec, flight)
    for name in ("alpha", "d"):
        np.testing.assert_array_equal(getattr(a.airframe, name), getattr(b.airframe, name))
    np.testing.assert_array_equal(a.imu_master.dv, b.imu_master.dv)
    np.testing.assert_array_equal(a.truth_slave.C_bn, b.truth_slave.C_bn)
    other = run.synthesize_run(apply_overrides(spec, ["sensors.seed=1"]), flight)
    assert not np.array_equal(a.airframe.alpha, other.airframe.alpha)
    # the IMU errors, flexure and master INS errors do not depend on the engine vibration
    quiet = run.synthesize_run(apply_overrides(spec, ["sensors.engine_vibration.modes=[]",
                                                      "sensors.engine_vibration."
                                                      "broadband_accel_rms_mps2=0"]), flight)
    assert a.imu_master.errors_dict() == quiet.imu_master.errors_dict()
    np.testing.assert_array_equal(a.flex.theta, quiet.flex.theta)
    assert a.ins_errors.to_dict() == quiet.ins_errors.to_dict()


def test_master_ins_starts_with_small_errors_and_drifts_little(flight):
    p = run.synthesize_run(load_scenario("wing-rock"), flight)
    e = nav_errors(p.nav_master, p.truth_master)
    assert 0 < np.abs(e["phi_rad"][0]).max() < 30 * ARCSEC
    assert np.abs(e["position_m"][0]).max() < 2.0
    # navigation grade over 120 s: metres and arcsec, not more
    assert np.abs(e["position_m"]).max() < 20.0
    assert np.abs(e["phi_rad"]).max() < 60 * ARCSEC


def test_flight_table_needs_its_columns(flight):
    with pytest.raises(ValueError, match="load_factor_g"):
        run.cg_truth_from_frame(flight.drop(columns="load_factor_g"))


@pytest.mark.slow
@pytest.mark.parametrize("name", [s["name"] for s in list_builtin()])
def test_builtin_flights_truth_imus_are_consistent(name):
    from testbed.flight.simulate import fly_truth
    spec = apply_overrides(load_scenario(name), IDEAL)
    _assert_consistent(run.synthesize_run(spec, fly_truth(spec)))

