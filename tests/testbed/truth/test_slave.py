"""Lever-arm and flexure kinematics of the master and slave truths."""

import numpy as np
import pytest

from aircraft_scenarios.sensors import EngineVibration, Flexure, Vibration, VibrationMode
from sinsalign import earth
from sinsalign.units import ARCMIN, ARCSEC
from sinsalign.rotations import dcm_to_rotvec, rotvec_to_dcm
from sinsalign.strapdown import nav_to_inertial
from testbed.truth import slave as sl
from sinsalign.gauss_markov import BETA_PER_TAU
from testbed.truth.flexure import FlexureMotion, flexure_motion
from testbed.truth.vibration import airframe_vibration
from testbed.synth.run import cg_truth_from_frame, synthetic_flight

QUIET = Vibration(modes=(), broadband_accel_rms_mps2=0.0)


def _C_be(nav):
    return earth.C_ne(nav.lat, nav.lon) @ nav.C_bn


def _r_e(nav):
    return earth.geodetic_to_ecef(nav.lat, nav.lon, nav.h)


@pytest.mark.parametrize("angle", [0.0, 1e-7, 1e-3, 9.9e-3, 1.01e-2, 0.5, 2.5])
def test_right_jacobian_and_its_inverse(angle):
    axis = np.array([0.3, -0.5, 0.81])
    phi = angle * axis / np.linalg.norm(axis)
    np.testing.assert_allclose(sl.right_jacobian(phi) @ sl.right_jacobian_inv(phi), np.eye(3),
                               atol=1e-14)
    # d/dt exp(phi) = exp(phi) [(J_r phi_dot) x], by central differences
    phi_dot = np.array([0.2, 0.7, -0.4])
    eps = 1e-6
    Cm, Cp = rotvec_to_dcm(phi - eps * phi_dot), rotvec_to_dcm(phi + eps * phi_dot)
    w = dcm_to_rotvec(Cm.T @ Cp) / (2 * eps)
    np.testing.assert_allclose(sl.right_jacobian(phi) @ phi_dot, w, atol=1e-9)


def test_hermite_upsample_is_exact_for_constant_rate_and_constant_acceleration():
    n, h, factor = 50, 0.01, 4
    tau = h * np.arange(n)
    w = np.array([0.3, -0.2, 0.5])
    C0 = rotvec_to_dcm(np.array([0.1, 0.2, -0.3]))
    C = C0 @ rotvec_to_dcm(np.outer(tau, w))
    a, v0 = np.array([1.0, -2.0, 0.5]), np.array([200.0, 10.0, -3.0])
    r = np.outer(tau, v0) + 0.5 * np.outer(tau**2, a)
    v = v0 + np.outer(tau, a)
    tf, rf, vf, Cf, wf = sl.hermite_upsample(tau, r, v, C, np.tile(w, (n, 1)), factor)
    np.testing.assert_allclose(rf, np.outer(tf, v0) + 0.5 * np.outer(tf**2, a), atol=1e-12)
    np.testing.assert_allclose(vf, v0 + np.outer(tf, a), atol=1e-11)
    np.testing.assert_allclose(Cf, C0 @ rotvec_to_dcm(np.outer(tf, w)), atol=1e-14)
    np.testing.assert_allclose(wf, np.tile(w, (len(tf), 1)), atol=1e-12)
    # the samples themselves, bit for bit
    assert np.array_equal(tf[::factor], tau) and np.array_equal(rf[::factor], r)
    assert np.array_equal(Cf[::factor], C) and np.array_equal(vf[::factor], v)


def test_hermite_rates_are_the_derivatives_of_the_interpolants():
    df = synthetic_flight(duration_s=5.0, rate_hz=100.0, rock_deg=20.0, rock_hz=0.5)
    nav, omega, _ = cg_truth_from_frame(df)
    tau, r_i, v_i, C_bi = nav_to_inertial(nav)
    tf, rf, vf, Cf, wf = sl.hermite_upsample(tau, r_i, v_i, C_bi, omega, 100)
    h = tf[1] - tf[0]
    # Central differences on the 10 kHz grid, error h^2/6 x''' ~ 1e-8 (rad/s, m/s) here; not
    # across a sample, where the interpolants (only C1) change their second derivative.
    inner = (np.arange(1, len(tf) - 1) % 100) != 0
    w_fd = dcm_to_rotvec(np.swapaxes(Cf[:-2], -1, -2) @ Cf[2:]) / (2 * h)
    np.testing.assert_allclose(w_fd[inner], wf[1:-1][inner], atol=1e-7)
    v_fd = (rf[2:] - rf[:-2]) / (2 * h)
    rounding = 10 * np.finfo(float).eps * np.abs(rf).max() / (2 * h)     # ~1e-4 m/s
    np.testing.assert_allclose(v_fd[inner], vf[1:-1][inner], rtol=0, atol=rounding)
    # rates continuous at the samples (equal to the given ones)
    np.testing.assert_array_equal(wf[::100], omega)


def test_offset_truth_is_the_rigid_body_point():
    df = synthetic_flight(duration_s=10.0, rate_hz=100.0, rock_deg=20.0)
    nav, omega, _ = cg_truth_from_frame(df)
    r_off = np.array([0.4, 3.0, -0.6])
    m = sl.offset_truth(nav, omega, r_off)
    np.testing.assert_allclose(_r_e(m) - _r_e(nav), _C_be(nav) @ r_off, atol=1e-7)
    np.testing.assert_allclose(_C_be(m), _C_be(nav), atol=1e-15)
    # Earth-relative velocity: v + C_bn (omega_eb x r), omega_eb = omega_ib - C_nb omega_ie
    w_eb = omega - np.einsum("kji,kj->ki", nav.C_bn, earth.omega_ie_n(nav.lat))
    expected = nav.v_n + np.einsum("kij,kj->ki", nav.C_bn, np.cross(w_eb, r_off))
    C_nn = np.swapaxes(earth.C_ne(m.lat, m.lon), -1, -2) @ earth.C_ne(nav.lat, nav.lon)
    np.testing.assert_allclose(m.v_n, np.einsum("kij,kj->ki", C_nn, expected), atol=1e-9)
    same = sl.offset_truth(nav, omega, np.zeros(3))
    np.testing.assert_allclose(same.h, nav.h, atol=1e-8)
    with pytest.raises(ValueError, match="master_offset_m"):
        sl.offset_truth(nav, omega, [1.0, 2.0])
    with pytest.raises(ValueError, match="omega_ib_b"):
        sl.offset_truth(nav, omega[1:], r_off)


def _slave(duration_s=20.0, rate_hz=100.0, factor=2, r=(5.0, 0.3, 0.1), mu_arcmin=(10, 20, 30),
           flexure=Flexure(), vibration=Vibration(), **flight):
    df = synthetic_flight(duration_s=duration_s, rate_hz=rate_hz, **flight)
    nav, omega, n_g = cg_truth_from_frame(df)
    tf = sl.fine_times(nav.t, factor)
    flex = flexure_motion(tf, nav.t, n_g, r, flexure, vibration.to_si(), np.random.default_rng(1),
                          np.random.default_rng(2))
    mu = np.asarray(mu_arcmin) * ARCMIN
    return nav, flex, mu, sl.slave_truth(nav, omega, r, mu, flex, factor)


def test_slave_geometry_relative_attitude_and_position():
    r = np.array([5.0, 0.3, 0.1])
    nav, flex, mu, s = _slave(r=r)
    nodes = slice(None, None, 2)
    # Exactly, in ECEF: C_se = C_me exp([(mu + theta) x]).
    rel = dcm_to_rotvec(np.swapaxes(_C_be(nav), -1, -2) @ _C_be(s)[nodes])
    np.testing.assert_allclose(rel, mu + flex.theta[nodes], atol=1e-12)
    # In the local-level frames: up to the angle between them, at most the longitude
    # difference |r| / (R cos lat) (0.23 arcsec at 45 deg).
    rel_n = dcm_to_rotvec(np.swapaxes(nav.C_bn, -1, -2) @ s.C_bn[nodes])
    bound = np.linalg.norm(r) * 1.01 / (earth.B * np.cos(np.radians(45.0)))
    np.testing.assert_allclose(rel_n, mu + flex.theta[nodes], rtol=0, atol=bound)
    # Position: r_s = r_m + C_me (r + d)
    d_e = np.einsum("kij,kj->ki", _C_be(nav), r + flex.d[nodes])
    np.testing.assert_allclose(_r_e(s)[nodes] - _r_e(nav), d_e, atol=1e-7)
    assert np.abs(flex.d).max() > 1e-3          # the flexure does move the slave


def test_slave_without_lever_arm_or_flexure_is_the_master():
    nav, flex, mu, s = _slave(r=(0.0, 0.0, 0.0), mu_arcmin=(0, 0, 0),
                              flexure=Flexure(bending_rad_per_g=0, sigma_arcmin=0),
                              vibration=QUIET)
    assert np.all(flex.theta == 0) and np.all(flex.d == 0)
    np.testing.assert_allclose(s.C_bn[::2], nav.C_bn, atol=1e-15)
    np.testing.assert_allclose(s.h[::2], nav.h, atol=1e-8)
    np.testing.assert_allclose(s.v_n[::2], nav.v_n, atol=1e-11)
    np.testing.assert_array_equal(s.t[::2], nav.t)


def test_slave_rejects_flexure_at_other_times():
    df = synthetic_flight(duration_s=2.0, rate_hz=100.0)
    nav, omega, n_g = cg_truth_from_frame(df)
    tf = sl.fine_times(nav.t, 2)
    z = np.zeros((len(tf) - 1, 3))
    bad = FlexureMotion(tf[:-1], z, z, z, z, z)
    with pytest.raises(ValueError, match="flex"):
        sl.slave_truth(nav, omega, (5, 0, 0), (0, 0, 0), bad, 2)
    with pytest.raises(ValueError, match="factor"):
        sl.fine_times(nav.t, 1.5)


def test_relative_attitude_has_the_configured_flexure_statistics():
    """log(C_me^T C_se) over a long level flight: mean mu, sigma and tau within 20 %."""
    sigma = np.array([1.0, 2.0, 1.5])
    tau = np.array([0.5, 0.8, 0.3])
    flexure = Flexure(bending_rad_per_g=(0.0, 1e-3, 0.0), sigma_arcmin=tuple(sigma),
                      tau_s=tuple(tau))
    nav, flex, mu, s = _slave(duration_s=1500.0, rate_hz=100.0, factor=1, flexure=flexure,
                              vibration=QUIET, turn_rate_dps=0.0, bank_deg=0.0, rock_deg=0.0)
    rel = dcm_to_rotvec(np.swapaxes(_C_be(nav), -1, -2) @ _C_be(s)) - mu
    dt = 0.01
    np.testing.assert_allclose(rel.mean(axis=0) / ARCMIN, 0.0, atol=0.1)
    np.testing.assert_allclose(rel.std(axis=0) / ARCMIN, sigma, rtol=0.2)
    for i in range(3):
        x = rel[:, i] - rel[:, i].mean()
        lags = np.arange(200)
        rho = np.array([np.mean(x[:len(x) - k] * x[k:]) for k in lags]) / np.var(x)
        lag_1e = dt * np.argmax(rho < np.exp(-1.0))
        assert lag_1e == pytest.approx(tau[i], rel=0.2)
        beta = BETA_PER_TAU / tau[i]
        np.testing.assert_allclose(np.std(np.diff(rel[:, i])) / dt, beta * sigma[i] * ARCMIN,
                                   rtol=0.2)


ENGINE = EngineVibration(modes=(VibrationMode(freq_hz=12.8, accel_amplitude_mps2=0.3,
                                              angular_amplitude_arcsec=30.0),),
                         broadband_accel_rms_mps2=0.1, broadband_gyro_rms_dps=0.01)


def _vibrated(duration_s=1.0, rate_hz=2000.0, engine=ENGINE):
    df = synthetic_flight(duration_s=duration_s, rate_hz=rate_hz)
    nav, omega, _ = cg_truth_from_frame(df)
    vib = airframe_vibration(nav.t, engine.to_si(), np.random.default_rng(7))
    return nav, omega, vib, *sl.vibrated_truth(nav, omega, vib)


def test_vibrated_truth_is_the_rigid_truth_rotated_and_displaced():
    nav, omega, vib, nv, wv = _vibrated()
    # C_be' = C_be exp([alpha x]); r_e' = r_e + C_be d (ECEF, exactly)
    rel = dcm_to_rotvec(np.swapaxes(_C_be(nav), -1, -2) @ _C_be(nv))
    np.testing.assert_allclose(rel, vib.alpha, rtol=0, atol=1e-13)
    d_e = np.einsum("kij,kj->ki", _C_be(nav), vib.d)
    np.testing.assert_allclose(_r_e(nv) - _r_e(nav), d_e, rtol=0, atol=1e-8)
    assert np.abs(vib.alpha).max() > 20 * ARCSEC and np.abs(vib.d).max() > 3e-5


def test_vibrated_velocity_and_rates_are_exact_derivatives():
    """Central differences of the inertial position and attitude at 2 kHz: velocity and body
    rate agree to the differences' O(h^2) error (vibration velocity ~4 mm/s, rate ~3 mrad/s:
    relative error (h w)^2 / 6 < 0.2 % up to 30 Hz)."""
    nav, omega, vib, nv, wv = _vibrated()
    tau, r, v, C = nav_to_inertial(nv)
    h = tau[1] - tau[0]
    np.testing.assert_allclose((r[2:] - r[:-2]) / (2 * h), v[1:-1], rtol=0, atol=1e-5)
    w_fd = dcm_to_rotvec(np.swapaxes(C[:-2], -1, -2) @ C[2:]) / (2 * h)
    vib_rate = np.abs(wv - omega).max()                     # the vibration's own rate
    assert vib_rate > 1e-3
    np.testing.assert_allclose(w_fd, wv[1:-1], rtol=0, atol=0.02 * vib_rate)
    # without vibration, the rigid truth comes back
    quiet = EngineVibration()
    nav0, omega0, vib0, nv0, wv0 = _vibrated(engine=quiet)
    np.testing.assert_array_equal(wv0, omega0)
    np.testing.assert_allclose(nv0.C_bn, nav0.C_bn, rtol=0, atol=1e-15)


def test_slave_on_the_vibrating_master_inherits_its_vibration():
    r = np.array([5.0, 0.3, 0.1])
    df = synthetic_flight(duration_s=10.0, rate_hz=100.0)
    nav, omega, n_g = cg_truth_from_frame(df)
    tf = sl.fine_times(nav.t, 3)
    flex = flexure_motion(tf, nav.t, n_g, r, Flexure(), Vibration().to_si(), np.random.default_rng(1),
                          np.random.default_rng(2))
    vib = airframe_vibration(tf, ENGINE.to_si(), np.random.default_rng(3))
    mu = np.array([10.0, 20.0, 30.0]) * ARCMIN
    s = sl.slave_truth(nav, omega, r, mu, flex, 3, airframe=vib)
    m, _ = sl.vibrated_truth(nav, omega, vib.every(3))
    nodes = slice(None, None, 3)
    rel = dcm_to_rotvec(np.swapaxes(_C_be(m), -1, -2) @ _C_be(s)[nodes])
    np.testing.assert_allclose(rel, mu + flex.theta[nodes], rtol=0, atol=1e-12)
    d_e = np.einsum("kij,kj->ki", _C_be(m), r + flex.d[nodes])
    np.testing.assert_allclose(_r_e(s)[nodes] - _r_e(m), d_e, rtol=0, atol=1e-7)
    with pytest.raises(ValueError, match="airframe"):
        sl.slave_truth(nav, omega, r, mu, flex, 3, airframe=vib.every(3))
    with pytest.raises(ValueError, match="vib"):
        sl.vibrated_truth(nav, omega, vib)
