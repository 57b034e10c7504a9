"""The transfer filter's state layout: slices, names and the optional state groups."""

import numpy as np
import pytest

from conftest import align

from sinsalign.transfer.states import MU, N_SCALE, group_columns, make_layout


def test_extras_follow_the_scale_states_in_order():
    extras = (("g1", ("a", "b", "c")), ("g2", ("d",)))
    layout = make_layout("flexure", "bias+scale", True, extras)
    assert layout.n_scale_end == 23 + N_SCALE
    assert layout.n == 23 + N_SCALE + 4
    assert layout.extra("g1") == slice(41, 44)
    assert layout.extra("g2") == slice(44, 45)
    assert layout.extra("absent") is None
    assert layout.names[-4:] == ("a", "b", "c", "d")
    assert len(layout.names) == layout.n
    cols = group_columns(layout)
    assert cols["g1"] == [slice(41, 44)] and cols["g2"] == [slice(44, 45)]


def test_layout_without_extras_is_unchanged():
    layout = make_layout("mu", "bias", False)
    assert layout.n == layout.n_scale_end == 17
    assert layout.names[MU] == ("mu_x", "mu_y", "mu_z")
    assert np.array_equal(np.arange(layout.n)[MU], [14, 15, 16])


def test_mu_covariance_history_ends_in_the_final_covariance(weave_run):
    res = align(weave_run)
    np.testing.assert_allclose(res.P_mu[-1], res.P[MU, MU], rtol=1e-12, atol=0)
    np.testing.assert_allclose(np.sqrt(np.diagonal(res.P_mu, axis1=1, axis2=2)), res.sigma_mu,
                               rtol=1e-12)
    e = res.mu_error[-1]
    assert res.nees_mu[-1] == pytest.approx(e @ np.linalg.solve(res.P[MU, MU], e), rel=1e-12)
