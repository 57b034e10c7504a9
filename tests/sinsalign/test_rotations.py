"""DESIGN.md attitude conventions: Euler <-> DCM, signs of pitch/roll/yaw and phi."""

import numpy as np
import pytest

from sinsalign.units import ARCSEC
from sinsalign.rotations import (apply_misalignment, dcm_to_euler, euler_to_dcm, misalignment,
    orthonormalize, skew)


def test_euler_dcm_round_trip():
    rng = np.random.default_rng(1)
    pitch = rng.uniform(-1.5, 1.5, 500)
    roll = rng.uniform(-np.pi, np.pi, 500)
    yaw = rng.uniform(-np.pi, np.pi, 500)
    p2, r2, y2 = dcm_to_euler(euler_to_dcm(pitch, roll, yaw))
    np.testing.assert_allclose(p2, pitch, atol=1e-12)
    np.testing.assert_allclose(np.sin(r2 - roll), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.sin(y2 - yaw), 0.0, atol=1e-12)


def test_dcm_is_Rz_Rx_Ry():
    p, r, y = 0.1, -0.2, 0.3
    Rx = np.array([[1, 0, 0], [0, np.cos(p), -np.sin(p)], [0, np.sin(p), np.cos(p)]])
    Ry = np.array([[np.cos(r), 0, np.sin(r)], [0, 1, 0], [-np.sin(r), 0, np.cos(r)]])
    Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    np.testing.assert_allclose(euler_to_dcm(p, r, y), Rz @ Rx @ Ry, atol=1e-15)


def test_sign_conventions_nose_up_right_wing_down_yaw_west():
    # Positive pitch lifts the nose (forward axis y gets a positive Up component).
    assert euler_to_dcm(0.1, 0.0, 0.0)[:, 1][2] > 0
    # Positive roll about the forward axis lowers the right wing (x gets a negative Up component).
    assert euler_to_dcm(0.0, 0.1, 0.0)[:, 0][2] < 0
    # Positive yaw turns the nose from North towards West.
    assert euler_to_dcm(0.0, 0.0, 0.1)[:, 1][0] < 0


def test_misalignment_phi_convention():
    C = euler_to_dcm(0.05, -0.1, 1.0)
    phi = np.array([10.0, -20.0, 30.0]) * ARCSEC
    C_est = apply_misalignment(C, phi)
    np.testing.assert_allclose(misalignment(C, C_est), phi, atol=1e-15)
    # First order: C_est = (I - [phi x]) C.
    np.testing.assert_allclose(C_est, (np.eye(3) - skew(phi)) @ C, atol=1e-8)
    # An estimated yaw larger than the truth by d gives phi_U = -d.
    d = 1e-4
    C_est = euler_to_dcm(0.0, 0.0, 1.0 + d)
    assert misalignment(euler_to_dcm(0.0, 0.0, 1.0), C_est)[2] == pytest.approx(-d, rel=1e-6)


def test_orthonormalize_restores_rotation():
    C = euler_to_dcm(0.3, 0.2, 0.1) + 1e-3 * np.random.default_rng(0).normal(size=(3, 3))
    R = orthonormalize(C)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0)
