"""Measurement windows of transfer alignment: what a segment's measurements are made of,
what each component returns, and the window means and sums they are formed by.

Windows: a measurement is formed either by averaging over the filter period
(samples / increments of ``(t_{k-1}, t_k]``) or by sampling its end (the last
sample, or the last IMU increment). An averaged measurement refers to the
state at the window's mean time, a lag ``tau`` before the filter epoch; each
row reports its lag so the filter uses ``H (I - F tau)``. The windows of a
segment are given by the local sample indices ``w0`` (exclusive start) and ``w1``
(end), shape (m,) each.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class SegmentData(NamedTuple):
    """What the measurements of one segment are made of (local sample indices 0..n).

    Attributes
    ----------
    lat, lon, v_n, C_sn : slave mechanisation at the samples, shapes (n+1,), (n+1, 3), (n+1, 3, 3)
    lat_ref, lon_ref, h_ref, v_ref : master reference of the slave (lever arm applied)
    C_mn : ndarray, shape (n+1, 3, 3)
        Master attitude.
    omega_m : ndarray, shape (n+1, 3)
        Master inertial rate at the samples [rad/s].
    dtheta_s, dv_s, dtheta_m, dv_m : ndarray, shape (n, 3)
        Slave (bias-compensated) and master increments ending at samples 1..n.
    dt : ndarray, shape (n,)
        Increment intervals [s].
    C_sm_hat : ndarray, shape (3, 3)
        Current mounting estimate ``exp([mu_hat x])``.
    lever_arm : ndarray, shape (3,)
        r [m], master-body axes.
    span_factor : float
        k of the flexure displacement ``d = k (theta x r)`` (0: rigid).
    """

    lat: np.ndarray
    lon: np.ndarray
    v_n: np.ndarray
    C_sn: np.ndarray
    lat_ref: np.ndarray
    lon_ref: np.ndarray
    h_ref: np.ndarray
    v_ref: np.ndarray
    C_mn: np.ndarray
    omega_m: np.ndarray
    dtheta_s: np.ndarray
    dv_s: np.ndarray
    dtheta_m: np.ndarray
    dv_m: np.ndarray
    dt: np.ndarray
    C_sm_hat: np.ndarray
    lever_arm: np.ndarray
    span_factor: float = 0.0


class Measurement(NamedTuple):
    """One component's measurements over m windows.

    Attributes
    ----------
    z : ndarray, shape (m, p)
    blocks : dict
        State group (``phi, dv, pos, eps, nabla, a, theta, theta_dot, kg, ka``) -> H block
        (m, p, k); ``a`` multiplies both the residual mu and the flexure angle (slave
        axes), ``theta`` the flexure angle alone (master axes, the displacement), ``kg`` /
        ``ka`` the row-major 9-vectors of the slave gyro / accelerometer matrices ``S + M``.
    R : ndarray, shape (m, p, p)
    lag : ndarray, shape (m,)
        Time from the window's mean to the filter epoch [s].
    """

    z: np.ndarray
    blocks: dict
    R: np.ndarray
    lag: np.ndarray


def mean_samples(q, w0, w1):
    """Mean of q over samples w0+1..w1 of each window (q has a leading sample axis)."""
    cum = np.concatenate([np.zeros((1,) + q.shape[1:]), np.cumsum(q, axis=0)])
    n = (w1 - w0).reshape((-1,) + (1,) * (q.ndim - 1))
    return (cum[w1 + 1] - cum[w0 + 1]) / n


def sum_increments(q, w0, w1):
    """Sum of per-interval q over the intervals ending at samples w0+1..w1."""
    cum = np.concatenate([np.zeros((1,) + q.shape[1:]), np.cumsum(q, axis=0)])
    return cum[w1] - cum[w0]


def sample_lag(seg, w0, w1):
    cum_t = np.concatenate([[0.0], np.cumsum(seg.dt)])
    return cum_t[w1] - mean_samples(cum_t, w0, w1)


def increment_lag(seg, w0, w1):
    return 0.5 * sum_increments(seg.dt, w0, w1)


def eye_stack(m, p):
    return np.broadcast_to(np.eye(p), (m, p, p))


def window_spacing(seg, w0, w1):
    """Number of samples (m,) and mean sample spacing (m,) [s] of each window."""
    n = w1 - w0
    return n, sum_increments(seg.dt, w0, w1) / n


def lag_weights(n):
    """Lags j (L,) and weights (m, L) of a window mean's variance from an autocovariance.

    The mean of n samples of a stationary process with autocovariance R has the variance
    ``sum_{|j| < n} (n - |j|) R(j dt) / n^2`` = ``sum_j weight[j] R(j dt) / n^2`` over j >= 0.
    """
    j = np.arange(np.max(n))
    return j, np.clip(n[:, None] - j, 0, None) * np.where(j == 0, 1.0, 2.0)


def sandwich(G, var):
    """``G diag(var) G^T`` for G (m, p, 3) and var (3,) or (m, 3)."""
    var = np.asarray(var)
    return (G * var[..., None, :]) @ np.swapaxes(G, -1, -2)
