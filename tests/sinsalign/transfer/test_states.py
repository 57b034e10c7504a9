"""The transfer filter's state layout: slices, names and the optional state groups."""

import numpy as np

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
