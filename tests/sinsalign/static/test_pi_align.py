"""Parameter-identification fine alignment (course notes 7.2 (1)-(2)) on simulated static data."""

import numpy as np
import pytest

from sinsalign.static import coarse, pi as pi_align
from sinsalign import earth, sensors
from sinsalign.errors import InputError
from sinsalign.io import ImuRecord
from sinsalign.profiles import static_base
from sinsalign.units import ARCMIN, ARCSEC, DPH, UG
from sinsalign.rotations import apply_misalignment, misalignment
from sinsalign.strapdown import increments_from_trajectory

LAT, LON, H = np.radians(34.0), np.radians(108.0), 400.0
ATTITUDE = np.radians([2.0, -3.0, 60.0])
G = float(np.linalg.norm(earth.gravity_n(LAT, LON, H)))
W = earth.OMEGA_IE
EPS_B = np.array([0.01, -0.008, 0.012]) * DPH
NABLA_B = np.array([50.0, -40.0, 30.0]) * UG
NAV_GRADE = sensors.GRADES["navigation"]


@pytest.fixture(scope="module")
def static_300s():
    nav = static_base(LAT, LON, H, ATTITUDE, 300.0)
    return nav, increments_from_trajectory(nav)


def _floor(C_bn, eps_n_or_b, nabla, in_b=True):
    """Static physical limit phi_E = -nabla_N/g, phi_N = nabla_E/g, phi_U = tanL nabla_E/g - eps_E/(W cosL)."""
    e = C_bn @ eps_n_or_b if in_b else eps_n_or_b
    n = C_bn @ nabla if in_b else nabla
    return np.array([-n[1] / G, n[0] / G, np.tan(LAT) * n[0] / G - e[0] / (W * np.cos(LAT))])


def test_fixed_site_mechanisation_holds_still_on_error_free_data(static_300s):
    nav, (t, dtheta, dv) = static_300s
    tau, V_n, C_bn = pi_align.static_velocity(ImuRecord(t, dtheta, dv), LAT, LON, H, nav.C_bn[0])
    assert tau[-1] == pytest.approx(300.0)
    assert np.max(np.abs(V_n)) < 1e-8                                   # m/s after 300 s
    assert np.max(np.abs(misalignment(nav.C_bn[-1], C_bn))) < 1e-3 * ARCSEC


def test_velocity_polynomial_has_the_derived_coefficients_and_signs(static_300s):
    # dV_E = (nabla_E - g phi_N0) t - g u_N t^2/2 + g W sinL u_E t^3/6,
    # dV_N = (nabla_N + g phi_E0) t + g u_E t^2/2 + g W (u_N sinL - u_U cosL) t^3/6,
    # u = A phi0 - eps_n. Tolerances: the t^4 terms dropped by the model (relative size
    # ~ W T = 0.02) are absorbed by the fit, most by the smallest coefficients.
    nav, (t, dtheta, dv) = static_300s
    C = nav.C_bn[0]
    dtheta, dv = sensors.corrupt(t, dtheta, dv, sensors.ImuErrors.biases_only(EPS_B, NABLA_B),
                                 NAV_GRADE, None, noise=False)
    phi0 = np.array([0.5, -0.5, 5.0]) * ARCMIN
    res = pi_align.align(ImuRecord(t, dtheta, dv), LAT, LON, H, apply_misalignment(C, phi0))
    e, n = C @ EPS_B, C @ NABLA_B
    s, c = np.sin(LAT), np.cos(LAT)
    A = np.array([[0.0, W * s, -W * c], [-W * s, 0.0, 0.0], [W * c, 0.0, 0.0]])
    u = A @ phi0 - e
    expected = np.array([
        [n[0] - G * phi0[1], -G * u[1] / 2, G * W * s * u[0] / 6],
        [n[1] + G * phi0[0], G * u[0] / 2, G * W * (s * u[1] - c * u[2]) / 6],
    ])
    rtol = np.array([2e-3, 1e-2, 1e-1])
    np.testing.assert_array_less(np.abs(res.coef - expected), rtol * np.abs(expected))
    np.testing.assert_allclose(res.u[:2], u[:2], rtol=1e-2)


def test_pi_recovers_an_injected_misalignment_on_error_free_data(static_300s):
    nav, (t, dtheta, dv) = static_300s
    phi0 = np.array([0.5, -0.5, 5.0]) * ARCMIN
    res = pi_align.align(ImuRecord(t, dtheta, dv), LAT, LON, H,
                         apply_misalignment(nav.C_bn[0], phi0))
    # Second order in the small-angle model: |phi_h| |phi_U| / 2 = 0.02 arcsec.
    tol = 0.05 * ARCSEC
    np.testing.assert_allclose(res.phi0, phi0, atol=tol)
    assert np.max(np.abs(misalignment(nav.C_bn[0], res.C_bn0))) < tol
    assert np.max(np.abs(misalignment(nav.C_bn[-1], res.C_bn))) < tol


def test_pi_settles_at_the_static_physical_limit_with_navigation_grade_errors(static_300s):
    # All constant errors of a navigation-grade draw (biases, scale factors, misalignments),
    # starting from the TRIAD coarse attitude. The limit uses the effective biases.
    nav, (t, dtheta, dv) = static_300s
    C = nav.C_bn[0]
    for seed in range(4):
        errors = NAV_GRADE.draw(np.random.default_rng(seed))
        d, v = sensors.corrupt(t, dtheta, dv, errors, NAV_GRADE, None, noise=False)
        eps_b, nabla_b = errors.effective_bias(C.T @ earth.omega_ie_n(LAT),
                                               -C.T @ earth.gravity_n(LAT, LON, H))
        imu = ImuRecord(t, d, v)
        start = coarse.double_vector(imu, LAT, LON, H).C_bn0
        # Deliberately spoil the start so PI has something to do.
        start = apply_misalignment(start, np.array([1.0, -1.0, 10.0]) * ARCMIN)
        res = pi_align.align(imu, LAT, LON, H, start)
        expected = _floor(C, eps_b, nabla_b)
        # Heading is identified mid-record and carried to the ends with eps_U taken as 0:
        # that leaves |eps_U| T/2 (<= 1.5 arcsec here); level to second order.
        tol = np.array([0.1, 0.1, 0.1]) * ARCSEC + np.array([0, 0, 1]) * abs((C @ eps_b)[2]) * 150.0
        np.testing.assert_array_less(np.abs(misalignment(C, res.C_bn0) - expected), tol)
        np.testing.assert_array_less(np.abs(misalignment(nav.C_bn[-1], res.C_bn) - expected),
                                     tol + np.array([0, 1, 1]) * np.linalg.norm(eps_b) * 300.0)


def test_pi_heading_noise_stays_near_the_angle_random_walk_limit(static_300s):
    # Seeded Monte-Carlo, navigation grade with every random process on. Error about the
    # physical limit; the ARW limit of a 300 s static heading is ARW / (W cosL sqrt(T)) = 57"
    # (TRIAD's mean-rate heading reaches it: 65" rms here). The equal-weight polynomial fit
    # leaves about 1.8x (noise-only, 30 seeds: 102" rms; these 20 seeds: 111.5" = 1.95x).
    # Bound: 1.8x plus 3 sigma of a 20-seed rms (16 % each) = 2.6x -> 2.5x. Reading the
    # heading at t0 as the slides do gives 4.1x and fails.
    # The comparison with the Kalman filter on the same data is in
    # test_static_alignment_limits.py.
    nav, (t, dtheta, dv) = static_300s
    C = nav.C_bn[0]
    errs = []
    for seed in range(20):
        errors = NAV_GRADE.draw(np.random.default_rng(1000 + seed))
        d, v = sensors.corrupt(t, dtheta, dv, errors, NAV_GRADE, np.random.default_rng(seed))
        eps_b, nabla_b = errors.effective_bias(C.T @ earth.omega_ie_n(LAT),
                                               -C.T @ earth.gravity_n(LAT, LON, H))
        imu = ImuRecord(t, d, v)
        start = coarse.double_vector(imu, LAT, LON, H).C_bn0
        res = pi_align.align(imu, LAT, LON, H, start)
        errs.append(misalignment(C, res.C_bn0) - _floor(C, eps_b, nabla_b))
    rms = np.sqrt(np.mean(np.square(errs), axis=0))
    arw_limit = NAV_GRADE.arw_rad_rts / (W * np.cos(LAT) * np.sqrt(300.0))
    assert rms[2] < 2.5 * arw_limit
    # Level: VRW, the ARW-driven tilt walk N sqrt(T/3) = 0.6", bias instability (1.5" measured).
    assert np.all(rms[:2] < 2.0 * ARCSEC)


def test_recursive_least_squares_equals_batch_least_squares():
    # With the diffuse prior p0 I the recursion is batch least squares with a 1/p0 ridge.
    rng = np.random.default_rng(3)
    s = np.linspace(0.01, 1.0, 400)
    H = np.column_stack([s, s**2, s**3])
    y = H @ np.array([[1.0, -2.0], [0.5, 3.0], [-0.7, 0.1]]) + rng.normal(0, 0.01, (400, 2))
    theta, P, lam = pi_align.recursive_least_squares(H, y, p0=1e6)
    N = H.T @ H + np.eye(3) / 1e6
    np.testing.assert_allclose(theta, np.linalg.solve(N, H.T @ y).T, rtol=1e-8)
    np.testing.assert_allclose(P[1], lam[1] * np.linalg.inv(N), rtol=1e-6)
    # ... and the ridge is negligible: plain least squares to 3e-4 on this ill-conditioned cubic.
    np.testing.assert_allclose(theta, np.linalg.lstsq(H, y, rcond=None)[0].T, rtol=3e-4)
    assert 0.01**2 < lam[0] < 2 * 0.01**2  # prior residuals: the noise plus the early fit error


def test_pi_bad_input_is_rejected(static_300s):
    nav, (t, dtheta, dv) = static_300s
    imu = ImuRecord(t, dtheta, dv)
    with pytest.raises(TypeError, match="ImuRecord"):
        pi_align.align((t, dtheta, dv), LAT, LON, H, nav.C_bn[0])
    with pytest.raises(ValueError, match="not a rotation"):
        pi_align.align(imu, LAT, LON, H, 1.1 * nav.C_bn[0])
    with pytest.raises(ValueError, match=r"C_bn0 must be a finite \(3, 3\)"):
        pi_align.align(imu, LAT, LON, H, np.eye(2))
    with pytest.raises(InputError, match="too short"):
        pi_align.align(ImuRecord(t[:50], dtheta[:50], dv[:50]), LAT, LON, H, nav.C_bn[0])
    with pytest.raises(InputError, match="too close to the pole"):
        pi_align.align(imu, np.radians(-89.9), LON, H, nav.C_bn[0])
