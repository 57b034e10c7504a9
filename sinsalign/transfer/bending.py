"""Quasi-static bending of the slave's station under load, as constant filter states.

A wing (or pylon) bends in proportion to its load: the slave's station turns by
``theta_b = b (n - 1)`` against the master, ``b`` [rad/g] per master-body axis and ``n``
the load factor [g] (1 in level flight). It is not a stationary random process -- it
follows the manoeuvre -- so the Gauss-Markov flexure model cannot stand for it: in a
turn at 30 deg of bank a 1 mrad/g wing holds 0.5 arcmin of steady bending, which a
filter without it reads as mounting misalignment, confidently wrong. The filter
carries ``b`` as the optional state group ``"bending"``
(:attr:`sinsalign.transfer.states.Layout.extras`): constant, prior
:attr:`BendingModel.sigma_rad_per_g`, observable as the load factor varies (turns,
pull-ups); ``mu`` stays the mounting at 1 g.

The slave's attitude against the master is ``mu + theta_dyn + theta_b``, so every
measurement that sees the flexure angle sees ``theta_b`` the same way:
``theta_b = diag(n - 1) b`` enters through each component's ``a`` block (mounting plus
flexure, slave axes, mapped to master axes by ``C_ms_hat``) and its ``theta`` block (the
slave's displacement ``d = k (theta x r)``), ``theta_b_dot = diag(n_dot) b`` through its
``theta_dot`` block, with ``n`` and ``n_dot`` the window means from the master's
specific force (``n = f_z^m / g0``, master-body z up). Specific-force matching's flexure
acceleration terms (``theta_b_ddot`` through the lever arm, ``b n_ddot``: millimetres per
second squared) are left out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sinsalign.transfer.windows import sum_increments
from sinsalign.units import G0

#: The optional state group: name and state names (rad/g, master-body axes).
GROUP = ("bending", ("bend_x", "bend_y", "bend_z"))


@dataclass(frozen=True)
class BendingModel:
    """Prior of the slave station's bending per load factor.

    Attributes
    ----------
    sigma_rad_per_g : ndarray, shape (3,)
        Prior std of ``b`` per master-body axis [rad/g]; at least one axis > 0.
    """

    sigma_rad_per_g: np.ndarray

    def __post_init__(self):
        value = np.broadcast_to(np.asarray(self.sigma_rad_per_g, dtype=float), (3,)).copy()
        if not np.all(np.isfinite(value)) or np.any(value < 0) or not np.any(value > 0):
            raise ValueError("BendingModel.sigma_rad_per_g must be finite, >= 0 and not all 0")
        object.__setattr__(self, "sigma_rad_per_g", value)


def load_factor(seg, w0, w1):
    """Window means of ``n - 1`` and ``n_dot`` [g, g/s], shape (m,) each.

    ``n`` per IMU interval from the master's specific-force increments; its rate from the
    difference of the intervals at the window's two ends (the mean of ``n_dot`` over the
    window).
    """
    n = seg.dv_m[:, 2] / seg.dt / G0
    T = sum_increments(seg.dt, w0, w1)
    n_mean = sum_increments(n * seg.dt, w0, w1) / T
    first = np.minimum(w0, len(n) - 1)
    last = w1 - 1
    span = np.maximum(T - 0.5 * (seg.dt[first] + seg.dt[last]), 1e-12)
    n_dot = np.where(last > first, (n[last] - n[first]) / span, 0.0)
    return n_mean - 1.0, n_dot


def with_bending(measurements, seg, w0, w1):
    """The measurements with their ``"bending"`` block (m, p, 3) added.

    ``(a C_ms_hat + theta) (n - 1) + theta_dot n_dot`` of each component's own blocks.
    """
    dn, n_dot = load_factor(seg, w0, w1)
    C_ms = seg.C_sm_hat.T
    out = []
    for mm in measurements:
        shape = mm.z.shape + (3,)
        angle = np.zeros(shape)
        if "a" in mm.blocks:
            angle = angle + mm.blocks["a"] @ C_ms
        if "theta" in mm.blocks:
            angle = angle + mm.blocks["theta"]
        block = angle * dn[:, None, None]
        if "theta_dot" in mm.blocks:
            block = block + mm.blocks["theta_dot"] * n_dot[:, None, None]
        out.append(mm._replace(blocks={**mm.blocks, GROUP[0]: block}))
    return out


def add_prior(P, layout, bending):
    """Put the prior variances of ``b`` into P (in place)."""
    k = np.arange(P.shape[0])[layout.extra(GROUP[0])]
    P[k, k] = bending.sigma_rad_per_g**2
