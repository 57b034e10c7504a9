"""The closed-loop segment runner's epochs, segments and step means."""

import numpy as np

from sinsalign.closed_loop import compensate, epoch_bounds, segment_spans, step_means, step_sums


def test_epoch_bounds_end_at_the_last_sample():
    assert epoch_bounds(10, 5).tolist() == [0, 5, 10]
    assert epoch_bounds(11, 5).tolist() == [0, 5, 10, 11]


def test_segments_cover_every_step_once_fixed_or_growing():
    assert segment_spans(7, 3) == [(0, 3), (3, 6), (6, 7)]
    assert segment_spans(20, 5, grow=True) == [(0, 1), (1, 3), (3, 7), (7, 12), (12, 17),
                                               (17, 20)]
    assert segment_spans(1, 4, grow=True) == [(0, 1)]


def test_step_means_are_exact_for_a_linear_signal():
    t = np.linspace(0.0, 1.0, 11)
    q = np.column_stack([2.0 * t + 1.0, -t])
    bounds = np.array([0, 4, 10])
    mid = 0.5 * (t[bounds[1:]] + t[bounds[:-1]])
    np.testing.assert_allclose(step_means(q, bounds), np.column_stack([2 * mid + 1, -mid]),
                               rtol=0, atol=1e-15)
    np.testing.assert_array_equal(step_sums(np.ones(10), bounds), [4.0, 6.0])


def test_compensation_removes_bias_and_scale():
    rng = np.random.default_rng(0)
    truth = rng.normal(size=(5, 3))
    dt = np.full(5, 0.01)
    bias, K = np.array([1e-3, -2e-3, 3e-3]), 1e-3 * rng.normal(size=(3, 3))
    measured = truth @ (np.eye(3) + K).T + np.outer(dt, bias)
    np.testing.assert_allclose(compensate(measured, dt, bias, K), truth, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(compensate(measured, dt, bias), measured - np.outer(dt, bias))
