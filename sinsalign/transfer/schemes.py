"""Matching schemes of transfer alignment: their components and the stacked z, H, R.

Frames and errors (conventions: docs/conventions.md): master m, slave s, ENU n. The truth
is ``C_sn = C_mn C_sm`` with ``C_sm = exp([a x])``, ``a = mu + theta`` (mounting
misalignment plus flexure, master-body axes). The slave SINS computes
``C_sn_hat = exp(-[phi x]) C_sn``; the master's computed quantities are taken as
true, their errors go into R. The filter keeps a running estimate
``C_sm_hat = exp([mu_hat x])`` (fed back like the sensor biases); the component models
are written for the residual ``da`` in ``C_sm = C_sm_hat exp([da x])`` (slave axes),
which :func:`assemble` maps to the filter's master-axis states,
``da = C_ms_hat (d_mu + theta)``. Every measurement is ``z = computed slave - reference``.
"""

from __future__ import annotations

import numpy as np

from sinsalign.errors import InputError
from sinsalign.transfer.acceleration import acceleration
from sinsalign.transfer.attitude import attitude, attitude_matrix
from sinsalign.transfer.position_velocity import position, velocity
from sinsalign.transfer.rate import angular_rate
from sinsalign.transfer.states import group_columns

COMPONENTS = ("position", "velocity", "angular-rate", "acceleration", "attitude",
              "attitude-matrix")
SCHEMES = COMPONENTS + ("velocity+attitude", "velocity+angular-rate",
                        "velocity+attitude-matrix")
#: Components that need the mounting misalignment in the state.
NEEDS_MU = frozenset({"angular-rate", "acceleration", "attitude", "attitude-matrix"})
#: Rows of each component.
SIZE = {"position": 2, "velocity": 3, "angular-rate": 3, "acceleration": 3, "attitude": 3,
        "attitude-matrix": 3}
#: The measurement model of each component: ``model(seg, w0, w1, noise) -> Measurement``.
COMPONENT_MODELS = {"position": position, "velocity": velocity, "angular-rate": angular_rate,
                    "acceleration": acceleration, "attitude": attitude,
                    "attitude-matrix": attitude_matrix}


def parse_scheme(name):
    """The components of a matching scheme name, e.g. ``("velocity", "attitude")``.

    Raises
    ------
    InputError
        For a name not in :data:`SCHEMES`.
    """
    if name not in SCHEMES:
        raise InputError(f"unknown matching scheme {name!r}; use one of {', '.join(SCHEMES)}")
    return tuple(name.split("+"))


def assemble(measurements, layout, F, C_sm_hat):
    """Stack components into z (m, p), H (m, p, N) with the lag correction, R (m, p, p).

    The matching models give the ``a`` blocks for the slave-axis perturbation
    ``da`` of ``C_sm = C_sm_hat exp([da x])``; the states ``d_mu`` (and theta)
    are master-axis (left) perturbations, ``C_sm = exp([(d_mu + theta) x]) C_sm_hat``,
    so ``da = C_ms_hat (d_mu + theta)``. Blocks of states the layout does not carry
    are dropped. Groups named ``*_epoch`` refer to the state at the filter epoch itself
    and skip the lag correction.

    Parameters
    ----------
    measurements : sequence of Measurement
    layout : sinsalign.transfer.states.Layout
    F : ndarray, shape (m, N, N)
        The steps' dynamics (for the lag correction ``H (I - F tau)``).
    C_sm_hat : ndarray, shape (3, 3)
        Current mounting estimate.
    """
    C_ms = C_sm_hat.T
    z = np.concatenate([mm.z for mm in measurements], axis=1)
    m, p = z.shape
    H = np.zeros((m, p, layout.n))
    H_epoch = np.zeros((m, p, layout.n))
    R = np.zeros((m, p, p))
    lag = np.zeros((m, p))
    columns = group_columns(layout)
    row = 0
    for mm in measurements:
        k = mm.z.shape[1]
        rows = slice(row, row + k)
        for group, block in mm.blocks.items():
            if group == "a":
                block = block @ C_ms
            target = H_epoch if group.endswith("_epoch") else H
            for cols in columns.get(group, ()):
                target[:, rows, cols] += block
        R[:, rows, rows] = mm.R
        lag[:, rows] = mm.lag[:, None]
        row += k
    H = H - lag[:, :, None] * (H @ F) + H_epoch
    return z, H, R
