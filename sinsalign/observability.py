"""Observability of linear systems: PWCS rank, SVD degree, covariance degree.

Public names
------------
Segment
    One constant piece ``(F, H, duration_s)`` of a piece-wise constant system.
observability_matrix, total_observability_matrix, stripped_observability_matrix
    ``O``, the TOM and the SOM.
som_condition
    Whether the SOM has the TOM's rank.
numerical_rank, svd_observability, SvdObservability
    Rank, SVD degree of observability per state, unobservable directions.
covariance_run
    The Kalman covariance recursion behind the covariance degree.
RANK_RTOL
    Default relative rank tolerance.

Notes
-----
Piece-wise constant systems (PWCS, Goshen-Meskin & Bar-Itzhack 1992): on
segments j = 1..r the model ``x' = F_j x``, ``y = H_j x`` is constant and lasts
``T_j``. With ``O_j = [H_j; H_j F_j; ...; H_j F_j^(n-1)]`` and
``Phi_j = exp(F_j T_j)`` the *total observability matrix* (TOM) is::

    Q_r = [O_1; O_2 Phi_1; O_3 Phi_2 Phi_1; ...]

and the system is observable iff ``rank Q_r = n``. The *stripped* matrix (SOM)
``[O_1; O_2; ...; O_r]`` has the same rank when ``null(O_j) ⊂ null(F_j)`` for
every j (:func:`som_condition`).

Scaling. States of different units (misalignments [rad], gyro biases [rad/s],
accelerometer biases [m/s^2]) differ by orders of magnitude, so ranks and SVDs
are computed on the *scaled* system ``z = x / s`` (``s`` the prior 1-sigma of
each state, i.e. ``Q -> Q diag(s)``), and each row of the scaled TOM is
normalised to unit length (every derivative of every measurement weighted
alike). Neither step changes the rank or the null space; both make the
numerical rank decision clean: the rank is the number of singular values above
``rtol`` times the largest.

SVD degree of observability: with ``Q z = y``, ``z = sum_i (u_i^T y / s_i) v_i``;
each singular value (descending) is given to the not yet assigned state with
the largest ``|v_i|`` component, so every state gets one singular value,
normalised by the largest. The null-space values go first to the states that
pivoted QR finds dominant in the null space.

Covariance degree: ``eta_i = sigma_i(0) / sigma_i(end)`` from the discrete
Kalman covariance recursion (the notes' P0/Pk is ``eta**2``); ``eta ~ 1``
means the measurements taught the filter nothing about state i.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.linalg import expm, qr, solve

from sinsalign import kalman

#: Default relative tolerance of the numerical rank (on the scaled, row-normalised TOM).
RANK_RTOL = 1e-10
#: Relative size of a scaled null-space coefficient printed in a direction.
_PRINT_RTOL = 1e-6


class Segment(NamedTuple):
    """One constant piece of a PWCS.

    Attributes
    ----------
    F : ndarray, shape (n, n)
        Dynamics [1/s].
    H : ndarray, shape (m, n)
        Measurement matrix.
    duration_s : float
        Length of the segment [s] (the last segment's length is not used).
    """

    F: np.ndarray
    H: np.ndarray
    duration_s: float


def _check_system(F, H):
    F = np.asarray(F, dtype=float)
    H = np.asarray(H, dtype=float)
    if F.ndim != 2 or F.shape[0] != F.shape[1]:
        raise ValueError(f"F must be square (n, n), got shape {F.shape}")
    if H.ndim != 2 or H.shape[1] != F.shape[0]:
        raise ValueError(f"H must be (m, {F.shape[0]}), got shape {H.shape}")
    if not (np.all(np.isfinite(F)) and np.all(np.isfinite(H))):
        raise ValueError("F and H must be finite")
    return F, H


def _check_segments(segments):
    if len(segments) == 0:
        raise ValueError("at least one segment is needed")
    out = []
    for seg in segments:
        F, H = _check_system(seg.F, seg.H)
        if not np.isfinite(seg.duration_s) or seg.duration_s < 0:
            raise ValueError(f"segment duration must be finite and >= 0, got {seg.duration_s}")
        out.append(Segment(F, H, float(seg.duration_s)))
    if len({seg.F.shape for seg in out}) != 1:
        raise ValueError("all segments must have the same number of states")
    return out


def observability_matrix(F, H):
    """Observability matrix of one constant segment.

    Parameters
    ----------
    F : ndarray, shape (n, n)
    H : ndarray, shape (m, n)

    Returns
    -------
    O : ndarray, shape (m * n, n)
        ``[H; H F; ...; H F^(n-1)]``.
    """
    F, H = _check_system(F, H)
    blocks = [H]
    for _ in range(F.shape[0] - 1):
        blocks.append(blocks[-1] @ F)
    return np.vstack(blocks)


def total_observability_matrix(segments):
    """TOM ``[O_1; O_2 Phi_1; O_3 Phi_2 Phi_1; ...]`` of a PWCS.

    Parameters
    ----------
    segments : sequence of Segment

    Returns
    -------
    Q : ndarray, shape (sum_j m_j * n, n)
    """
    segments = _check_segments(segments)
    Phi = np.eye(segments[0].F.shape[0])
    blocks = []
    for seg in segments:
        blocks.append(observability_matrix(seg.F, seg.H) @ Phi)
        Phi = expm(seg.F * seg.duration_s) @ Phi
    return np.vstack(blocks)


def stripped_observability_matrix(segments):
    """SOM ``[O_1; O_2; ...]``; same rank as the TOM if :func:`som_condition` holds.

    Returns
    -------
    Q : ndarray, shape (sum_j m_j * n, n)
    """
    segments = _check_segments(segments)
    return np.vstack([observability_matrix(seg.F, seg.H) for seg in segments])


def _check_scale(scale, n):
    scale = np.asarray(scale, dtype=float)
    if scale.shape != (n,):
        raise ValueError(f"scale must have shape ({n},), got {scale.shape}")
    if not np.all(np.isfinite(scale) & (scale > 0)):
        raise ValueError("scale (prior sigmas) must be finite and > 0")
    return scale


def _normalise_rows(A):
    norms = np.linalg.norm(A, axis=1, keepdims=True)
    return np.divide(A, norms, out=np.zeros_like(A), where=norms > 0)


def _scaled_svd(Q, scale):
    """SVD of the scaled, row-normalised Q: singular values / largest, and V^T."""
    Q = np.asarray(Q, dtype=float)
    if Q.ndim != 2 or not np.all(np.isfinite(Q)):
        raise ValueError("Q must be a finite 2-D array")
    scale = _check_scale(scale, Q.shape[1])
    _, s, Vt = np.linalg.svd(_normalise_rows(Q * scale))
    s = np.concatenate([s, np.zeros(Q.shape[1] - s.size)])
    if s[0] == 0:
        raise ValueError("Q is zero: nothing is observed")
    return s / s[0], Vt


def numerical_rank(Q, scale, rtol=RANK_RTOL):
    """Rank of Q on the scaled system (see the module docstring).

    Parameters
    ----------
    Q : ndarray, shape (p, n)
    scale : ndarray, shape (n,)
        Prior 1-sigma of each state, in its unit.
    rtol : float
        Singular values above ``rtol`` times the largest count.
    """
    s, _ = _scaled_svd(Q, scale)
    return int(np.sum(s > rtol))


def som_condition(segments, scale, rtol=RANK_RTOL, atol=1e-6):
    """Whether ``null(O_j) ⊂ null(F_j)`` for every segment (then rank SOM = rank TOM).

    Checked on the scaled system: ``|F_z N_j| <= atol |F_z|`` with ``N_j`` an
    orthonormal null-space basis of the scaled ``O_j`` and ``F_z = S^-1 F_j S``.

    Parameters
    ----------
    segments : sequence of Segment
    scale : ndarray, shape (n,)
        Prior 1-sigma of each state.
    rtol : float
        Rank tolerance for each ``O_j``.
    atol : float
        Relative bound on ``|F_z N_j|``.

    Returns
    -------
    bool
    """
    segments = _check_segments(segments)
    scale = _check_scale(scale, segments[0].F.shape[0])
    for seg in segments:
        s, Vt = _scaled_svd(observability_matrix(seg.F, seg.H), scale)
        N = Vt[np.sum(s > rtol):].T
        Fz = seg.F * scale / scale[:, None]
        if np.linalg.norm(Fz @ N) > atol * np.linalg.norm(Fz):
            return False
    return True


@dataclass(frozen=True)
class SvdObservability:
    """Rank, singular values and unobservable directions of a TOM.

    Attributes
    ----------
    rank : int
    singular_values : ndarray, shape (n,)
        Descending, divided by the largest (scaled, row-normalised TOM).
    degree : ndarray, shape (n,)
        Normalised singular value each state maps to (state order).
    null_space : ndarray, shape (n, n - rank)
        Unobservable directions in SI state units; column k has 1 at state
        ``pivots[k]`` and 0 at the other pivots.
    pivots : tuple of int
        The state each null direction is normalised on.
    """

    rank: int
    singular_values: np.ndarray
    degree: np.ndarray
    null_space: np.ndarray
    pivots: tuple

    def directions(self, state_names, scale):
        """The null directions as text, e.g. ``'nabla_y = 1 : phi_E -0.102'``.

        Parameters
        ----------
        state_names : sequence of str, length n
        scale : ndarray, shape (n,)
            The prior sigmas the analysis used; terms whose scaled size
            (coefficient / scale) is below 1e-6 of the largest are left out.

        Returns
        -------
        list of str
        """
        state_names = list(state_names)
        out = []
        for k, p in enumerate(self.pivots):
            col = self.null_space[:, k]
            z = np.abs(col / scale)
            terms = [f"{state_names[j]} {col[j]:+.4g}" for j in range(col.size)
                     if j != p and z[j] > _PRINT_RTOL * z.max()]
            out.append(f"{state_names[p]} = 1 : " + ", ".join(terms))
        return out


def _canonical_null_space(null_z, scale):
    """Pivoted basis of the scaled null space, returned in SI units."""
    _, _, piv = qr(null_z.T, pivoting=True)
    piv = piv[: null_z.shape[1]]
    B_z = solve(null_z.T[:, piv], null_z.T)          # (k, n), identity at piv
    B = B_z * scale / scale[piv][:, None]
    return B.T, tuple(int(p) for p in piv)


def _assign_degrees(s, Vt, rank, pivots):
    """Greedy map of singular values to states (module docstring)."""
    n = s.size
    degree = np.empty(n)
    free = np.ones(n, dtype=bool)
    for p, value in zip(pivots, s[rank:][::-1]):
        degree[p] = value
        free[p] = False
    for i in range(rank):
        j = np.flatnonzero(free)[np.argmax(np.abs(Vt[i, free]))]
        degree[j] = s[i]
        free[j] = False
    return degree


def svd_observability(Q, scale, rtol=RANK_RTOL):
    """Rank, SVD degree of observability per state and unobservable directions.

    Parameters
    ----------
    Q : ndarray, shape (p, n)
        Observability matrix (TOM or SOM).
    scale : ndarray, shape (n,)
        Prior 1-sigma of each state [its SI unit].
    rtol : float
        Relative rank tolerance.

    Returns
    -------
    SvdObservability
    """
    s, Vt = _scaled_svd(Q, scale)
    rank = int(np.sum(s > rtol))
    scale = np.asarray(scale, dtype=float)
    if rank == s.size:
        null_space, pivots = np.zeros((s.size, 0)), ()
    else:
        null_space, pivots = _canonical_null_space(Vt[rank:].T, scale)
    return SvdObservability(rank, s, _assign_degrees(s, Vt, rank, pivots), null_space, pivots)


def covariance_run(Phi, Qd, H, R, P0):
    """Covariance recursion of a Kalman filter that measures at every step.

    ``P- = Phi P Phi^T + Qd``, then the Joseph-form update with ``H``, ``R``
    (:func:`sinsalign.kalman.predict` / :func:`sinsalign.kalman.update`; the
    covariance does not depend on the data, so a zero state and measurement
    are passed).

    Parameters
    ----------
    Phi, Qd : ndarray, shape (k, n, n)
        Transition and process noise of each step.
    H : ndarray, shape (m, n)
    R : ndarray, shape (m, m)
        Measurement noise covariance.
    P0 : ndarray, shape (n, n)
        Initial covariance.

    Returns
    -------
    sigma : ndarray, shape (k + 1, n)
        sqrt(diag P) at the start and after each update.
    P : ndarray, shape (n, n)
        The final covariance.
    """
    Phi, Qd, H, R, P = (np.asarray(a, dtype=float) for a in (Phi, Qd, H, R, P0))
    n = P.shape[0]
    if Phi.ndim != 3 or Phi.shape[1:] != (n, n) or Qd.shape != Phi.shape:
        raise ValueError(f"Phi and Qd must both be (k, {n}, {n}), got {Phi.shape}, {Qd.shape}")
    if H.ndim != 2 or H.shape[1] != n or R.shape != (H.shape[0],) * 2:
        raise ValueError(f"H must be (m, {n}) and R (m, m), got {H.shape}, {R.shape}")
    x, z = np.zeros(n), np.zeros(H.shape[0])
    sigma = [np.sqrt(np.diag(P))]
    for Phi_k, Q_k in zip(Phi, Qd):
        x, P = kalman.predict(x, P, Phi_k, Q_k)
        x, P, _ = kalman.update(x, P, z, H, R)
        sigma.append(np.sqrt(np.diag(P)))
    return np.array(sigma), P
