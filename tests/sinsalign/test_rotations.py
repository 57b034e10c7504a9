"""The attitude convention of sinsalign.rotations (conventions: docs/conventions.md):
C_bn = Rz(yaw) Rx(pitch) Ry(roll), its extraction formulas, the signs, and phi."""

import numpy as np
import pytest

from sinsalign.rotations import (apply_misalignment, dcm_to_euler, dcm_to_rotvec, euler_to_dcm,
                                 misalignment, orthonormalize, rotvec_to_dcm, skew, wrap_pi)
from sinsalign.units import ARCSEC, DEG

ANGLES = np.radians([-170.0, -135.0, -90.0, -45.0, -10.0, 0.0, 10.0, 45.0, 90.0, 135.0, 170.0,
                     180.0])


def Rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def Ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def Rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("angle", ANGLES)
def test_pitch_alone_is_the_closed_form_rotation_about_x(angle):
    np.testing.assert_allclose(euler_to_dcm(angle, 0.0, 0.0), Rx(angle), atol=1e-15)


@pytest.mark.parametrize("angle", ANGLES)
def test_roll_alone_is_the_closed_form_rotation_about_y(angle):
    np.testing.assert_allclose(euler_to_dcm(0.0, angle, 0.0), Ry(angle), atol=1e-15)


@pytest.mark.parametrize("angle", ANGLES)
def test_yaw_alone_is_the_closed_form_rotation_about_z(angle):
    np.testing.assert_allclose(euler_to_dcm(0.0, 0.0, angle), Rz(angle), atol=1e-15)


def test_dcm_is_Rz_Rx_Ry_in_that_order():
    p, r, y = 0.1, -0.2, 0.3
    np.testing.assert_allclose(euler_to_dcm(p, r, y), Rz(y) @ Rx(p) @ Ry(r), atol=1e-15)
    # Not the other orders: the test would not tell them apart with commuting angles.
    assert not np.allclose(euler_to_dcm(p, r, y), Rz(y) @ Ry(r) @ Rx(p), atol=1e-6)


def test_extraction_formulas_read_the_named_elements():
    """pitch = asin(T32), roll = atan2(-T31, T33), yaw = atan2(-T12, T22)."""
    T = euler_to_dcm(0.3, -1.1, 2.4)
    pitch, roll, yaw = dcm_to_euler(T)
    assert pitch == pytest.approx(np.arcsin(T[2, 1]), abs=1e-15)
    assert roll == pytest.approx(np.arctan2(-T[2, 0], T[2, 2]), abs=1e-15)
    assert yaw == pytest.approx(np.arctan2(-T[0, 1], T[1, 1]), abs=1e-15)
    np.testing.assert_allclose((pitch, roll, yaw), (0.3, -1.1, 2.4), atol=1e-14)


def test_round_trip_over_all_quadrants_of_roll_and_yaw():
    pitch = np.radians(np.linspace(-89.0, 89.0, 9))
    P, R, Y = np.meshgrid(pitch, ANGLES[:-1], ANGLES[:-1], indexing="ij")
    p2, r2, y2 = dcm_to_euler(euler_to_dcm(P, R, Y))
    np.testing.assert_allclose(p2, P, atol=1e-12)
    np.testing.assert_allclose(r2, R, atol=1e-12)   # ANGLES[:-1] are inside (-pi, pi)
    np.testing.assert_allclose(y2, Y, atol=1e-12)


def test_round_trip_of_random_attitudes_returns_the_same_matrix():
    rng = np.random.default_rng(1)
    pitch = rng.uniform(-np.pi / 2, np.pi / 2, 500)
    roll = rng.uniform(-np.pi, np.pi, 500)
    yaw = rng.uniform(-np.pi, np.pi, 500)
    C = euler_to_dcm(pitch, roll, yaw)
    np.testing.assert_allclose(euler_to_dcm(*dcm_to_euler(C)), C, atol=1e-12)


def test_angles_at_half_turn_come_back_in_minus_pi_to_pi():
    p2, r2, y2 = dcm_to_euler(euler_to_dcm(0.2, np.pi, np.pi))
    assert p2 == pytest.approx(0.2, abs=1e-14)
    assert abs(r2) == pytest.approx(np.pi, abs=1e-14) and abs(y2) == pytest.approx(np.pi, abs=1e-14)


@pytest.mark.parametrize("offset_deg", [1e-3, 1e-2, 0.1, 1.0])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_near_gimbal_lock_the_matrix_survives_the_round_trip(offset_deg, sign):
    """At pitch -> +-90 deg roll and yaw share one axis and the formulas become
    ill-conditioned: asin(T32) turns a rounding e of T32 into e / cos(pitch), and roll, yaw
    read elements of size cos(pitch). Errors stay within a few eps / cos(pitch)."""
    pitch = sign * (np.pi / 2 - offset_deg * DEG)
    C = euler_to_dcm(pitch, 0.7, -2.1)
    p2, r2, y2 = dcm_to_euler(C)
    tol = 8 * np.finfo(float).eps / np.cos(pitch)
    np.testing.assert_allclose(euler_to_dcm(p2, r2, y2), C, atol=tol)
    assert p2 == pytest.approx(pitch, abs=tol)
    assert r2 == pytest.approx(0.7, abs=tol)
    assert y2 == pytest.approx(-2.1, abs=tol)


def test_at_gimbal_lock_only_pitch_is_defined():
    """At pitch = 90 deg the four elements roll and yaw are read from vanish: the formulas
    give pitch (to the square root of rounding, asin's slope being infinite at 1) and no
    roll or yaw."""
    C = euler_to_dcm(np.pi / 2, 0.4, 0.9)
    np.testing.assert_allclose(C[[2, 2, 0, 1], [0, 2, 1, 1]], 0.0, atol=2 * np.finfo(float).eps)
    assert dcm_to_euler(C)[0] == pytest.approx(np.pi / 2, abs=np.sqrt(np.finfo(float).eps))


def test_pitch_extraction_clips_rounding_above_one():
    C = euler_to_dcm(np.pi / 2, 0.0, 0.0)
    C[2, 1] = 1.0 + 1e-15
    assert dcm_to_euler(C)[0] == np.pi / 2


def test_sign_conventions_nose_up_right_wing_down_yaw_west():
    # Positive pitch lifts the nose (forward axis y gets a positive Up component).
    assert euler_to_dcm(0.1, 0.0, 0.0)[2, 1] == pytest.approx(np.sin(0.1))
    # Positive roll about the forward axis lowers the right wing (x gets a negative Up component).
    assert euler_to_dcm(0.0, 0.1, 0.0)[2, 0] == pytest.approx(-np.sin(0.1))
    # Positive yaw turns the nose from North towards West.
    assert euler_to_dcm(0.0, 0.0, 0.1)[0, 1] == pytest.approx(-np.sin(0.1))


def test_misalignment_phi_convention():
    C = euler_to_dcm(0.05, -0.1, 1.0)
    phi = np.array([10.0, -20.0, 30.0]) * ARCSEC
    C_est = apply_misalignment(C, phi)
    np.testing.assert_allclose(misalignment(C, C_est), phi, atol=1e-15)
    # C_est = exp(-[phi x]) C exactly, and (I - [phi x]) C to first order.
    np.testing.assert_allclose(C_est, rotvec_to_dcm(-phi) @ C, atol=1e-15)
    np.testing.assert_allclose(C_est, (np.eye(3) - skew(phi)) @ C, atol=1e-8)


@pytest.mark.parametrize("pitch, roll", [(0.0, 0.0), (0.1, -0.2)])
def test_a_larger_estimated_yaw_gives_negative_phi_U(pitch, roll):
    """An estimated yaw larger than the truth by d gives phi_U = -d (level: exactly the Up
    axis; tilted: phi is -d about the n-frame Up axis all the same, yaw being about n-Up)."""
    d = 1e-4
    C_true = euler_to_dcm(pitch, roll, 1.0)
    phi = misalignment(C_true, euler_to_dcm(pitch, roll, 1.0 + d))
    np.testing.assert_allclose(phi, [0.0, 0.0, -d], atol=1e-15)


def test_larger_estimated_pitch_of_a_north_heading_gives_negative_phi_E():
    d = 1e-4
    phi = misalignment(euler_to_dcm(0.0, 0.0, 0.0), euler_to_dcm(d, 0.0, 0.0))
    np.testing.assert_allclose(phi, [-d, 0.0, 0.0], atol=1e-15)


def test_rotation_vector_exponential_and_logarithm_are_inverse():
    rng = np.random.default_rng(4)
    v = rng.normal(size=(50, 3))
    v *= (np.pi - 1e-3) * rng.uniform(0.0, 1.0, (50, 1)) / np.linalg.norm(v, axis=1, keepdims=True)
    np.testing.assert_allclose(dcm_to_rotvec(rotvec_to_dcm(v)), v, atol=1e-12)


def test_skew_is_the_cross_product():
    a, b = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.7, -1.1])
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b), atol=1e-15)


def test_orthonormalize_restores_rotation():
    C = euler_to_dcm(0.3, 0.2, 0.1) + 1e-3 * np.random.default_rng(0).normal(size=(3, 3))
    R = orthonormalize(C)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0)


def test_wrap_pi_takes_angles_into_the_half_open_circle():
    a = np.array([np.pi, -np.pi, 3 * np.pi + 0.1, -0.1, 2 * np.pi - 1e-9])
    w = wrap_pi(a)
    np.testing.assert_allclose(w, [-np.pi, -np.pi, -np.pi + 0.1, -0.1, -1e-9], atol=1e-12)
    assert np.all((w >= -np.pi) & (w < np.pi))
