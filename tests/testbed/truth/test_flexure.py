"""Flexure models: exact discretisation, stated statistics, exact derivatives."""

import numpy as np
import pytest
from scipy.linalg import expm

from aircraft_scenarios.sensors import Flexure, Vibration
from sinsalign.vibration import BAND_HZ
from sinsalign.gauss_markov import BETA_PER_TAU
from testbed.truth import flexure as fx
from sinsalign.units import ARCMIN


def _autocorr(x, lags):
    x = x - x.mean()
    return np.array([np.mean(x[:len(x) - k] * x[k:]) for k in lags]) / np.var(x)


def _one_over_e_lag(x, dt, max_lag):
    rho = _autocorr(x, np.arange(max_lag))
    k = int(np.argmax(rho < np.exp(-1.0)))
    # linear interpolation between the samples either side of 1/e
    return dt * (k - 1 + (rho[k - 1] - np.exp(-1.0)) / (rho[k - 1] - rho[k]))


def test_gm2_discretisation_is_exact_and_stationary():
    beta, sigma, dt = 3.7, 2e-3, 0.01
    Phi, Qd = fx.gm2_discrete(beta, sigma, dt)
    A = np.array([[0.0, 1.0], [-beta**2, -2.0 * beta]])
    np.testing.assert_allclose(Phi, expm(A * dt), rtol=0, atol=1e-14)
    # closed form of expm(A t) for the repeated eigenvalue
    x0 = np.array([0.3, -1.1])
    np.testing.assert_allclose(fx._homogeneous(beta, x0, np.array([dt]))[0], Phi @ x0,
                               rtol=1e-13)
    # Stationary covariance P = diag(sigma^2, beta^2 sigma^2) (q = 4 beta^3 sigma^2) is
    # invariant: Qd = P - Phi P Phi^T exactly.
    P = np.diag([sigma**2, (beta * sigma) ** 2])
    np.testing.assert_allclose(Qd, P - Phi @ P @ Phi.T, rtol=1e-9, atol=1e-22)


def test_gm2_filtered_drive_equals_the_state_recursion():
    beta, sigma, dt, n = 4.292, 1e-3, 0.0025, 3000
    x = fx._gm2_axis(np.random.default_rng(7), n, dt, beta, sigma)
    rng = np.random.default_rng(7)
    Phi, Qd = fx.gm2_discrete(beta, sigma, dt)
    L = np.linalg.cholesky(Qd)
    state = rng.normal(size=2) * np.array([sigma, beta * sigma])
    u = rng.normal(size=(n, 2)) @ L.T
    ref = np.empty((n, 2))
    for k in range(n):
        ref[k] = state
        state = Phi @ state + u[k]
    # Direct-form IIR with a double pole at exp(-beta dt) = 0.989 amplifies rounding by
    # about 1 / (1 - pole)^2 ~ 1e4: rounding level here is ~1e-12 of the rate's sigma.
    np.testing.assert_allclose(x, ref, rtol=0, atol=1e-11 * sigma * beta)


def test_gm2_statistics_sigma_rate_and_correlation_time():
    dt, n = 0.01, 400_000                       # 4000 s = 8000 correlation times
    sigma = np.array([1.0, 2.0, 0.5]) * ARCMIN
    tau = np.array([0.5, 1.0, 0.3])
    th, thd, thdd = fx.gauss_markov2(np.random.default_rng(3), dt * np.arange(n), sigma, tau)
    beta = BETA_PER_TAU / tau
    # Sampling error of the std over 8000 tau: about 1 %; 3 % is > 3 sigma.
    np.testing.assert_allclose(th.std(axis=0), sigma, rtol=0.03)
    np.testing.assert_allclose(thd.std(axis=0), beta * sigma, rtol=0.03)
    np.testing.assert_allclose(np.abs(th.mean(axis=0)), 0.0, atol=0.05 * sigma.max())
    for i in range(3):
        assert _one_over_e_lag(th[:, i], dt, 300) == pytest.approx(tau[i], rel=0.05)
        lags = np.array([5, 20, 50])
        l = lags * dt
        theory = np.exp(-beta[i] * l) * (1.0 + beta[i] * l)
        np.testing.assert_allclose(_autocorr(th[:, i], lags), theory, atol=0.03)
    np.testing.assert_allclose(thdd, -2 * beta * thd - beta**2 * th, rtol=1e-15)


def test_gm2_is_reproducible_and_zero_sigma_is_zero():
    t = 0.005 * np.arange(1000)
    a = fx.gauss_markov2(np.random.default_rng(11), t, [1e-3, 0, 2e-3], [0.5, 0.5, 0.2])
    b = fx.gauss_markov2(np.random.default_rng(11), t, [1e-3, 0, 2e-3], [0.5, 0.5, 0.2])
    for x, y in zip(a, b):
        assert x.tobytes() == y.tobytes()
    assert np.all(a[0][:, 1] == 0.0) and np.all(a[1][:, 1] == 0.0)


def test_gm2_bad_input_names_the_field():
    t = 0.01 * np.arange(10)
    with pytest.raises(ValueError, match="tau"):
        fx.gauss_markov2(np.random.default_rng(0), t, 1e-3, [0.5, 0.0, 0.5])
    with pytest.raises(ValueError, match="sigma"):
        fx.gauss_markov2(np.random.default_rng(0), t, -1e-3, 0.5)
    with pytest.raises(ValueError, match="t: times must be uniformly"):
        fx.gauss_markov2(np.random.default_rng(0), np.r_[t, 5.0], 1e-3, 0.5)


def test_quasi_static_bending_follows_the_load_factor_exactly():
    t_nodes = 0.01 * np.arange(501)
    n_g = 1.0 + 0.2 * t_nodes - 0.03 * t_nodes**2 + 0.004 * t_nodes**3   # a cubic: exact
    b = np.array([0.0, 1e-3, -2e-4])
    t = 0.0025 * np.arange(2001)
    th, thd, thdd = fx.quasi_static(t_nodes, n_g, b, t)
    n_t = 1.0 + 0.2 * t - 0.03 * t**2 + 0.004 * t**3
    np.testing.assert_allclose(th, np.outer(n_t - 1.0, b), atol=1e-15)
    np.testing.assert_allclose(thd, np.outer(0.2 - 0.06 * t + 0.012 * t**2, b), atol=1e-14)
    np.testing.assert_allclose(thdd, np.outer(-0.06 + 0.024 * t, b), atol=1e-13)
    with pytest.raises(ValueError, match="load_factor_g"):
        fx.quasi_static(t_nodes, n_g[:-1], b, t)


def test_flexure_motion_displacement_is_the_span_factor_of_the_bending():
    t_nodes = 0.005 * np.arange(2001)
    n_g = 1.0 + 0.3 * np.sin(2 * np.pi * 0.2 * t_nodes)
    t = 0.0025 * np.arange(4001)
    r = np.array([5.0, 0.5, -0.2])
    flex = Flexure(bending_rad_per_g=(1e-4, 1e-3, 0.0), sigma_arcmin=(1, 2, 1), tau_s=0.5)
    quiet = Vibration(modes=(), broadband_accel_rms_mps2=0.0)
    m = fx.flexure_motion(t, t_nodes, n_g, r, flex, quiet.to_si(), np.random.default_rng(1),
                          np.random.default_rng(2))
    np.testing.assert_allclose(m.d, fx.SPAN_FACTOR * np.cross(m.theta, r), atol=1e-15)
    np.testing.assert_allclose(m.d_dot, fx.SPAN_FACTOR * np.cross(m.theta_dot, r), atol=1e-15)
    qs = fx.quasi_static(t_nodes, n_g, flex.bending_rad_per_g, t)
    gm = fx.gauss_markov2(np.random.default_rng(1), t, np.array(flex.sigma_arcmin) * ARCMIN,
                          flex.tau_s)
    np.testing.assert_allclose(m.theta, qs[0] + gm[0], atol=1e-16)
    # same seeds, same bytes
    m2 = fx.flexure_motion(t, t_nodes, n_g, r, flex, Vibration().to_si(), np.random.default_rng(1),
                           np.random.default_rng(2))
    m3 = fx.flexure_motion(t, t_nodes, n_g, r, flex, Vibration().to_si(), np.random.default_rng(1),
                           np.random.default_rng(2))
    assert m2.theta.tobytes() == m3.theta.tobytes() and m2.d.tobytes() == m3.d.tobytes()
    assert Vibration().to_si().max_freq_hz == BAND_HZ[1]
    assert quiet.to_si().max_freq_hz == 0.0 and quiet.to_si().is_empty
