"""Generic observability machinery: observability matrices, scaled SVD, covariance run."""

import numpy as np
import pytest

from sinsalign import observability as ob


def test_observability_matrix_double_integrator():
    F = np.array([[0.0, 1.0], [0.0, 0.0]])
    O_pos = ob.observability_matrix(F, [[1.0, 0.0]])
    np.testing.assert_array_equal(O_pos, np.eye(2))
    res = ob.svd_observability(ob.observability_matrix(F, [[0.0, 1.0]]), np.ones(2))
    assert res.rank == 1
    # Velocity measurement: position is the unobservable direction.
    np.testing.assert_allclose(res.null_space[:, 0], [1.0, 0.0], atol=1e-15)
    assert res.pivots == (0,)


def test_total_observability_matrix_carries_each_segment_by_the_transitions_before_it():
    """TOM = [O_1; O_2 Phi_1]: a double integrator measured in position, then in velocity."""
    F = np.array([[0.0, 1.0], [0.0, 0.0]])
    T = 3.0
    Q = ob.total_observability_matrix([ob.Segment(F, [[1.0, 0.0]], T),
                                       ob.Segment(F, [[0.0, 1.0]], 1.0)])
    Phi_1 = np.array([[1.0, T], [0.0, 1.0]])
    expected = np.vstack([np.eye(2), ob.observability_matrix(F, [[0.0, 1.0]]) @ Phi_1])
    np.testing.assert_allclose(Q, expected, atol=1e-14)


def test_covariance_run_random_constant_closed_form():
    """Scalar random constant measured k times: 1/P_k = 1/P_0 + k/R."""
    k, P0, R = 50, 4.0, 0.25
    sigma, P = ob.covariance_run(np.ones((k, 1, 1)), np.zeros((k, 1, 1)), [[1.0]], [[R]],
                                 [[P0]])
    expected = 1.0 / np.sqrt(1.0 / P0 + np.arange(k + 1) / R)
    np.testing.assert_allclose(sigma[:, 0], expected, rtol=1e-12)
    assert P[0, 0] == pytest.approx(expected[-1] ** 2, rel=1e-12)


@pytest.mark.parametrize("call, match", [
    (lambda: ob.observability_matrix(np.zeros((2, 3)), np.zeros((1, 3))), "square"),
    (lambda: ob.observability_matrix(np.zeros((2, 2)), np.zeros((1, 3))), "H must be"),
    (lambda: ob.total_observability_matrix([]), "at least one"),
    (lambda: ob.total_observability_matrix([ob.Segment(np.zeros((2, 2)), np.eye(2), -1.0)]),
     "duration"),
    (lambda: ob.numerical_rank(np.eye(2), [1.0, 0.0]), "scale"),
    (lambda: ob.numerical_rank(np.eye(2), [1.0]), "shape"),
    (lambda: ob.numerical_rank(np.zeros((2, 2)), [1.0, 1.0]), "zero"),
    (lambda: ob.covariance_run(np.ones((2, 1, 1)), np.zeros((3, 1, 1)), [[1.0]], [[1.0]],
                               [[1.0]]), "Phi and Qd"),
])
def test_bad_input_raises_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()
