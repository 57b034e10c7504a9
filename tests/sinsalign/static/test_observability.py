"""Observability of static-base alignment (course notes 7.2 (6)), PWCS after Goshen-Meskin,
with the real static filter's sensor model (AlignmentPriors.from_grade)."""

import numpy as np
import pytest
from scipy.linalg import subspace_angles

from dataclasses import replace

from sinsalign import earth
from sinsalign import observability as ob
from sinsalign.errormodel import STATIC_STATE_NAMES, static_F
from sinsalign.io import ImuRecord
from sinsalign.profiles import static_base
from sinsalign.rotations import euler_to_dcm
from sinsalign.sensors import GRADES
from sinsalign.static import observability as sob
from sinsalign.static.kf import fine_align
from sinsalign.static.priors import MEASUREMENT_H, AlignmentPriors
from sinsalign.strapdown import increments_from_trajectory

LAT = np.radians(45.0)
IDX = {name: i for i, name in enumerate(STATIC_STATE_NAMES)}
PRIORS = AlignmentPriors.from_grade(GRADES["navigation"])
#: The same sensor model without process noise: the covariance run then tends to a closed form.
NOISE_FREE = replace(PRIORS, arw=0.0, vrw=0.0, eps_rw=0.0, nabla_rw=0.0)
SCALE = PRIORS.sigma0()
ATTITUDES = [(0.0, 0.0, 0.0), (0.02, -0.01, 0.7), (-0.05, 0.03, -2.5)]


def expected_null_space(lat, C_bn):
    """Hand-derived unobservable directions, shape (12, 3), SI units.

    dv == 0 for all t needs dv' = f^n x phi + C nabla_b = 0 and phi' = 0:
    a constant phi balanced by n-frame biases nabla^n = [g phi_N, -g phi_E, 0],
    eps^n = -omega_ie^n x phi, i.e. one direction per phi component.
    """
    g = earth.gravity_somigliana(lat, 0.0)
    w_ie = earth.omega_ie_n(lat)
    basis = np.zeros((12, 3))
    for k in range(3):
        phi = np.eye(3)[k]
        nabla_n = np.array([g * phi[1], -g * phi[0], 0.0])
        eps_n = -np.cross(w_ie, phi)
        basis[3:6, k] = phi
        basis[6:9, k] = C_bn.T @ eps_n
        basis[9:12, k] = C_bn.T @ nabla_n
    return basis


def static_segments(lat, attitude, yaw_changes=(), duration_s=300.0):
    pitch, roll, yaw = attitude
    yaws = [yaw] + [yaw + d for d in yaw_changes]
    return [ob.Segment(static_F(lat, euler_to_dcm(pitch, roll, y)), MEASUREMENT_H, duration_s)
            for y in yaws]


@pytest.fixture(scope="module")
def static_result():
    return sob.static_base_analysis(LAT, (0.0, 0.0, 0.0), PRIORS)


@pytest.fixture(scope="module")
def two_position_result():
    return sob.two_position_analysis(LAT, (0.0, 0.0, 0.0), PRIORS, np.pi)


@pytest.mark.parametrize("lat_deg", [-60.0, 0.0, 30.0, 45.0, 80.0])
@pytest.mark.parametrize("attitude", ATTITUDES)
def test_static_base_12_state_velocity_measurement_rank_9(lat_deg, attitude):
    """Course notes 7.2 (6): 3 of the 12 states cannot be separated on a static base."""
    Q = ob.total_observability_matrix(static_segments(np.radians(lat_deg), attitude))
    assert ob.numerical_rank(Q, SCALE) == 9


@pytest.mark.parametrize("rtol", [1e-14, 1e-12, 1e-10, 1e-8, 1e-6])
def test_static_base_rank_gap_is_independent_of_tolerance(rtol):
    Q = ob.total_observability_matrix(static_segments(LAT, ATTITUDES[1]))
    assert ob.numerical_rank(Q, SCALE, rtol) == 9


@pytest.mark.parametrize("attitude", ATTITUDES)
def test_static_base_null_space_is_phi_balanced_by_n_frame_biases(attitude):
    """The null space is exactly span{phi_k balanced by nabla^n, eps^n}, k = E, N, U."""
    C_bn = euler_to_dcm(*attitude)
    expected = expected_null_space(LAT, C_bn)
    F = static_F(LAT, C_bn)
    # Constant along the null space, to the rounding of g * C_bn C_bn^T (terms of size g).
    np.testing.assert_allclose(F @ expected, 0.0, atol=4 * np.finfo(float).eps * 9.81)
    np.testing.assert_allclose(MEASUREMENT_H @ expected, 0.0, atol=0.0)
    res = ob.svd_observability(ob.total_observability_matrix(static_segments(LAT, attitude)), SCALE)
    assert res.null_space.shape == (12, 3)
    angles = subspace_angles(res.null_space / SCALE[:, None], expected / SCALE[:, None])
    assert np.max(angles) < 1e-9


def test_static_base_level_north_unobservable_eps_E_nabla_E_nabla_N(static_result):
    """Level, heading North (b = n): eps_E, nabla_E, nabla_N are the unobservable states.

    The null directions, normalised on them, are the textbook limits
    phi_E = -nabla_N / g, phi_N = nabla_E / g and
    phi_U = phi_N tan L - eps_E / (omega_ie cos L).
    """
    table = static_result.table
    unobservable = set(table.index[~table.observable])
    assert unobservable == {"eps_x", "nabla_x", "nabla_y"}
    assert np.all(table.sv_degree[~table.observable] < ob.RANK_RTOL)
    assert np.all(table.sv_degree[table.observable] > 1e-6)
    svd = static_result.svd
    N = {STATIC_STATE_NAMES[p]: svd.null_space[:, k] for k, p in enumerate(svd.pivots)}
    g = earth.gravity_somigliana(LAT, 0.0)
    w_cos = earth.OMEGA_IE * np.cos(LAT)
    rel = 1e-9
    assert N["nabla_y"][IDX["phi_E"]] == pytest.approx(-1.0 / g, rel=rel)
    assert N["nabla_x"][IDX["phi_N"]] == pytest.approx(1.0 / g, rel=rel)
    assert N["nabla_x"][IDX["phi_U"]] == pytest.approx(np.tan(LAT) / g, rel=rel)
    assert N["eps_x"][IDX["phi_U"]] == pytest.approx(-1.0 / w_cos, rel=rel)
    assert len(static_result.directions) == 3


def test_static_base_som_condition_holds_and_som_rank_equals_tom():
    for yaw_changes in [(), (np.pi / 2,), (np.pi,)]:
        segments = static_segments(LAT, ATTITUDES[1], yaw_changes)
        assert ob.som_condition(segments, SCALE)
        assert (ob.numerical_rank(ob.stripped_observability_matrix(segments), SCALE)
                == ob.numerical_rank(ob.total_observability_matrix(segments), SCALE))


@pytest.mark.parametrize("heading_change_deg", [90.0, 180.0, -90.0, 45.0])
@pytest.mark.parametrize("attitude", ATTITUDES)
def test_two_position_restores_full_rank_12(heading_change_deg, attitude):
    segments = static_segments(LAT, attitude, (np.radians(heading_change_deg),))
    assert ob.numerical_rank(ob.total_observability_matrix(segments), SCALE) == 12


def test_two_position_with_full_turn_is_still_static_rank_9():
    segments = static_segments(LAT, ATTITUDES[1], (2.0 * np.pi,))
    assert ob.numerical_rank(ob.total_observability_matrix(segments), SCALE) == 9


def _conditioned_on_observable_subspace(P0, null_space):
    """The prior conditioned on exact knowledge of every observable combination:
    ``N (N^T P0^-1 N)^-1 N^T`` with N a basis of the unobservable directions."""
    N = null_space
    return N @ np.linalg.solve(N.T @ np.linalg.solve(P0, N), N.T)


def test_static_base_unobservable_biases_learn_only_what_the_priors_give_away(static_result):
    """eps_E, nabla_E, nabla_N: a bias row of F is zero, so the prediction adds exactly the
    random walk q T that stands for the instability and an update can only lower it: the
    variance ends at most at sigma0^2 + q T. The tilt prior (3') is 16 times the level limit
    sigma_nabla / g, so balancing phi against nabla_E, nabla_N teaches them < 1 %."""
    t = static_result.table
    T = (len(static_result.sigma) - 1) * 0.1
    for name, rw in (("eps_x", PRIORS.eps_rw), ("nabla_x", PRIORS.nabla_rw),
                     ("nabla_y", PRIORS.nabla_rw)):
        drifted = np.hypot(t.sigma0[name], rw * np.sqrt(T))
        assert t.sigma_end[name] <= drifted * (1.0 + 1e-12)
        if name != "eps_x":
            assert t.sigma_end[name] > 0.99 * drifted


def test_static_base_covariance_settles_at_the_prior_conditioned_on_the_observable_subspace():
    """Without process noise, the filter learns every observable combination
    (-g phi_N + nabla_E, g phi_E + nabla_N, Omega cos L phi_U + eps_E, ...) and nothing
    else: phi_E -> -nabla_N / g and phi_U -> phi_N tan L - eps_E / (Omega cos L),
    weighted with the priors. 600 s reach the limit to within 0.1 %."""
    res = sob.static_base_analysis(LAT, (0.0, 0.0, 0.0), NOISE_FREE)
    limit = np.sqrt(np.diag(_conditioned_on_observable_subspace(NOISE_FREE.P0(),
                                                                res.svd.null_space)))
    t = res.table
    for name in ("phi_E", "phi_N", "phi_U", "eps_x", "nabla_x", "nabla_y"):
        ratio = t.sigma_end[name] / limit[IDX[name]]
        assert 1.0 - 1e-9 <= ratio < 1.001, name
    # The level limit is about the textbook sigma_nabla / g, shrunk by the tilt prior,
    # 1 / sigma^2 = 1 / sigma_phi0^2 + g^2 / sigma_nabla^2; the balancing eps_N, eps_U
    # (omega_ie x phi, comparable with their prior) take off < 1 % more.
    g = earth.gravity_somigliana(LAT, 0.0)
    level = 1.0 / np.hypot(1.0 / NOISE_FREE.sigma_phi0[0], g / NOISE_FREE.sigma_nabla0)
    np.testing.assert_allclose(limit[IDX["phi_E"]], level, rtol=0.01)
    np.testing.assert_allclose(limit[IDX["phi_N"]], level, rtol=0.01)


def test_covariance_degree_is_that_of_the_kalman_filter():
    """The analysis runs the filter's own F, Q, H, R, P0 and period: fine_align's final
    covariance on a static record agrees with the analysis' (the filter linearises about
    its mechanised attitude, within arcminutes of the truth: 1e-3 relative)."""
    duration_s = 120.0
    truth = static_base(LAT, 0.0, 0.0, (0.0, 0.0, 0.0), duration_s, rate_hz=10.0)
    t, dtheta, dv = increments_from_trajectory(truth)
    res = fine_align(ImuRecord(t, dtheta, dv), LAT, 0.0, 0.0, truth.C_bn[0], PRIORS,
                     t0=truth.t[0],
                     filter_period_s=0.1)
    ana = sob.static_base_analysis(LAT, (0.0, 0.0, 0.0), PRIORS, duration_s, 0.1)
    np.testing.assert_allclose(np.sqrt(np.diag(res.P)), ana.table.sigma_end, rtol=1e-3)


def test_two_position_covariance_degree_biases_shrink(static_result, two_position_result):
    t2, t1 = two_position_result.table, static_result.table
    assert two_position_result.svd.rank == 12 and t2.observable.all()
    assert t2.eta_cov["eps_x"] > 2.5
    for name in ("nabla_x", "nabla_y"):
        assert t2.eta_cov[name] > 10.0
    for name in ("phi_E", "phi_N"):
        assert t2.sigma_end[name] < 0.2 * t1.sigma_end[name]


def test_svd_degree_maps_each_singular_value_to_one_state(two_position_result):
    svd = two_position_result.svd
    np.testing.assert_allclose(np.sort(svd.degree)[::-1], svd.singular_values, rtol=0.0)
    assert svd.singular_values[0] == 1.0


def test_print_static_and_two_position_tables(static_result, two_position_result):
    text_90 = sob.two_position_analysis(LAT, (0.0, 0.0, 0.0), PRIORS, np.pi / 2).to_text()
    for text in (static_result.to_text(), two_position_result.to_text(), text_90):
        print("\n" + text)
    assert "rank 9/12" in static_result.to_text()
    assert "rank 12/12" in two_position_result.to_text() and "rank 12/12" in text_90


@pytest.mark.parametrize("call, match", [
    (lambda: sob.static_base_analysis(np.radians(90.0), (0.0, 0.0, 0.0), PRIORS), "latitude"),
    (lambda: sob.static_base_analysis(LAT, (0.0, 0.0), PRIORS), "attitude"),
    (lambda: sob.static_base_analysis(LAT, (0.0, 0.0, 0.0), "navigation"), "AlignmentPriors"),
    (lambda: sob.static_base_analysis(LAT, (0.0, 0.0, 0.0), PRIORS, filter_period_s=0.0),
     "filter_period_s"),
    (lambda: sob.two_position_analysis(LAT, (0.0, 0.0, 0.0), PRIORS, turn_s=0.0), "positive"),
])
def test_bad_input_raises_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()
