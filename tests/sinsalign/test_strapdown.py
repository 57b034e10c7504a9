"""Strapdown mechanisation: closed-form motions, an independent ODE solution, round trips."""

import numpy as np
import pytest
from numpy.polynomial.legendre import leggauss
from scipy.integrate import solve_ivp

from sinsalign import earth
from sinsalign.profiles import static_base
from sinsalign.units import ARCSEC
from sinsalign.rotations import euler_to_dcm, misalignment, rotvec_to_dcm
from sinsalign.strapdown import NavSolution, increments_from_trajectory, strapdown

LAT, LON, H = np.radians(34.0), np.radians(108.0), 400.0


def _gauss(f, t, dt, nodes=8):
    """Increments int_{t-dt}^{t} f(s) ds by Gauss-Legendre quadrature (exact here to rounding)."""
    x, w = leggauss(nodes)
    s = (t[:, None] - dt) + 0.5 * dt * (x[None, :] + 1.0)
    return 0.5 * dt * np.einsum("j,kjc->kc", w, f(s))


def test_static_imu_reading_earth_rate_and_gravity_stays_put():
    # A body at rest measures omega_ie and -g in b-frame, both constant: the increments
    # are exactly rate*dt and f*dt, built here without the inverse mechanisation.
    C_bn = euler_to_dcm(0.02, -0.03, 2.0)
    omega_b = C_bn.T @ earth.omega_ie_n(LAT)
    f_b = -C_bn.T @ earth.gravity_n(LAT, LON, H, "j2")
    n, dt = 60_000, 0.01
    t = dt * np.arange(1, n + 1)
    init = NavSolution(0.0, LAT, LON, H, np.zeros(3), C_bn)
    nav = strapdown(t, np.tile(omega_b * dt, (n, 1)), np.tile(f_b * dt, (n, 1)), init)
    R_M, R_N = earth.radii(LAT)
    assert np.max(np.abs(nav.lat - LAT)) * R_M < 1e-4          # m after 600 s
    assert np.max(np.abs(nav.lon - LON)) * R_N * np.cos(LAT) < 1e-4
    assert np.max(np.abs(nav.h - H)) < 1e-4
    assert np.max(np.abs(nav.v_n)) < 1e-6                       # m/s
    assert np.max(np.abs(misalignment(C_bn, nav.C_bn))) < 1e-3 * ARCSEC


def test_tumbling_body_under_thrust_matches_an_independent_ode_solution():
    # Constant specific force fixed in inertial space while the body coning-tumbles:
    # exercises coning, rotation and sculling compensation and the gravitation iteration.
    f_i = np.array([3.0, -2.0, 12.0])
    w_cone, beta = 2 * np.pi * 0.5, np.radians(10.0)
    C0 = euler_to_dcm(0.1, 0.2, 0.3)

    def C_bi(s):
        s = np.asarray(s)
        rz = rotvec_to_dcm(np.stack([0 * s, 0 * s, w_cone * s], -1))
        return C0 @ rz @ rotvec_to_dcm([beta, 0.0, 0.0]) @ np.swapaxes(rz, -1, -2)

    def omega_b(s):  # w (C^T z - z) in the coning frame, rotated into the body frame
        zc = np.array([0.0, 0.0, 1.0])
        Cc = np.swapaxes(C0, -1, -2) @ C_bi(s)
        return w_cone * (np.einsum("...ji,j->...i", Cc, zc) - zc)

    def f_b(s):
        return np.einsum("...ji,j->...i", C_bi(s), f_i)

    # The start state: 10 km up, 200 m/s east, in the ECEF frame frozen at t = 0.
    r0 = earth.geodetic_to_ecef(LAT, LON, 10_000.0)
    C_ne0 = earth.C_ne(LAT, LON)
    omega = np.array([0, 0, earth.OMEGA_IE])
    v0 = C_ne0 @ np.array([200.0, 0.0, 0.0]) + np.cross(omega, r0)

    def rhs(_, y):
        return np.concatenate([y[3:], f_i + earth.gravitation_j2_ecef(y[:3])])

    T = 60.0
    ref = solve_ivp(rhs, (0, T), np.concatenate([r0, v0]), rtol=1e-12, atol=1e-9,
                    t_eval=[T], method="DOP853").y[:, -1]
    ang = earth.OMEGA_IE * T
    Rz = np.array([[np.cos(ang), -np.sin(ang), 0], [np.sin(ang), np.cos(ang), 0], [0, 0, 1]])
    C_bn0 = C_ne0.T @ C_bi(0.0)
    init = NavSolution(0.0, LAT, LON, 10_000.0, np.array([200.0, 0, 0]), C_bn0)

    def errors(dt):
        t = dt * np.arange(1, int(round(T / dt)) + 1)
        nav = strapdown(t, _gauss(omega_b, t, dt), _gauss(f_b, t, dt), init)
        # Compare in ECEF at T (the inertial frame coincides with ECEF at t = 0).
        r_e = earth.geodetic_to_ecef(nav.lat[-1], nav.lon[-1], nav.h[-1])
        v_e = earth.C_ne(nav.lat[-1], nav.lon[-1]) @ nav.v_n[-1]
        C_bi_est = Rz @ earth.C_ne(nav.lat[-1], nav.lon[-1]) @ nav.C_bn[-1]
        return (np.linalg.norm(Rz @ r_e - ref[:3]),
                np.linalg.norm(Rz @ (v_e + np.cross(omega, r_e)) - ref[3:]),
                np.max(np.abs(misalignment(C_bi(T), C_bi_est))))

    # The one-plus-previous-sample algorithms leave a third-order term per step,
    # |omega|^2 |f| dt^3 / 6 here: 6e-5 m/s^2 at dt = 0.01 s, i.e. 0.11 m after 60 s.
    # It must shrink as dt^2 (second-order convergence).
    dr1, dv1, dphi1 = errors(0.01)
    dr2, dv2, dphi2 = errors(0.005)
    w2 = np.sum(omega_b(0.0) ** 2)
    predicted = 0.5 * (w2 * np.linalg.norm(f_i) * 0.01**2 / 6) * T**2
    assert dr1 == pytest.approx(predicted, rel=0.25)
    assert dr1 / dr2 == pytest.approx(4.0, rel=0.05)
    assert dv1 / dv2 == pytest.approx(4.0, rel=0.05)
    assert dv1 < 2 * dr1 / T * 1.1
    # 10 deg, 0.5 Hz coning sampled at 100 Hz: 0.034 arcsec after 60 s, falling at
    # least as dt^3 (the two-sample coning correction's residual).
    assert dphi1 < 0.05 * ARCSEC
    assert dphi1 / dphi2 > 8.0


def _manoeuvring_truth(T=120.0, rate=200.0):
    """A consistent truth: position analytic in ECEF (a climbing turn), velocity its derivative."""
    t = np.arange(int(T * rate) + 1) / rate
    C_ne0 = earth.C_ne(LAT, LON)
    r0 = earth.geodetic_to_ecef(LAT, LON, 3000.0)
    w, R = 0.03, 200.0 / 0.03
    local = np.column_stack([R * np.sin(w * t), R * (1 - np.cos(w * t)), 5.0 * t])
    dlocal = np.column_stack([R * w * np.cos(w * t), R * w * np.sin(w * t), 5.0 + 0 * t])
    r_e = r0 + local @ C_ne0.T
    v_e = dlocal @ C_ne0.T
    lat, lon, h = earth.ecef_to_geodetic(r_e)
    v_n = np.einsum("kji,kj->ki", earth.C_ne(lat, lon), v_e)
    C_bn = euler_to_dcm(0.05 * np.sin(0.7 * t), 0.4 + np.radians(20) * np.sin(np.pi * t), w * t)
    return NavSolution(t, lat, lon, h, v_n, C_bn)


@pytest.mark.parametrize("gravity", ["j2", "somigliana"])
def test_trajectory_to_increments_round_trip(gravity):
    truth = _manoeuvring_truth()
    t, dtheta, dv = increments_from_trajectory(truth, gravity)
    nav = strapdown(t, dtheta, dv, truth.at(0), gravity)
    R_M, _ = earth.radii(LAT)
    assert np.max(np.abs(nav.lat - truth.lat)) * R_M < 1e-3
    assert np.max(np.abs(nav.h - truth.h)) < 1e-3
    assert np.max(np.abs(nav.v_n - truth.v_n)) < 1e-5
    assert np.max(np.abs(misalignment(truth.C_bn, nav.C_bn))) < 1e-3 * ARCSEC


def test_static_increments_are_earth_rate_and_gravity():
    truth = static_base(LAT, LON, H, (0.01, 0.02, -1.0), 10.0, 100.0)
    t, dtheta, dv = increments_from_trajectory(truth)
    C = truth.C_bn[0]
    np.testing.assert_allclose(dtheta / 0.01, np.tile(C.T @ earth.omega_ie_n(LAT), (1000, 1)),
                               rtol=0, atol=1e-13)  # rounding of log(C^T C) / dt
    np.testing.assert_allclose(dv / 0.01, np.tile(-C.T @ earth.gravity_n(LAT, LON, H), (1000, 1)),
                               rtol=0, atol=2e-8)


def test_backward_pass_over_stored_data_retraces_the_trajectory():
    # Reverse-time mechanisation (forward-backward alignment): the recorded increments
    # reversed and negated, time decreasing, over several Picard chunks.
    truth = _manoeuvring_truth(T=150.0, rate=100.0)
    t, dtheta, dv = increments_from_trajectory(truth)
    t_back = truth.t[-2::-1]
    nav = strapdown(t_back, -dtheta[::-1], -dv[::-1], truth.at(len(truth) - 1), chunk_s=40.0)
    R_M, _ = earth.radii(LAT)
    assert np.max(np.abs(nav.lat - truth.lat[::-1])) * R_M < 1e-3
    assert np.max(np.abs(nav.v_n - truth.v_n[::-1])) < 1e-5
    # Backwards, the coning term pairs each increment with its forward-time successor, so
    # the pass is not the exact inverse: the two-sample residual of this 20 deg, 0.5 Hz
    # roll at 100 Hz is 0.002 arcsec over 150 s.
    assert np.max(np.abs(misalignment(truth.C_bn[::-1], nav.C_bn))) < 0.01 * ARCSEC
