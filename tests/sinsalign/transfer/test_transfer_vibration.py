"""Flexure acceleration and vibration in the R of acceleration / angular-rate matching.

The window variances of the vibration and of the second-order Gauss-Markov flexure
against simulation and their limits; and, on a JSBSim wing-rock flight (737, 60 s, light
flexure preset, lever arm 5 m, nominal vibration: 12 Hz mode 0.2 m/s^2 / 5", broadband
0.05 m/s^2; tactical slave, 0.1 s averaged, flexure as noise, 20 seeds), that the filter
with these terms in R is not over-confident: its errors inside 3 sigma, its NIS and NEES
not above the chi-square 95 % band of an honest filter.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chi2

from sinsalign.gauss_markov import BETA_PER_TAU
from sinsalign.transfer.states import MU
from sinsalign.vibration import Vibration, VibrationMode
from sinsalign.transfer.noise import gm2_accel_projection, gm2_rate_increment_var
from sinsalign.units import ARCMIN, ARCSEC
from testbed.truth.flexure import gauss_markov2

N_SEEDS = 20


def _window_mean_cos(a, f, phase, t_end, T):
    """Exact mean over (t_end - T, t_end] of ``a cos(2 pi f t + phase)``."""
    w = 2 * np.pi * f
    return a * (np.sin(w * t_end + phase) - np.sin(w * (t_end - T) + phase)) / (w * T)


@pytest.mark.parametrize("T", [0.01, 0.1, 0.37])
def test_vibration_window_variance_matches_random_phase_monte_carlo(T):
    rng = np.random.default_rng(1)
    vib = Vibration((VibrationMode(12.0, 0.2, 5 * ARCSEC), VibrationMode(23.0, 1.0)),
                    broadband_accel_rms_mps2=0.05, band_hz=(5.0, 30.0))
    n, k = 20000, 32
    f_bb = rng.uniform(5.0, 30.0, (n, k))
    y = sum(_window_mean_cos(a, f, rng.uniform(0, 2 * np.pi, n), 0.0, T)
            for a, f in ((0.2, 12.0), (1.0, 23.0)))
    y = y + _window_mean_cos(0.05 * np.sqrt(2.0 / k), f_bb,
                             rng.uniform(0, 2 * np.pi, (n, k)), 0.0, T).sum(axis=1)
    assert np.var(y) == pytest.approx(vib.accel_var(np.array([T]))[0], rel=0.05)


def test_vibration_sampled_angle_is_not_reduced_and_rate_is_angle_times_omega():
    vib = Vibration((VibrationMode(12.0, 0.0, 5 * ARCSEC),))
    one = vib.angle_var(np.array([1]), np.array([0.01]))[0]
    assert one == pytest.approx(0.5 * (5 * ARCSEC) ** 2)
    rate = vib.rate_var(np.array([1e-6]))[0]
    assert rate == pytest.approx(0.5 * (2 * np.pi * 12.0 * 5 * ARCSEC) ** 2, rel=1e-6)


def test_vibration_rejects_bad_values():
    with pytest.raises(ValueError):
        Vibration((VibrationMode(-1.0, 0.1),))
    with pytest.raises(ValueError):
        Vibration(broadband_accel_rms_mps2=-1.0)


def test_gm2_rate_increment_var_matches_simulation():
    sigma, tau, T, h = np.full(3, 2.5 * ARCMIN), np.full(3, 0.5), 0.1, 0.001
    beta = BETA_PER_TAU / tau
    t = np.arange(0, 4000.0, h)
    _, theta_dot, _ = gauss_markov2(np.random.default_rng(2), t, sigma, tau)
    n = int(round(T / h))
    y = (theta_dot[n:] - theta_dot[:-n]) / T
    want = gm2_rate_increment_var(sigma, beta, np.array([T]))[0]
    assert np.var(y, axis=0) == pytest.approx(want, rel=0.05)


def test_gm2_accel_projection_limits_and_residual():
    sigma, beta = np.full(3, 1e-3), np.full(3, 4.0)
    a_th, a_rate, var_nu = gm2_accel_projection(sigma, beta, np.array([1e-5, 0.1, 10.0]))
    # Short windows: -beta^2 on theta, +2 beta on the rate (conditioned on the end).
    assert a_th[0] == pytest.approx(-beta**2, rel=1e-3)
    assert a_rate[0] == pytest.approx(2 * beta, rel=1e-3)
    full = gm2_rate_increment_var(sigma, beta, np.array([1e-5, 0.1, 10.0]))
    assert np.all(var_nu >= 0) and np.all(var_nu < full)


# --- Monte-Carlo on a JSBSim flight -------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("scheme", ["acceleration", "angular-rate"])
def test_light_flexure_nominal_vibration_matching_is_honest(scheme):
    from aircraft_scenarios import apply_overrides, load_scenario
    from testbed.flight.simulate import fly_truth
    from testbed.synth.run import synthesize_run
    from testbed.campaigns.kinds.base import toml_literal
    from testbed.campaigns.kinds.transfer import FLEXURE_PRESETS, VIBRATION_PRESETS
    from testbed.commands.transfer import run_transfer
    from testbed.commands.transfer_inputs import inputs_from_products

    spec = apply_overrides(load_scenario("wing-rock"), ["duration_s=60.0"])
    df = fly_truth(spec)
    sensors = [f"sensors.flexure={toml_literal(FLEXURE_PRESETS['light'])}",
               f"sensors.vibration={toml_literal(VIBRATION_PRESETS['nominal'])}",
               "sensors.lever_arm_m=[5.0,0.0,0.0]"]
    inside, nis, nees = [], [], []
    for seed in range(N_SEEDS):
        s = apply_overrides(spec, sensors + [f"sensors.seed={seed}"])
        inputs = inputs_from_products(synthesize_run(s, df), s)
        assert inputs.vibration is not None
        r = run_transfer(inputs, scheme, 0.1, flexure_handling="noise")
        inside.append(np.abs(r.mu_error[-1]) <= 3 * r.sigma_mu[-1])
        nis.append(r.nis)
        nees.append(r.mu_error[-1] @ np.linalg.solve(r.P[MU, MU], r.mu_error[-1]))
    assert np.all(np.mean(inside, axis=0) >= 0.95)
    # An honest filter's NIS sum is chi-square with 3 dof per step (3 rows), its final NEES
    # sum chi-square with 3 per run. The flexure enters R as white-equivalent noise, which
    # bounds its effect from above, so the filter may be pessimistic: only the upper side of
    # the 95 % band (not over-confident) is a property of the model.
    dof = 3 * sum(len(v) for v in nis)
    assert np.sum(np.concatenate(nis)) <= chi2.ppf(0.975, dof)
    assert np.sum(nees) <= chi2.ppf(0.975, 3 * N_SEEDS), np.sum(nees) / (3 * N_SEEDS)
