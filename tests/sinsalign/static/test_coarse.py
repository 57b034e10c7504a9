"""Coarse alignment (course notes 7.2 1)): exactness, closed-form bias errors, swaying base, input checks."""

import numpy as np
import pytest

from sinsalign.static import coarse
from sinsalign import earth, sensors
from sinsalign.errors import InputError
from sinsalign.io import ImuRecord
from sinsalign.profiles import static_base, swaying_base
from sinsalign.units import ARCSEC, DPH, UG
from sinsalign.rotations import euler_to_dcm, misalignment, orthonormalize
from sinsalign.strapdown import increments_from_trajectory

LAT, LON, H = np.radians(34.0), np.radians(108.0), 400.0
METHODS = (coarse.analytic, coarse.double_vector, coarse.inertial_frame)


def _static(lat, attitude_deg, duration_s=60.0, gravity="j2"):
    nav = static_base(lat, LON, H, np.radians(attitude_deg), duration_s)
    return nav, increments_from_trajectory(nav, gravity)


def _predicted_floor(C_bn, eps_b, nabla_b, lat, g):
    """TRIAD's first-order error: phi_E = -nabla_N/g, phi_N = nabla_E/g, phi_U = tanL nabla_E/g - eps_E/(W cosL)."""
    e, n = C_bn @ eps_b, C_bn @ nabla_b
    W = earth.OMEGA_IE
    return np.array([-n[1] / g, n[0] / g,
                     np.tan(lat) * n[0] / g - e[0] / (W * np.cos(lat))]), e, n


@pytest.mark.parametrize("lat_deg, attitude_deg", [
    (34.0, (10.0, -20.0, 45.0)),
    (34.0, (-30.0, 25.0, 135.0)),
    (-45.0, (5.0, 30.0, -135.0)),
    (-12.0, (25.0, -5.0, -60.0)),
    (0.0, (1.0, 2.0, 170.0)),
    (75.0, (-15.0, -30.0, -10.0)),
])
@pytest.mark.parametrize("method", METHODS, ids=lambda m: m.__name__)
def test_coarse_alignment_is_exact_on_error_free_static_data(method, lat_deg, attitude_deg):
    lat = np.radians(lat_deg)
    nav, (t, dtheta, dv) = _static(lat, attitude_deg)
    res = method(ImuRecord(t, dtheta, dv), lat, LON, H)
    assert np.max(np.abs(misalignment(nav.C_bn[-1], res.C_bn))) < 0.01 * ARCSEC
    assert np.max(np.abs(misalignment(nav.C_bn[0], res.C_bn0))) < 0.01 * ARCSEC
    assert res.t == t[-1] and res.t0 == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(res.euler, np.radians(attitude_deg), atol=1e-9)


def test_analytic_is_the_notes_row_by_row_solution_with_errata_fixed():
    # Vertical gravity (Somigliana) so the slides' formulas apply verbatim; biased data so
    # the rows are not already orthonormal.
    nav, (t, dtheta, dv) = _static(LAT, (8.0, -14.0, 123.0), gravity="somigliana")
    dtheta = dtheta + np.array([0.3, -0.2, 0.5]) * DPH * 0.01
    dv = dv + np.array([2e-4, -3e-4, 1e-4]) * 0.01
    res = coarse.analytic(ImuRecord(t, dtheta, dv), LAT, LON, H, gravity="somigliana")
    f, w = res.f_b, res.omega_ib_b
    g = earth.gravity_somigliana(LAT, H)
    W, sL, cL = earth.OMEGA_IE, np.sin(LAT), np.cos(LAT)
    T3 = f / g                                   # T31, T32, T33 (slides: "T23" for T33)
    T2 = (w - T3 * W * sL) / (W * cL)
    T1 = np.array([T2[1] * T3[2] - T2[2] * T3[1],
                   T2[2] * T3[0] - T2[0] * T3[2],
                   T2[0] * T3[1] - T2[1] * T3[0]])  # T13 = T21 T32 - T22 T31 (slides: "T11")
    assert np.allclose(res.C_bn, orthonormalize(np.stack([T1, T2, T3])), atol=1e-12)


def _biased_static(eps_b, nabla_b, attitude_deg=(10.0, -20.0, 135.0), duration_s=300.0):
    nav, (t, dtheta, dv) = _static(LAT, attitude_deg, duration_s)
    errors = sensors.ImuErrors.biases_only(eps_b, nabla_b)
    dtheta, dv = sensors.corrupt(t, dtheta, dv, errors, sensors.GRADES["navigation"], None,
                                 noise=False)
    return nav, t, dtheta, dv


EPS_B = np.array([0.01, -0.008, 0.012]) * DPH        # navigation-grade gyro biases
NABLA_B = np.array([50.0, -40.0, 30.0]) * UG  # navigation-grade accelerometer biases
# Second-order terms: |phi|^2 / 2 and |phi_U| |eps| / (W cos L), about 0.06 arcsec here.
SECOND_ORDER_TOL = 0.1 * ARCSEC


def test_double_vector_bias_error_is_the_textbook_static_limit():
    nav, t, dtheta, dv = _biased_static(EPS_B, NABLA_B)
    g = np.linalg.norm(earth.gravity_n(LAT, LON, H))
    expected, _, _ = _predicted_floor(nav.C_bn[0], EPS_B, NABLA_B, LAT, g)
    phi = misalignment(nav.C_bn[-1], coarse.double_vector(ImuRecord(t, dtheta, dv), LAT, LON, H).C_bn)
    assert np.abs(expected[2]) > 50 * ARCSEC  # the heading term is the large one
    np.testing.assert_allclose(phi, expected, atol=SECOND_ORDER_TOL)


def test_analytic_bias_error_has_the_svd_orthonormalisation_leak_into_phi_E():
    # Same phi_N, phi_U as TRIAD, but phi_E = (-nabla_N/g + (eps_U - W sinL nabla_U/g)/(W cosL)) / 2.
    nav, t, dtheta, dv = _biased_static(EPS_B, NABLA_B)
    g = np.linalg.norm(earth.gravity_n(LAT, LON, H))
    expected, e, n = _predicted_floor(nav.C_bn[0], EPS_B, NABLA_B, LAT, g)
    W = earth.OMEGA_IE
    expected[0] = 0.5 * (-n[1] / g + (e[2] - W * np.sin(LAT) * n[2] / g) / (W * np.cos(LAT)))
    phi = misalignment(nav.C_bn[-1], coarse.analytic(ImuRecord(t, dtheta, dv), LAT, LON, H).C_bn)
    assert expected[0] > 90 * ARCSEC
    np.testing.assert_allclose(phi, expected, atol=SECOND_ORDER_TOL)


def test_inertial_frame_bias_error_is_the_static_limit_within_the_gyro_drift():
    # i0 fits the whole record, over which the gyro bias turns the attitude by |eps| T.
    nav, t, dtheta, dv = _biased_static(EPS_B, NABLA_B)
    g = np.linalg.norm(earth.gravity_n(LAT, LON, H))
    expected, _, _ = _predicted_floor(nav.C_bn[0], EPS_B, NABLA_B, LAT, g)
    res = coarse.inertial_frame(ImuRecord(t, dtheta, dv), LAT, LON, H)
    drift = np.linalg.norm(EPS_B) * (t[-1] - res.t0)  # 5.3 arcsec
    for C_true, C_est in ((nav.C_bn[0], res.C_bn0), (nav.C_bn[-1], res.C_bn)):
        np.testing.assert_allclose(misalignment(C_true, C_est), expected, atol=drift)


def test_swaying_base_inertial_frame_keeps_the_static_limit_analytic_does_not():
    """1 deg sway per axis (periods 7/5/11 s), 300 s, every constant error of a navigation-
    grade draw: i0 sits on the static limit of the effective biases (scale factor and
    non-orthogonality acting on the Earth rate and gravity) on the swaying base as on the
    still one, to within the gyro drift |eps| T; the analytic method's mean rate holds the
    sway's unfinished cycles (~A / T = 6e-5 rad/s, the size of Omega_ie), so its heading is
    lost."""
    grade = sensors.GRADES["navigation"]
    errors = grade.draw(np.random.default_rng(7))
    attitude = np.radians([2.0, -3.0, 60.0])
    C = euler_to_dcm(*attitude)
    g = np.linalg.norm(earth.gravity_n(LAT, LON, H))
    eps_b, nabla_b = errors.effective_bias(C.T @ earth.omega_ie_n(LAT),
                                           -C.T @ earth.gravity_n(LAT, LON, H))
    floor, _, _ = _predicted_floor(C, eps_b, nabla_b, LAT, g)
    drift = np.linalg.norm(eps_b) * 300.0
    for name, nav in (
        ("static", static_base(LAT, LON, H, attitude, 300.0)),
        ("sway", swaying_base(LAT, LON, H, attitude, 300.0,
                              sway_amplitude=np.radians([1.0, 1.0, 1.0]),
                              sway_period_s=(7.0, 5.0, 11.0), sway_phase=(0.3, 1.0, 2.0))),
    ):
        t, dtheta, dv = increments_from_trajectory(nav)
        dtheta, dv = sensors.corrupt(t, dtheta, dv, errors, grade, None, noise=False)
        imu = ImuRecord(t, dtheta, dv)
        res = coarse.inertial_frame(imu, LAT, LON, H)
        np.testing.assert_allclose(misalignment(nav.C_bn[0], res.C_bn0), floor, atol=drift,
                                   err_msg=name)
        analytic = coarse.analytic(imu, LAT, LON, H)
        heading_error = abs(misalignment(nav.C_bn[-1], analytic.C_bn)[2] - floor[2])
        if name == "static":
            assert heading_error < SECOND_ORDER_TOL + drift
        else:
            assert heading_error > 100 * abs(floor[2])


def test_bad_input_is_rejected_with_a_named_problem():
    nav, (t, dtheta, dv) = _static(LAT, (0.0, 0.0, 30.0), duration_s=10.0)
    imu = ImuRecord(t, dtheta, dv)
    # The record validates itself; the aligners take nothing else.
    for method in METHODS:
        with pytest.raises(TypeError, match="ImuRecord"):
            method((t, dtheta, dv), LAT)
    with pytest.raises(InputError, match="too close to the pole"):
        coarse.double_vector(imu, np.radians(89.5))
    with pytest.raises(InputError, match=r"inside \(-90, 90\)"):
        coarse.analytic(imu, np.radians(90.0))
    with pytest.raises(InputError, match="lon and h must be finite"):
        coarse.inertial_frame(imu, LAT, np.nan)
    for method in METHODS:
        with pytest.raises(InputError, match="record is not static: mean specific force"):
            method(ImuRecord(t, dtheta, 1.2 * dv), LAT)
    spin = dtheta + np.array([0.0, 0.0, np.radians(1.0)]) * 0.01  # 1 deg/s about z
    with pytest.raises(InputError, match="record is not static: mean angular rate"):
        coarse.analytic(ImuRecord(t, spin, dv), LAT)
