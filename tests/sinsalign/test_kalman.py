"""Kalman machinery: discretisation against Van Loan and closed forms, Joseph update, NEES."""

import numpy as np
import pytest
from scipy.stats import chi2

from sinsalign import kalman
from sinsalign.errormodel import static_F
from sinsalign.rotations import euler_to_dcm

LAT = np.radians(34.0)
# Navigation-grade noise PSDs on [dv, phi, eps, nabla] (VRW, ARW, bias drifts).
GQG_NAV = np.diag(np.repeat([9.8e-5, 2.9e-7, 5.6e-10, 2.8e-6], 3) ** 2)


def _close_normalised(Q1, Q2, rtol):
    """Q1 == Q2 entry-wise relative to sqrt(Q_ii Q_jj) (the entries span 1e-22 .. 1e-8)."""
    d = np.sqrt(np.einsum("...ii->...i", Q2))
    scale = d[..., :, None] * d[..., None, :]
    return np.max(np.abs(Q1 - Q2) / scale) < rtol


def test_double_integrator_closed_form():
    # x = [position, velocity], white acceleration of PSD q:
    # Phi = [[1, T], [0, 1]], Q = q [[T^3/3, T^2/2], [T^2/2, T]] exactly.
    F = np.array([[0.0, 1.0], [0.0, 0.0]])
    q, T = 0.3, 0.7
    Phi_ref = np.array([[1.0, T], [0.0, 1.0]])
    Q_ref = q * np.array([[T**3 / 3, T**2 / 2], [T**2 / 2, T]])
    for method in (kalman.van_loan, kalman.discretize):
        Phi, Q = method(F, np.diag([0.0, q]), T)
        np.testing.assert_allclose(Phi, Phi_ref, rtol=0, atol=1e-15)
        np.testing.assert_allclose(Q, Q_ref, rtol=1e-13, atol=0)


@pytest.mark.parametrize("T", [0.01, 0.1, 1.0, 2.0])
def test_notes_series_matches_van_loan_on_the_static_alignment_model(T):
    C_bn = euler_to_dcm(np.radians(1.0), np.radians(-2.0), np.radians(30.0))
    F = static_F(LAT, C_bn)
    Phi_s, Q_s = kalman.discretize(F, GQG_NAV, T)
    Phi_v, Q_v = kalman.van_loan(F, GQG_NAV, T)
    assert np.max(np.abs(Phi_s - Phi_v)) < 1e-13 * max(1.0, np.max(np.abs(Phi_v)))
    assert _close_normalised(Q_s, Q_v, 1e-11)


def test_batched_discretisation_equals_one_at_a_time_with_per_step_periods():
    rng = np.random.default_rng(0)
    C_bn = euler_to_dcm(*rng.uniform(-np.pi, np.pi, (3, 50)))
    F = static_F(LAT, C_bn)
    T = rng.uniform(0.01, 1.0, 50)
    Phi_b, Q_b = kalman.discretize(F, GQG_NAV, T)
    Phi_v, Q_v = kalman.van_loan(F, GQG_NAV, T)
    for k in (0, 17, 49):
        Phi_1, Q_1 = kalman.van_loan(F[k], GQG_NAV, T[k])
        np.testing.assert_allclose(Phi_b[k], Phi_1, rtol=0, atol=1e-13)
        np.testing.assert_allclose(Phi_v[k], Phi_1, rtol=0, atol=1e-13)
        assert _close_normalised(Q_b[k], Q_1, 1e-11)
        assert _close_normalised(Q_v[k], Q_1, 1e-11)


def test_series_refuses_a_period_too_long_for_it():
    with pytest.raises(ValueError, match="van_loan"):
        kalman.discretize(np.array([[-50.0]]), np.array([[1.0]]), 10.0, max_terms=20)


@pytest.mark.parametrize("bad", [
    dict(F=np.zeros((2, 3)), GQG=np.zeros((2, 2)), T=0.1),
    dict(F=np.zeros((2, 2)), GQG=np.zeros((3, 3)), T=0.1),
    dict(F=np.zeros((2, 2)), GQG=np.zeros((2, 2)), T=0.0),
    dict(F=np.full((2, 2), np.nan), GQG=np.zeros((2, 2)), T=0.1),
])
def test_discretisation_rejects_bad_input(bad):
    for method in (kalman.van_loan, kalman.discretize):
        with pytest.raises(ValueError):
            method(**bad)


def test_scalar_update_closed_form():
    # Prior N(0, 1), z = 1 with R = 1: posterior N(0.5, 0.5); NIS = 1^2 / 2.
    x, P, inn = kalman.update(np.zeros(1), np.eye(1), np.ones(1), np.eye(1), np.eye(1))
    assert x[0] == pytest.approx(0.5, abs=1e-15)
    assert P[0, 0] == pytest.approx(0.5, abs=1e-15)
    assert inn.nis == pytest.approx(0.5, abs=1e-15)
    assert inn.y[0] == 1.0 and inn.S[0, 0] == 2.0


def test_joseph_update_equals_the_textbook_form_with_the_optimal_gain():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(12, 12))
    P = A @ A.T + np.eye(12)
    H = rng.normal(size=(3, 12))
    R = np.diag([0.1, 0.2, 0.3])
    z, x = rng.normal(size=3), rng.normal(size=12)
    x1, P1, _ = kalman.update(x, P, z, H, R)
    K = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
    np.testing.assert_allclose(x1, x + K @ (z - H @ x), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(P1, (np.eye(12) - K @ H) @ P, rtol=0, atol=1e-11 * np.max(P))
    assert np.array_equal(P1, P1.T)
    assert np.min(np.linalg.eigvalsh(P1)) > 0


def test_predict_keeps_P_exactly_symmetric():
    rng = np.random.default_rng(2)
    Phi = np.eye(5) + 0.1 * rng.normal(size=(5, 5))
    A = rng.normal(size=(5, 5))
    x, P = kalman.predict(np.ones(5), A @ A.T, Phi, 0.01 * np.eye(5))
    assert np.array_equal(P, P.T)
    np.testing.assert_allclose(x, Phi @ np.ones(5), rtol=1e-15)


def test_constant_velocity_tracker_is_honest_nees_and_nis():
    # 200 seeded runs of a 1-D constant-velocity target, position measured:
    # the average NEES must be the state dimension (2) and the average NIS
    # the measurement dimension (1) within their chi-square sampling error.
    rng = np.random.default_rng(3)
    T, q, r = 0.1, 0.5, 0.2
    Phi, Q = kalman.discretize(np.array([[0.0, 1.0], [0.0, 0.0]]), np.diag([0.0, q]), T)
    L = np.linalg.cholesky(Q)
    H, R = np.array([[1.0, 0.0]]), np.array([[r]])
    runs, steps = 200, 100
    nees, nis = np.empty(runs), np.empty(runs)
    for i in range(runs):
        P0 = np.diag([1.0, 0.5])
        x_true = rng.normal(size=2) * np.sqrt(np.diag(P0))
        kf = kalman.KalmanFilter(np.zeros(2), P0)
        s = 0.0
        for _ in range(steps):
            x_true = Phi @ x_true + L @ rng.normal(size=2)
            kf.predict(Phi, Q)
            s += kf.update(H @ x_true + rng.normal(0.0, np.sqrt(r), 1), H, R).nis
        e = x_true - kf.x
        nees[i] = e @ np.linalg.solve(kf.P, e)
        nis[i] = s / steps
    # The NEES sum of 200 runs is chi2(400), the NIS sum of 20000 steps chi2(20000): each
    # inside its 95 % band.
    lo, hi = chi2.ppf([0.025, 0.975], 2 * runs)
    assert lo <= nees.sum() <= hi, nees.mean()
    lo, hi = chi2.ppf([0.025, 0.975], runs * steps)
    assert lo <= steps * nis.sum() <= hi, nis.mean()
    assert np.allclose(kf.sigma, np.sqrt(np.diag(kf.P)))


def test_kalman_filter_rejects_bad_prior():
    with pytest.raises(ValueError):
        kalman.KalmanFilter(np.zeros(2), np.eye(3))
    with pytest.raises(ValueError):
        kalman.KalmanFilter(np.zeros(2), np.array([[1.0, 0.5], [0.0, 1.0]]))
    with pytest.raises(ValueError):
        kalman.KalmanFilter(np.array([np.nan, 0.0]), np.eye(2))


def test_scaling_and_squaring_matches_van_loan_where_the_plain_series_cannot_converge():
    # |F T| = 40: the series alone needs far more than max_terms terms.
    rng = np.random.default_rng(4)
    F = rng.normal(0.0, 4.0, (3, 6, 6))
    A = rng.normal(size=(6, 6))
    GQG = A @ A.T
    with pytest.raises(ValueError, match="did not converge"):
        kalman.discretize(F, GQG, 2.0)
    Phi, Q = kalman.discretize(F, GQG, 2.0, max_norm=0.5)
    Phi_v, Q_v = kalman.van_loan(F, GQG, 2.0)
    np.testing.assert_allclose(Phi, Phi_v, rtol=0, atol=1e-9 * np.max(np.abs(Phi_v)))
    np.testing.assert_allclose(Q, Q_v, rtol=0, atol=1e-9 * np.max(np.abs(Q_v)))
    # Small |F T|: no squaring, the plain series exactly.
    small = kalman.discretize(F * 1e-3, GQG, 0.1, max_norm=0.5)
    for a, b in zip(small, kalman.discretize(F * 1e-3, GQG, 0.1)):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("max_norm", [None, 0.05])
def test_constant_states_are_discretised_as_van_loan_does(max_norm):
    # States 4..6 have no dynamics and no noise (like the transfer filter's scale and mu
    # states) but drive the others: the series then runs on the dynamic block alone.
    rng = np.random.default_rng(7)
    F = rng.normal(0.0, 0.5, (4, 7, 7))
    F[:, 4:, :] = 0.0
    A = rng.normal(size=(4, 4))
    GQG = np.zeros((7, 7))
    GQG[:4, :4] = A @ A.T
    Phi, Q = kalman.discretize(F, GQG, 0.3, max_norm=max_norm)
    Phi_v, Q_v = kalman.van_loan(F, GQG, 0.3)
    np.testing.assert_allclose(Phi, Phi_v, rtol=0, atol=1e-13)
    np.testing.assert_allclose(Q, Q_v, rtol=0, atol=1e-13 * np.max(np.abs(Q_v)))
    assert np.array_equal(Phi[:, 4:, 4:], np.broadcast_to(np.eye(3), (4, 3, 3)))
