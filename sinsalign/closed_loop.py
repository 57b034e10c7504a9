"""The closed-loop segment runner shared by the static and transfer Kalman filters.

The strapdown (:func:`sinsalign.strapdown.strapdown`) is a vectorised batch integrator,
so a filter mechanises its record in feedback segments: the segment's increments,
compensated with the sensor-error estimates so far, are mechanised in one batch; the
filter runs over the segment's filter steps (Phi, Q, z, H and R built for all of them at
once, from step means of the mechanisation); at the segment's end the estimated errors
are fed back into the start state of the next segment. :func:`run_segments` is that
loop; a filter supplies its model as a :class:`SegmentModel`.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np

from sinsalign import kalman
from sinsalign.rotations import rotvec_to_dcm
from sinsalign.strapdown import strapdown


def epoch_bounds(n, n_per):
    """Sample indices (m+1,) of the filter epochs of n increments, n_per per step.

    The last step ends at the last sample and may be shorter.
    """
    bounds = np.arange(0, n + 1, n_per)
    if bounds[-1] != n:
        bounds = np.append(bounds, n)
    return bounds


def segment_spans(n_steps, n_seg, grow=False):
    """Feedback segments as (first step, end step) pairs covering ``n_steps`` steps.

    Segments of ``n_seg`` steps, or, with ``grow``, of 1, 2, 4, ... steps growing to
    ``n_seg`` (early feedback keeps an initial error short-lived); the last may be shorter.
    """
    spans, start, length = [], 0, 1 if grow else n_seg
    while start < n_steps:
        stop = min(start + length, n_steps)
        spans.append((start, stop))
        start, length = stop, min(2 * length, n_seg)
    return spans


def step_sums(q, bounds):
    """Sum of per-interval q (n, ...) over each filter step (intervals bounds[j]..bounds[j+1]-1)."""
    cum = np.concatenate([np.zeros((1,) + q.shape[1:]), np.cumsum(q, axis=0)])
    return cum[bounds[1:]] - cum[bounds[:-1]]


def step_means(q, bounds):
    """Trapezoidal mean of per-sample q (n+1, ...) over each filter step, shape (m, ...)."""
    n = np.diff(bounds).reshape((-1,) + (1,) * (q.ndim - 1))
    return step_sums(0.5 * (q[1:] + q[:-1]), bounds) / n


def compensate(d, dt, bias, K=None):
    """Increments (n, 3) with the estimated bias and ``K = S + M`` removed.

    ``(I + K)^-1 (d - b dt)``; dt (n,) is signed (negative on a backward pass).
    """
    d = d - np.outer(dt, bias)
    return d if K is None else np.linalg.solve(np.eye(3) + K, d.T).T


class Steps(NamedTuple):
    """Histories of one segment's filter steps (after each update).

    Attributes
    ----------
    x, var : ndarray, shape (m, N)
        Estimate and diag P.
    nis : ndarray, shape (m,)
        Normalised innovation squared.
    P_rec : ndarray, shape (m, k, k)
        The block of P over the model's ``recorded`` states (the attitude states alone
        when it has none).
    C_bn : ndarray, shape (m, 3, 3)
        Mechanised attitude corrected by the estimated phi, ``exp([phi x]) C_bn_hat``.
    """

    x: np.ndarray
    var: np.ndarray
    nis: np.ndarray
    P_rec: np.ndarray
    C_bn: np.ndarray


class SegmentModel(Protocol):
    """What a filter supplies to :func:`run_segments`.

    Attributes ``ts`` (n+1,) sample times in the pass's direction, ``dtheta`` and ``dv``
    (n, 3) its increments, ``gravity`` the mechanisation's gravity model and ``phi`` the
    attitude-error slice of the state; optionally ``recorded``, the indices of the states
    whose covariance block each step records (:attr:`Steps.P_rec`).
    """

    def start(self, state, a):
        """(NavSolution at sample a, gyro bias, accel bias, K_g or None, K_a or None)."""

    def chunk_s(self, a, b):
        """Picard chunk length [s] of the strapdown over samples a..b."""

    def system(self, state, nav, dth, dv, epochs):
        """Phi, Q (m, N, N), z (m, p), H (m, p, N), R (m, p, p) of the segment's steps.

        ``nav`` is the mechanisation of the compensated increments ``dth``, ``dv``
        (n_seg, 3) over the samples ``epochs[0]..epochs[-1]``; ``epochs`` (m+1,) are the
        segment's filter epochs (sample indices of the record).
        """

    def feed_back(self, state, nav, epochs, x, steps):
        """The state at the segment's end, the error state carried on, and its history."""


def _filter_steps(x, P, Phi, Q, z, H, R, rec):
    m, n = len(Phi), len(x)
    xs, var, nis = np.empty((m, n)), np.empty((m, n)), np.empty(m)
    P_rec = np.empty((m, len(rec), len(rec)))
    block = np.ix_(rec, rec)
    for k in range(m):
        x, P = kalman.predict(x, P, Phi[k], Q[k])
        x, P, inn = kalman.update(x, P, z[k], H[k], R[k])
        xs[k], var[k], nis[k], P_rec[k] = x, np.diag(P), inn.nis, P[block]
    return x, P, xs, var, nis, P_rec


def run_segments(model, bounds, spans, state, x, P):
    """Mechanise, predict, update and feed back, segment by segment.

    Parameters
    ----------
    model : SegmentModel
    bounds : ndarray of int, shape (m+1,)
        Sample indices of the filter epochs (:func:`epoch_bounds`).
    spans : sequence of (int, int)
        The segments as (first step, end step) (:func:`segment_spans`).
    state
        The filter's own state at the first sample (start attitude, estimates).
    x : ndarray, shape (N,)
        Error state at the first sample.
    P : ndarray, shape (N, N)

    Returns
    -------
    state, x, P
        At the last sample (x after the last feedback).
    histories : list
        What ``model.feed_back`` returned for each segment.
    """
    histories = []
    rec = getattr(model, "recorded", np.arange(len(x))[model.phi])
    for first, last in spans:
        epochs = bounds[first:last + 1]
        a, b = epochs[0], epochs[-1]
        init, eps, nabla, K_g, K_a = model.start(state, a)
        dt = np.diff(model.ts[a:b + 1])
        dth = compensate(model.dtheta[a:b], dt, eps, K_g)
        dvc = compensate(model.dv[a:b], dt, nabla, K_a)
        nav = strapdown(model.ts[a + 1:b + 1], dth, dvc, init, gravity=model.gravity,
                        chunk_s=model.chunk_s(a, b))
        local = epochs - a
        x, P, xs, var, nis, P_rec = _filter_steps(x, P, *model.system(state, nav, dth, dvc, epochs),
                                                  rec)
        C_fb = rotvec_to_dcm(xs[:, model.phi]) @ nav.C_bn[local[1:]]
        state, x, hist = model.feed_back(state, nav, epochs, x, Steps(xs, var, nis, P_rec, C_fb))
        histories.append(hist)
    return state, x, P, histories
