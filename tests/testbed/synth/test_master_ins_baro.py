"""The master INS's baro-inertial vertical channel: closed-form responses of the loop, the
baro error model's statistics, and the aided master on a synthetic flight."""

import math

import numpy as np
import pytest
from scipy.linalg import expm

from aircraft_scenarios import load_scenario
from sinsalign import earth
from sinsalign.strapdown import NavSolution
from sinsalign.units import G0
from testbed.synth import run
from testbed.synth.master_ins import BARO, BaroAiding, baro_aided, baro_heights, nav_errors

W2 = 2.0 * G0 / earth.A          # free vertical channel: d2(dh)/dt2 = W2 dh + b
H0 = 3000.0


def _level(t, dh=None, dv=None):
    """A NavSolution at rest at H0 (plus height / up-velocity errors dh, dv)."""
    n = len(t)
    v = np.zeros((n, 3))
    if dv is not None:
        v[:, 2] = dv
    return NavSolution(t, np.full(n, math.radians(45.0)), np.full(n, math.radians(10.0)),
                       np.full(n, H0) + (0.0 if dh is None else dh), v,
                       np.broadcast_to(np.eye(3), (n, 3, 3)))


def _aided_errors(free_dh, free_dv, t, h_b, aiding=BARO):
    """Height and up-velocity errors of the aided solution of a free one with these errors."""
    truth = _level(t)
    t_b = baro_heights(truth, None, aiding, errors=False)[0]
    nav = baro_aided(_level(t, free_dh, free_dv), t_b, h_b(t_b), aiding)
    return nav.h - H0, nav.v_n[:, 2]


def test_accelerometer_bias_gives_the_triple_pole_response():
    """Bias b: free error (b / w^2)(cosh w t - 1) grows; aided error b t^2 exp(-p t) / 2."""
    b, p = 5e-4, 1.0 / BARO.time_constant_s
    t = np.arange(0.0, 1200.0, 0.01)
    w = math.sqrt(W2)
    dh, dv = _aided_errors(b / W2 * (np.cosh(w * t) - 1), b / w * np.sinh(w * t), t,
                           lambda t_b: np.full(len(t_b), H0))
    peak = 2 * b / (math.e * p) ** 2                                   # 0.33 m at t = 2 / p
    assert np.max(np.abs(dh - b * t**2 * np.exp(-p * t) / 2)) < 0.01 * peak
    assert np.max(np.abs(dv - b * (t + p * t**2) * np.exp(-p * t))) < 0.01 * 0.84 * b / p
    assert abs(dh[-1]) < 1e-3 and abs(dv[-1]) < 1e-4                    # no steady error


def test_baro_bias_passes_to_the_height_not_the_velocity():
    t = np.arange(0.0, 1500.0, 0.01)
    dh, dv = _aided_errors(None, None, t, lambda t_b: np.full(len(t_b), H0 + 7.0))
    assert dh[-1] == pytest.approx(7.0, abs=0.01) and abs(dv[-1]) < 1e-4


def test_iir_filters_match_the_loop_recursion_over_a_long_record():
    """The IIR cascade is the loop's state recursion to rounding over a 3000 s record."""
    a = BaroAiding()
    k1, k2, k3 = a.gains()
    A = np.array([[-k1, 1.0, 0.0], [W2 - k2, 0.0, -1.0], [k3, 0.0, 0.0]])
    B = np.array([-k1, -k2, k3])
    dt = 1.0 / a.rate_hz
    # first-order hold: with Phi = e^(A dt), G1 = int_0^dt e^(A s) ds B and
    # G2 = int_0^dt e^(A s) (dt - s) / dt ds B, x[k+1] = Phi x[k] + (G1 - G2) u[k] + G2 u[k+1]
    # (u linear over the interval), from the augmented exponential of [[A, B, 0], [0, 0, I/dt]]
    M = np.zeros((5, 5))
    M[:3, :3], M[:3, 3], M[3, 4] = A * dt, B * dt, 1.0
    E = expm(M)
    Phi, G1, G2 = E[:3, :3], E[:3, 3], E[:3, 4]
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 3000.0 + dt / 2, dt)
    u = np.cumsum(rng.standard_normal(len(t))) * 0.05 + 3.0
    x, xs = np.zeros(3), [np.zeros(3)]
    for k in range(len(u) - 1):
        x = Phi @ x + (G1 - G2) * u[k] + G2 * u[k + 1]
        xs.append(x)
    xs = np.array(xs)
    nav = baro_aided(_level(t, u), t, np.full(len(t), H0), a)
    assert np.max(np.abs(nav.h - H0 - u - xs[:, 0])) < 1e-9 * np.max(np.abs(xs[:, 0]))
    assert np.max(np.abs(nav.v_n[:, 2] - xs[:, 1])) < 1e-9 * np.max(np.abs(xs[:, 1]))


def test_baro_error_statistics_match_the_integrated_gauss_markov_rate():
    """Height error at T: var = 2 s^2 tau^2 (T / tau - 1 + exp(-T / tau)) + noise^2."""
    a, T = BARO, 600.0
    truth = _level(np.array([0.0, T]))
    rng = np.random.default_rng(11)
    e = np.array([baro_heights(truth, rng, a)[1][-1] - H0 for _ in range(2000)])
    x = T / a.rate_tau_s
    sigma = math.sqrt(2 * a.rate_sigma_mps**2 * a.rate_tau_s**2 * (x - 1 + math.exp(-x))
                      + a.noise_m**2)                                    # 5.7 m
    # 2000 draws: the sample std is within 3 sigma = 4.7 % of the truth's
    assert np.std(e) == pytest.approx(sigma, rel=0.05) and abs(np.mean(e)) < 3 * sigma / 44
    t_b, h_b = baro_heights(truth, rng, a)
    assert t_b[1] - t_b[0] == pytest.approx(0.1) and abs(h_b[0] - H0) < 5 * a.noise_m


def test_aided_master_on_a_flight_keeps_its_vertical_channel():
    flight = run.synthetic_flight(duration_s=120.0, rate_hz=200.0, rock_deg=20.0)
    p = run.synthesize_run(load_scenario("wing-rock"), flight)
    e = nav_errors(p.nav_master, p.truth_master)
    # baro noise 0.3 m through the loop and a navigation-grade accelerometer: centimetres
    assert np.abs(e["velocity_mps"][:, 2]).max() < 0.05
    assert np.abs(e["position_m"][:, 2]).max() < 3.0
    assert BARO.to_dict()["k3_per_s3"] == pytest.approx(8e-6)
