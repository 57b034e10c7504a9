"""Observability of static-base alignment (course notes 7.2 (6)), PWCS after Goshen-Meskin."""

import numpy as np
import pytest
from scipy.linalg import subspace_angles

from sinsalign import earth
from sinsalign.static import observability as ob
from sinsalign.errormodel import STATIC_STATE_NAMES, static_F
from sinsalign.units import DPH
from sinsalign.rotations import euler_to_dcm
from sinsalign.units import UG

LAT = np.radians(45.0)
IDX = {name: i for i, name in enumerate(STATIC_STATE_NAMES)}
MODEL = ob.StaticAlignmentModel()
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
    return [ob.Segment(static_F(lat, euler_to_dcm(pitch, roll, y)), MODEL.H(), duration_s)
            for y in yaws]


@pytest.fixture(scope="module")
def static_result():
    return ob.static_base_analysis(LAT, (0.0, 0.0, 0.0))


@pytest.fixture(scope="module")
def two_position_result():
    return ob.two_position_analysis(LAT, (0.0, 0.0, 0.0), np.pi)


def test_observability_matrix_double_integrator():
    F = np.array([[0.0, 1.0], [0.0, 0.0]])
    O_pos = ob.observability_matrix(F, [[1.0, 0.0]])
    np.testing.assert_array_equal(O_pos, np.eye(2))
    res = ob.svd_observability(ob.observability_matrix(F, [[0.0, 1.0]]), np.ones(2))
    assert res.rank == 1
    # Velocity measurement: position is the unobservable direction.
    np.testing.assert_allclose(res.null_space[:, 0], [1.0, 0.0], atol=1e-15)
    assert res.pivots == (0,)


@pytest.mark.parametrize("lat_deg", [-60.0, 0.0, 30.0, 45.0, 80.0])
@pytest.mark.parametrize("attitude", ATTITUDES)
def test_static_base_12_state_velocity_measurement_rank_9(lat_deg, attitude):
    """Course notes 7.2 (6): 3 of the 12 states cannot be separated on a static base."""
    Q = ob.total_observability_matrix(static_segments(np.radians(lat_deg), attitude))
    assert ob.numerical_rank(Q, MODEL.sigma0()) == 9


@pytest.mark.parametrize("rtol", [1e-14, 1e-12, 1e-10, 1e-8, 1e-6])
def test_static_base_rank_gap_is_independent_of_tolerance(rtol):
    Q = ob.total_observability_matrix(static_segments(LAT, ATTITUDES[1]))
    assert ob.numerical_rank(Q, MODEL.sigma0(), rtol) == 9


@pytest.mark.parametrize("attitude", ATTITUDES)
def test_static_base_null_space_is_phi_balanced_by_n_frame_biases(attitude):
    """The null space is exactly span{phi_k balanced by nabla^n, eps^n}, k = E, N, U."""
    C_bn = euler_to_dcm(*attitude)
    expected = expected_null_space(LAT, C_bn)
    F = static_F(LAT, C_bn)
    # Constant along the null space, to the rounding of g * C_bn C_bn^T (terms of size g).
    np.testing.assert_allclose(F @ expected, 0.0, atol=4 * np.finfo(float).eps * 9.81)
    np.testing.assert_allclose(MODEL.H() @ expected, 0.0, atol=0.0)
    scale = MODEL.sigma0()
    res = ob.svd_observability(ob.total_observability_matrix(static_segments(LAT, attitude)), scale)
    assert res.null_space.shape == (12, 3)
    angles = subspace_angles(res.null_space / scale[:, None], expected / scale[:, None])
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
    scale = MODEL.sigma0()
    for yaw_changes in [(), (np.pi / 2,), (np.pi,)]:
        segments = static_segments(LAT, ATTITUDES[1], yaw_changes)
        assert ob.som_condition(segments, scale)
        assert (ob.numerical_rank(ob.stripped_observability_matrix(segments), scale)
                == ob.numerical_rank(ob.total_observability_matrix(segments), scale))


@pytest.mark.parametrize("heading_change_deg", [90.0, 180.0, -90.0, 45.0])
@pytest.mark.parametrize("attitude", ATTITUDES)
def test_two_position_restores_full_rank_12(heading_change_deg, attitude):
    segments = static_segments(LAT, attitude, (np.radians(heading_change_deg),))
    assert ob.numerical_rank(ob.total_observability_matrix(segments), MODEL.sigma0()) == 12


def test_two_position_with_full_turn_is_still_static_rank_9():
    segments = static_segments(LAT, ATTITUDES[1], (2.0 * np.pi,))
    assert ob.numerical_rank(ob.total_observability_matrix(segments), MODEL.sigma0()) == 9


def test_static_base_covariance_degree_biases_stay_at_prior(static_result):
    """600 s static KF: eps_E, nabla_E, nabla_N learn nothing; phi_E, phi_N settle at nabla/g."""
    t = static_result.table
    for name in ("eps_x", "nabla_x", "nabla_y"):
        assert 1.0 - 1e-12 <= t.eta_cov[name] < 1.01
    g = earth.gravity_somigliana(LAT, 0.0)
    limit_h = MODEL.accel_bias_ug * UG / g
    for name in ("phi_E", "phi_N"):
        assert t.eta_cov[name] > 300.0
        assert t.sigma_end[name] == pytest.approx(limit_h, rel=0.01)
    # phi_U -> phi_N tan L - eps_E / (omega_ie cos L); 600 s reach it to within 5 %.
    limit_u = np.hypot(limit_h * np.tan(LAT),
                       MODEL.gyro_bias_dph * DPH / (earth.OMEGA_IE * np.cos(LAT)))
    assert 1.0 <= t.sigma_end["phi_U"] / limit_u < 1.05


def test_two_position_covariance_degree_biases_shrink(static_result, two_position_result):
    t2, t1 = two_position_result.table, static_result.table
    assert two_position_result.svd.rank == 12 and t2.observable.all()
    assert t2.eta_cov["eps_x"] > 2.5
    for name in ("nabla_x", "nabla_y"):
        assert t2.eta_cov[name] > 10.0
    for name in ("phi_E", "phi_N"):
        assert t2.sigma_end[name] < 0.2 * t1.sigma_end[name]


def test_covariance_run_random_constant_closed_form():
    """Scalar random constant measured k times: 1/P_k = 1/P_0 + k/R."""
    k, P0, R = 50, 4.0, 0.25
    sigma, P = ob.covariance_run(np.ones((k, 1, 1)), np.zeros((k, 1, 1)), [[1.0]], [[R]],
                                 [[P0]])
    expected = 1.0 / np.sqrt(1.0 / P0 + np.arange(k + 1) / R)
    np.testing.assert_allclose(sigma[:, 0], expected, rtol=1e-12)
    assert P[0, 0] == pytest.approx(expected[-1] ** 2, rel=1e-12)


def test_svd_degree_maps_each_singular_value_to_one_state(two_position_result):
    svd = two_position_result.svd
    np.testing.assert_allclose(np.sort(svd.degree)[::-1], svd.singular_values, rtol=0.0)
    assert svd.singular_values[0] == 1.0


def test_print_static_and_two_position_tables(static_result, two_position_result):
    text_90 = ob.two_position_analysis(LAT, (0.0, 0.0, 0.0), np.pi / 2).to_text()
    for text in (static_result.to_text(), two_position_result.to_text(), text_90):
        print("\n" + text)
    assert "rank 9/12" in static_result.to_text()
    assert "rank 12/12" in two_position_result.to_text() and "rank 12/12" in text_90


@pytest.mark.parametrize("call, match", [
    (lambda: ob.observability_matrix(np.zeros((2, 3)), np.zeros((1, 3))), "square"),
    (lambda: ob.observability_matrix(np.zeros((2, 2)), np.zeros((1, 3))), "H must be"),
    (lambda: ob.total_observability_matrix([]), "at least one"),
    (lambda: ob.total_observability_matrix([ob.Segment(np.zeros((2, 2)), np.eye(2), -1.0)]),
     "duration"),
    (lambda: ob.numerical_rank(np.eye(2), [1.0, 0.0]), "scale"),
    (lambda: ob.numerical_rank(np.eye(2), [1.0]), "shape"),
    (lambda: ob.numerical_rank(np.zeros((2, 2)), [1.0, 1.0]), "zero"),
    (lambda: ob.StaticAlignmentModel(accel_bias_ug=0.0), "> 0"),
    (lambda: ob.StaticAlignmentModel(sigma_phi_arcmin=(1.0, 1.0)), "3 values"),
    (lambda: ob.static_base_analysis(np.radians(90.0), (0.0, 0.0, 0.0)), "latitude"),
    (lambda: ob.static_base_analysis(LAT, (0.0, 0.0)), "attitude"),
    (lambda: ob.two_position_analysis(LAT, (0.0, 0.0, 0.0), turn_s=0.0), "positive"),
    (lambda: ob.covariance_run(np.ones((2, 1, 1)), np.zeros((3, 1, 1)), [[1.0]], [[1.0]],
                               [[1.0]]), "Phi and Qd"),
])
def test_bad_input_raises_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()
