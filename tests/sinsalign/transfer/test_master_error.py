"""The master's correlated error: Gauss-Markov states, the white limit, an exact master, and a
seeded Monte-Carlo of a master with a slowly varying error (new model honest, white model not)."""

import json

import numpy as np
import pytest
from scipy.stats import chi2

from conftest import (MASTER_IS_TRUTH, NAVIGATION, WEAVE, align, inside_3_sigma, make_run,
                      master_flight, nees_in_chi2_band, priors)
from sinsalign import sensors
from sinsalign.rotations import dcm_to_rotvec, rotvec_to_dcm
from sinsalign.strapdown import NavSolution, increments_from_trajectory
from sinsalign.transfer import FlexureModel, TransferPriors
from sinsalign.transfer.master_error import (ATT, POS, VEL, free_inertial_sigmas,
                                             gm1_window)
from sinsalign.units import ARCMIN, ARCSEC

#: A master told to be exact: 0.001 arcmin, 0.1 mm/s, 1 mm, correlated and white alike.
EXACT = dict(sigma_att_master=1e-3 * ARCMIN, sigma_v_master=1e-4, sigma_pos_master_m=1e-3,
             sigma_att_master_white=1e-3 * ARCMIN, sigma_v_master_white=1e-4,
             sigma_pos_master_white_m=1e-3)
#: The issue's light flexure: (2, 3, 2) arcmin, tau (0.5, 0.4, 1) s.
ISSUE_FLEX = FlexureModel(np.array([2.0, 3.0, 2.0]) * ARCMIN, np.array([0.5, 0.4, 1.0]))
#: A correlated master error: 0.5 arcmin, 2 cm/s, 1 m, tau 100 s (first-order Gauss-Markov).
SLOW_MASTER = (0.5 * ARCMIN, 0.02, 1.0, 100.0)


@pytest.mark.parametrize("tau", [0.003, 0.05, 1.0, 1e9])
def test_gm1_window_is_the_exact_regression(tau):
    """a and c - a^2 against the stationary covariance matrix of the window's samples."""
    n, dt = np.array([1, 4, 10]), np.array([0.01, 0.02, 0.01])
    a, resid = gm1_window(tau, n, dt)
    for k in range(3):
        lags = np.arange(n[k]) * dt[k]
        S = np.exp(-np.abs(lags[:, None] - lags[None, :]) / tau)
        w = np.full(n[k], 1.0 / n[k])
        assert a[k] == pytest.approx(w @ S[:, 0], rel=1e-12)          # lag 0 is the epoch
        assert resid[k] == pytest.approx(w @ S @ w - a[k] ** 2, abs=1e-12)
    assert a[0] == 1.0 and resid[0] == 0.0                             # one sample: the state


def test_tau_much_shorter_than_the_filter_period_is_the_white_model():
    """Sampled measurements, tau = 1 ms << 0.1 s: the states are white from step to step, so
    sigma_mu equals the white model's (tau = 0, no states) within 3 %."""
    run = make_run(1, **WEAVE)
    fields = dict(sigma_att_master=0.3 * ARCMIN, sigma_v_master=0.01)
    white = align(run, priors=priors(**fields, master_error_tau_s=0.0), measurement="sample")
    fast = align(run, priors=priors(**fields, master_error_tau_s=1e-3), measurement="sample")
    assert white.extras == () and [g for g, _ in fast.extras] == [ATT, VEL]
    np.testing.assert_allclose(fast.sigma_mu[-1], white.sigma_mu[-1], rtol=0.03)


def test_state_groups_follow_the_scheme_and_the_model(weave_run):
    count = {"velocity+attitude": 6, "attitude": 3, "angular-rate": 3}
    for scheme, extra in count.items():
        res = align(weave_run, scheme)
        assert len(res.sigma0) == 17 + extra, scheme
    assert [g for g, _ in align(weave_run, "position", model="nav").extras] == [ATT, POS]
    assert align(weave_run, priors=priors(master_error_tau_s=0.0)).extras == ()


@pytest.fixture(scope="module")
def exact_runs():
    return [make_run(seed) for seed in range(20)]


def test_exact_master_reaches_what_the_data_allow(exact_runs):
    """Rigid 20 s wing rock +-20 deg at 0.5 Hz, master = truth and told so: every mu axis
    <= 0.3 arcmin on every seed, all inside 3 sigma, NEES in its chi-square band."""
    results = [align(run, priors=priors(**EXACT), measurement="sample") for run in exact_runs]
    assert np.max(np.abs([r.mu_error[-1] for r in results])) <= 0.3 * ARCMIN
    assert inside_3_sigma(results) == 1.0
    value, (lo, hi) = nees_in_chi2_band(results)
    assert lo <= value <= hi, (value, lo, hi)


def test_exact_master_with_light_flexure_states(exact_runs):
    """Light flexure (2, 3, 2) arcmin, tau (0.5, 0.4, 1) s, flexure states: RMS mu error and
    mean sigma <= 1.5 arcmin per axis over 20 seeds, errors covered."""
    results = [align(make_run(seed, flexure=ISSUE_FLEX), priors=priors(**EXACT),
                     model="flexure", flexure=ISSUE_FLEX, measurement="sample")
               for seed in range(20)]
    err = np.array([r.mu_error[-1] for r in results])
    assert np.all(np.sqrt(np.mean(err**2, axis=0)) <= 1.5 * ARCMIN)
    assert np.all(np.mean([r.sigma_mu[-1] for r in results], axis=0) <= 1.5 * ARCMIN)
    assert inside_3_sigma(results) >= 0.95
    value, (lo, hi) = nees_in_chi2_band(results)
    assert lo <= value <= hi, (value, lo, hi)


def _coverage_and_nees(results, times):
    """Fraction inside 3 sigma per (time, axis) and the per-axis NEES mean per time."""
    k = [np.searchsorted(results[0].t, t - 1e-6) for t in times]
    ratio = np.array([np.abs(r.mu_error[k]) / r.sigma_mu[k] for r in results])   # (n, t, 3)
    return np.mean(ratio < 3.0, axis=0), np.mean(ratio**2, axis=(0, 2))


@pytest.mark.slow
def test_correlated_master_error_honest_only_with_its_states():
    """300 s wing rock and weave, the master's navigation off by a Gauss-Markov error
    (0.5 arcmin, 2 cm/s, 1 m, tau 100 s), 10 seeds, at 60, 150 and 300 s. With the master-error
    states every axis is inside 3 sigma at every time and the NEES is never above its
    chi-square band (it falls below it at 300 s: the slave's bias instability is a random walk
    in the filter, conservative over long records -- the exact master gives 0.42 there); the
    computed-frame mu is covered too. The white model (tau = 0) claims more than it knows:
    NEES far above the band and the roll axis mostly outside 3 sigma."""
    times, n = (60.0, 150.0, 300.0), 10
    runs = [make_run(seed, duration_s=300.0, master_error=SLOW_MASTER, **WEAVE)
            for seed in range(n)]
    sigma_att, sigma_v, sigma_pos, tau = SLOW_MASTER
    fields = dict(sigma_att_master=sigma_att, sigma_v_master=sigma_v, sigma_pos_master_m=sigma_pos,
                  sigma_att_master_white=0.01 * ARCMIN, sigma_v_master_white=0.001)
    hi = chi2.ppf(0.975, 3 * n) / (3 * n)
    new = [align(run, priors=priors(**fields, master_error_tau_s=tau)) for run in runs]
    inside, nees = _coverage_and_nees(new, times)
    assert np.all(inside >= 0.95), inside
    assert np.all(nees <= hi), nees
    assert np.mean([np.abs(r.mu_computed_error[-1]) < 3 * r.sigma_mu_computed
                    for r in new]) >= 0.95
    old = [align(run, priors=priors(**fields, master_error_tau_s=0.0)) for run in runs]
    inside, nees = _coverage_and_nees(old, times)
    assert np.all(nees[1:] > 3.0 * hi), nees
    assert np.all(inside[1:, 1] <= 0.8), inside


@pytest.mark.slow
def test_master_velocity_error_following_its_tilt_stays_honest():
    """The same master error, its velocity error also driven by its tilt (a free-inertial
    INS's ``integral of [f x] psi``), 8 seeds: the model (which holds the velocity error
    independent of the attitude error) still covers every axis at 60, 150 and 300 s and its
    NEES is not above the band."""
    times, n = (60.0, 150.0, 300.0), 8
    sigma_att, sigma_v, sigma_pos, tau = SLOW_MASTER
    results = [align(make_run(seed, duration_s=300.0, master_error=SLOW_MASTER + (True,),
                              **WEAVE),
                     priors=priors(sigma_att_master=sigma_att, sigma_v_master=sigma_v,
                                   sigma_pos_master_m=sigma_pos, master_error_tau_s=tau,
                                   sigma_att_master_white=0.01 * ARCMIN,
                                   sigma_v_master_white=0.001))
               for seed in range(n)]
    inside, nees = _coverage_and_nees(results, times)
    assert np.all(inside >= 0.95), inside
    assert np.all(nees <= chi2.ppf(0.975, 3 * n) / (3 * n)), nees


def test_summary_reports_the_master_model_and_both_frames():
    run = make_run(2, duration_s=10.0, master_error=SLOW_MASTER, **WEAVE)
    res = align(run, priors=priors(sigma_att_master=0.5 * ARCMIN, sigma_v_master=0.02,
                                   master_error_tau_s=np.inf))
    s = res.summary()
    assert s["master_error"] == {"sigma_pos_m": 1.0, "sigma_v_mps": [0.02] * 3,
                                 "sigma_att_arcsec": pytest.approx([30.0] * 3), "tau_s": None,
                                 "white": {"pos_m": 0.1, "v_mps": 0.01,
                                           "att_arcsec": pytest.approx(6.0)},
                                 "states": [ATT, VEL]}
    for key in ("mu_computed_arcmin", "sigma_mu_computed_arcmin", "mu_error_computed_arcmin"):
        assert len(s[key]) == 3
    # mu_c = log(exp([C_nm psi_m x]) exp([mu x])), each error inside 3 of its sigmas.
    psi = res.C_mn[-1].T @ run[3].psi_master[-1]
    expected = dcm_to_rotvec(rotvec_to_dcm(res.C_mn[-1].T @ res.psi_master[-1])
                             @ rotvec_to_dcm(res.mu[-1]))
    np.testing.assert_allclose(s["mu_computed_arcmin"], expected / ARCMIN, atol=1e-9)
    assert np.all(np.abs(s["mu_error_computed_arcmin"]) < 3 * np.array(s["sigma_mu_computed_arcmin"]))
    assert np.all(np.abs(s["mu_error_arcmin"]) < 3 * np.array(s["sigma_mu_arcmin"]))
    assert np.linalg.norm(psi) > 0.1 * ARCMIN         # the two frames differ by the master's psi
    json.dumps(s)


def test_priors_reject_bad_master_values():
    for bad in (dict(master_error_tau_s=-1.0), dict(master_error_tau_s=np.nan),
                dict(sigma_att_master=-1e-6), dict(sigma_v_master_white=0.0)):
        with pytest.raises(ValueError):
            priors(**bad)
    assert TransferPriors.from_grade(sensors.GRADES["tactical"]).master_error_tau_s == 1200.0
    np.testing.assert_array_equal(priors(**MASTER_IS_TRUTH).sigma_v_master, [0.001] * 3)


def test_free_inertial_sigmas_cover_a_master_ins():
    """A navigation-grade free-inertial master INS (testbed.synth.master_ins) on a 300 s
    wing rock and weave, 10 seeds: its attitude, velocity and horizontal position errors stay
    inside 3 of the derived sigmas at every sample (>= 99.7 %), and the sigmas are not loose by
    more than 4x (the largest error of the seeds is above a quarter of the sigma)."""
    from testbed.synth.master_ins import InitialErrorSigmas, draw_initial_errors, nav_errors
    from testbed.synth.master_ins import run_master_ins

    truth, _ = master_flight(300.0, **WEAVE)
    t, dth, dv = increments_from_trajectory(truth)
    init = InitialErrorSigmas()
    att, vel, pos = free_inertial_sigmas(
        NAVIGATION, np.asarray(init.attitude_arcsec) * ARCSEC, init.velocity_mps,
        init.position_m, 300.0, truth.lat[0], truth.h[0], truth.v_n[0])
    ratios = {"att": [], "vel": [], "pos": []}
    for seed in range(10):
        rng = np.random.default_rng(seed)
        d_th, d_v = sensors.corrupt(t, dth, dv, NAVIGATION.draw(rng), NAVIGATION, rng, t0=0.0)
        start = NavSolution(truth.t[0], truth.lat[0], truth.lon[0], truth.h[0], truth.v_n[0],
                            truth.C_bn[0])
        nav = run_master_ins(t, d_th, d_v, start, draw_initial_errors(rng, init))
        e = nav_errors(nav, truth)
        ratios["att"].append(np.abs(e["phi_rad"]) / att)
        ratios["vel"].append(np.abs(e["velocity_mps"]) / vel)
        ratios["pos"].append(np.abs(e["position_m"][:, :2]) / pos)
    for name, r in ratios.items():
        r = np.array(r)
        assert np.mean(r < 3.0) >= 0.997, name
        assert np.max(r) > 0.25, name


@pytest.mark.parametrize("tau", [0.05, 1200.0, np.inf])
def test_closed_form_discretisation_of_the_master_errors(tau):
    """The block discretisation equals the series over the whole F (to 1e-12 relative)."""
    from sinsalign.kalman import discretize as series
    from sinsalign.transfer.dynamics import discretize
    from sinsalign.transfer.states import Layout

    layout = Layout("mu", False, ((ATT, ("a", "b", "c")), (VEL, ("d", "e", "f"))))
    pri = priors(master_error_tau_s=tau, sigma_att_master=0.5 * ARCMIN, sigma_v_master=0.02)
    from sinsalign.transfer.master_error import process_terms
    terms = process_terms(pri, layout)
    rng = np.random.default_rng(0)
    F = np.zeros((4, layout.n, layout.n))
    F[:, :17, :17] = rng.normal(0.0, 0.05, (4, 17, 17))
    for cols, rate, _ in terms:
        k = np.arange(cols.start, cols.stop)
        F[:, k, k] = rate
    q = np.zeros(layout.n)
    q[:17] = rng.uniform(0.0, 1e-6, 17)
    for cols, _, psd in terms:
        q[cols] = psd
    T = np.full(4, 0.1)
    Phi, Q = discretize(F, np.diag(q), T, terms, 0.5)
    Phi_s, Q_s = series(F, np.diag(q), T, max_norm=0.5)
    np.testing.assert_allclose(Phi, Phi_s, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(Q, Q_s, rtol=1e-9, atol=1e-20)
