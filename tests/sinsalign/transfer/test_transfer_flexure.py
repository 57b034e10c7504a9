"""Transfer alignment with the slave displaced by the flexure (sinsalign.transfer)."""


import numpy as np
import pytest

from conftest import (LAT0, LEVER, LIGHT_FLEX, WEAVE, align, assert_honest, gm2_flexure,
                      inside_3_sigma, make_run, master_flight, priors, slave_truth)
from sinsalign import earth
from sinsalign.strapdown import increments_from_trajectory
from sinsalign.transfer import FlexureModel
from sinsalign.transfer.noise import mean_gm2_rate_var
from sinsalign.transfer.position_velocity import displacement_jacobians
from sinsalign.transfer.reference import sample_rates, slave_reference
from sinsalign.units import ARCMIN


# --- flexure displacement of the slave --------------------------------------------------

def test_flexure_displacement_jacobians_reproduce_the_displaced_slave_truth():
    """The slave at p_m + C_mn (r + d), d = k (theta x r), moving at
    v_m + C_mn (omega x (r + d) + d_dot): the rigid reference misses exactly
    ``G_pos theta`` and ``G theta + G_dot theta_dot`` (sign and size)."""
    flex = FlexureModel(np.full(3, 10.0 * ARCMIN), np.full(3, 0.5))
    master, w_nm = master_flight(10.0, **WEAVE)
    theta, theta_dot = gm2_flexure(master.t, flex, np.random.default_rng(7))
    slave = slave_truth(master, w_nm, theta, theta_dot, flex.span_factor)
    _, dtheta, _ = increments_from_trajectory(master)
    omega = sample_rates(dtheta, np.diff(master.t))
    lat, lon, h, v, C_mn = slave_reference(master, omega, LEVER)
    G_pos, G, G_dot = displacement_jacobians(C_mn, omega, LEVER, flex.span_factor)
    dv = np.einsum("kij,kj->ki", G, theta) + np.einsum("kij,kj->ki", G_dot, theta_dot)
    assert np.sqrt(np.mean(dv**2)) > 0.03                                  # m/s
    # rigid reference: 3e-5 m/s (rate stencils), second order in theta: 1e-5 m/s
    assert np.max(np.abs(slave.v_n - v - dv)) < 5e-5
    R_M, R_N = earth.radii(LAT0)
    d_ne = np.column_stack([(slave.lon - lon) * R_N * np.cos(LAT0), (slave.lat - lat) * R_M])
    d_pos = np.einsum("kij,kj->ki", G_pos, theta)
    assert np.sqrt(np.mean(d_pos[:, :2] ** 2)) > 5e-3                    # m
    assert np.max(np.abs(d_ne - d_pos[:, :2])) < 1e-4
    assert np.max(np.abs(slave.h - h - d_pos[:, 2])) < 1e-4


def test_mean_gm2_rate_var_limits():
    """One sample: (beta sigma)^2; a long window of fine samples: the continuous
    ``2 (sigma^2 - R_theta(T)) / T^2``, R_theta(T) = sigma^2 exp(-beta T)(1 + beta T)."""
    sigma, beta = np.array([1.0, 2.0, 3.0]) * 1e-3, np.array([4.0, 1.0, 0.2])
    one = mean_gm2_rate_var(sigma, beta, np.array([1]), np.array([0.01]))
    np.testing.assert_allclose(one[0], (beta * sigma) ** 2, rtol=1e-12)
    n, dt = np.array([2000]), np.array([5e-4])
    T = n[0] * dt[0]
    cont = 2.0 * sigma**2 * (1.0 - np.exp(-beta * T) * (1.0 + beta * T)) / T**2
    got = mean_gm2_rate_var(sigma, beta, n, dt)[0]
    np.testing.assert_allclose(got, cont, rtol=2e-3)


def test_span_factor_is_validated():
    with pytest.raises(ValueError, match="span_factor"):
        FlexureModel(np.full(3, ARCMIN), np.full(3, 0.5), span_factor=-0.1)


@pytest.fixture(scope="module")
def displaced_runs():
    return [make_run(300 + seed, flexure=LIGHT_FLEX, **WEAVE) for seed in range(20)]


def _nis_per_row(results, rows=6):
    return np.mean([np.mean(r.nis[50:]) for r in results]) / rows


def test_displacement_left_out_makes_tight_velocity_matching_over_confident(displaced_runs):
    """Light flexure (2.5', 0.5 s) moves the slave by ~0.01 m/s; with a master good to
    0.002 m/s, a filter without the displacement (span_factor 0) sees NIS ~8 per row."""
    tight = priors(sigma_v_master_white=0.002)
    rigid = FlexureModel(LIGHT_FLEX.sigma_rad, LIGHT_FLEX.tau_s, span_factor=0.0)
    results = [align(run, model="mu", flexure=rigid, priors=tight) for run in displaced_runs]
    assert _nis_per_row(results) > 4.0


@pytest.mark.parametrize("model", ["mu", "flexure"])
def test_displacement_in_the_model_keeps_tight_velocity_matching_honest(displaced_runs, model):
    """With the displacement (R for "mu", H on theta / theta_dot for "flexure") the NIS
    per row stays at or below 1 (R holds the 0.002 m/s master error the truth does not
    have), >= 95 % of mu errors lie inside 3 sigma and the NEES is in its chi-square band;
    the flexure states then observe the roll-axis mu through the displacement rate."""
    results = [align(run, model=model, flexure=LIGHT_FLEX, priors=priors(sigma_v_master_white=0.002))
               for run in displaced_runs]
    assert _nis_per_row(results) <= 1.0
    assert inside_3_sigma(results) >= 0.95
    assert_honest(results)
    if model == "flexure":
        assert np.mean([r.sigma_mu[-1, 1] for r in results]) < 0.3 * ARCMIN
