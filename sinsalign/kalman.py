"""Discrete Kalman filter machinery shared by the alignment filters.

The continuous model ``x' = F x + G w`` with white noise of PSD ``Qc`` is
discretised over a filter period ``T`` into ``x_k = Phi x_{k-1} + w_k``,
``E[w_k w_k^T] = Q``::

    Phi = expm(F T),    Q = int_0^T expm(F s) G Qc G^T expm(F s)^T ds.

Two ways are offered, both for one matrix or a stack ``(m, n, n)``:

* :func:`van_loan` -- the exact matrix-exponential construction of Van Loan
  (1978), used as the reference;
* :func:`discretize` -- the course notes' series (7.2, Kalman filter)
  ``Phi = I + T F + T^2 F^2 / 2! + ...`` and ``Q = T M_1 + T^2 / 2! M_2 + ...``
  with ``M_1 = G Qc G^T``, ``M_{i+1} = F M_i + (F M_i)^T``, truncated when the
  next terms no longer change the sums; it is a few batched matrix products,
  many times faster than a batched ``expm`` for the stacks a time-varying
  filter needs.

:func:`predict` and :func:`update` (Joseph form) work on plain arrays with
few numpy calls, since they run once per filter step;
:class:`KalmanFilter` wraps them and keeps the innovation statistics needed
for NIS checks.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.linalg import expm


def _check_model(F, GQG, T):
    F = np.asarray(F, dtype=float)
    GQG = np.asarray(GQG, dtype=float)
    if F.ndim < 2 or F.shape[-1] != F.shape[-2]:
        raise ValueError(f"F must be square (n, n) or a stack (m, n, n), got shape {F.shape}")
    if GQG.shape[-2:] != F.shape[-2:]:
        raise ValueError(f"G Qc G^T must have F's shape {F.shape[-2:]}, got {GQG.shape}")
    T = np.asarray(T, dtype=float)
    if not np.all(np.isfinite(T)) or np.any(T <= 0):
        raise ValueError("filter period T must be finite and positive")
    if not (np.all(np.isfinite(F)) and np.all(np.isfinite(GQG))):
        raise ValueError("F and G Qc G^T must be finite")
    shape = np.broadcast_shapes(F.shape[:-2], GQG.shape[:-2], T.shape)
    n = F.shape[-1]
    return (np.broadcast_to(F, shape + (n, n)), np.broadcast_to(GQG, shape + (n, n)),
            np.broadcast_to(T, shape)[..., None, None])


def van_loan(F, GQG, T):
    """Exact discretisation by Van Loan's matrix exponential.

    Parameters
    ----------
    F : ndarray, shape (n, n) or (m, n, n)
        Continuous dynamics matrix [1/s].
    GQG : ndarray, shape (n, n) or (m, n, n)
        Continuous process-noise PSD mapped to the state, ``G Qc G^T``.
    T : float or ndarray, shape (m,)
        Filter period [s].

    Returns
    -------
    Phi, Q : ndarray, shape of F broadcast with GQG and T
        Transition matrix and discrete process-noise covariance.
    """
    F, GQG, T = _check_model(F, GQG, T)
    n = F.shape[-1]
    # Q is linear in GQG: scale it to F's size so expm's normwise accuracy
    # is not lost on noise PSDs that are 1e-14 next to g.
    scale = np.max(np.abs(F * T), axis=(-2, -1), keepdims=True) + 1.0
    q_norm = np.max(np.abs(GQG * T), axis=(-2, -1), keepdims=True)
    q_scale = np.where(q_norm > 0, scale / np.where(q_norm > 0, q_norm, 1.0), 1.0)
    M = np.zeros(F.shape[:-2] + (2 * n, 2 * n))
    M[..., :n, :n] = -F * T
    M[..., :n, n:] = GQG * (T * q_scale)
    M[..., n:, n:] = np.swapaxes(F, -1, -2) * T
    B = expm(M)
    Phi = np.swapaxes(B[..., n:, n:], -1, -2)
    Q = Phi @ B[..., :n, n:] / q_scale
    return Phi, 0.5 * (Q + np.swapaxes(Q, -1, -2))


def discretize(F, GQG, T, rtol=1e-15, max_terms=40, max_norm=None):
    """Series discretisation of the course notes, vectorised over a stack.

    Parameters
    ----------
    F, GQG, T
        As in :func:`van_loan`.
    rtol : float
        Stop when the largest new term of both series is below ``rtol`` times
        the largest entry of its sum (over the whole stack).
    max_terms : int
        Upper bound on the number of terms; reaching it raises, since it means
        ``F T`` is too large for the series (use :func:`van_loan`, or ``max_norm``).
    max_norm : float, optional
        Scaling and squaring: when the largest ``|F T|`` (infinity norm) of the stack
        exceeds it, the series runs over ``T / 2^s`` with ``|F T| / 2^s <= max_norm``
        and ``s`` squarings ``Q = Phi Q Phi^T + Q``, ``Phi = Phi Phi`` follow.

    Returns
    -------
    Phi, Q : ndarray
        As in :func:`van_loan`.
    """
    F, GQG, T = _check_model(F, GQG, T)
    s = 0
    if max_norm is not None:
        norm = np.max(np.sum(np.abs(F), axis=-1), axis=-1) * T[..., 0, 0]
        s = int(max(0, np.ceil(np.log2(np.max(norm) / max_norm))))
    d, c = _split_constant(F, GQG)
    A, G = F[..., d[:, None], d], GQG[..., d[:, None], d]
    Phi_dd, Q_dd, S1 = _series(A, G, T / 2**s, rtol, max_terms)
    # Constant states c (no dynamics, no noise): Phi = [[e^{AT}, S1(T) B T], [0, I]], Q = 0
    # on their rows; the series runs on the dynamic block alone (the scale states of the
    # transfer filter are 18 of its 41).
    Phi_dc = S1 @ F[..., d[:, None], c] * (T / 2**s)
    for _ in range(s):
        Q_dd = Phi_dd @ Q_dd @ np.swapaxes(Phi_dd, -1, -2) + Q_dd
        Phi_dc = Phi_dd @ Phi_dc + Phi_dc
        Phi_dd = Phi_dd @ Phi_dd
    n = F.shape[-1]
    Phi = np.broadcast_to(np.eye(n), F.shape).copy()
    Q = np.zeros(F.shape)
    Phi[..., d[:, None], d] = Phi_dd
    Phi[..., d[:, None], c] = Phi_dc
    Q[..., d[:, None], d] = Q_dd
    return Phi, Q


def _split_constant(F, GQG):
    """Indices of the dynamic states and of the constant ones (F and G Qc G^T rows zero
    over the whole stack; nothing drives them, so they only feed the others)."""
    n = F.shape[-1]
    driven = (np.abs(F).reshape(-1, n, n).max(axis=(0, 2))
              + np.abs(GQG).reshape(-1, n, n).max(axis=(0, 2))) > 0
    return np.flatnonzero(driven), np.flatnonzero(~driven)


def _series(F, GQG, T, rtol, max_terms):
    """Phi, Q and ``S1 = sum_j (F T)^j / (j + 1)!`` (so that ``int_0^T e^{F s} ds = S1 T``)."""
    FT = F * T
    Phi_term = np.broadcast_to(np.eye(F.shape[-1]), F.shape).copy()
    Phi = Phi_term.copy()
    S1 = Phi_term.copy()
    M = GQG * T            # T^i / i! M_i, starting at i = 1
    Q = M.copy()
    for i in range(2, max_terms + 1):
        Phi_term = FT @ Phi_term / (i - 1)
        FM = FT @ M
        M = (FM + np.swapaxes(FM, -1, -2)) / i
        Phi += Phi_term
        S1 += Phi_term / i
        Q += M
        if (np.max(np.abs(Phi_term), initial=0.0) <= rtol * np.max(np.abs(Phi))
                and np.max(np.abs(M), initial=0.0) <= rtol * max(np.max(np.abs(Q)), 1e-300)):
            return Phi, Q, S1
    raise ValueError("series discretisation did not converge: |F T| too large, use van_loan")


class Innovation(NamedTuple):
    """Innovation of one measurement update.

    Attributes
    ----------
    y : ndarray, shape (p,)
        Innovation ``z - H x_prior``.
    S : ndarray, shape (p, p)
        Its predicted covariance ``H P H^T + R``.
    nis : float
        Normalised innovation squared ``y^T S^-1 y`` (chi-square with p dof).
    """

    y: np.ndarray
    S: np.ndarray
    nis: float


def predict(x, P, Phi, Q):
    """Time update ``x = Phi x``, ``P = Phi P Phi^T + Q``.

    Parameters
    ----------
    x : ndarray, shape (n,)
    P, Phi, Q : ndarray, shape (n, n)

    Returns
    -------
    x, P : ndarray
        New arrays; P is exactly symmetric.
    """
    P = Phi @ P @ Phi.T + Q
    return Phi @ x, 0.5 * (P + P.T)


def update(x, P, z, H, R):
    """Measurement update with the Joseph-form covariance.

    ``K = P H^T S^-1``, ``x = x + K (z - H x)``,
    ``P = (I - K H) P (I - K H)^T + K R K^T`` -- symmetric and positive
    semi-definite for any gain, so rounding does not destroy P over the
    tens of thousands of steps of an alignment.

    Parameters
    ----------
    x : ndarray, shape (n,)
    P : ndarray, shape (n, n)
    z : ndarray, shape (p,)
    H : ndarray, shape (p, n)
    R : ndarray, shape (p, p)

    Returns
    -------
    x, P : ndarray
        Updated estimate and covariance (new arrays).
    innovation : Innovation
    """
    PHt = P @ H.T
    S = H @ PHt + R
    y = z - H @ x
    # S is small (p x p) and well conditioned; its inverse serves both the gain and the
    # NIS, and costs less per call than a solve (this runs tens of thousands of times).
    S_inv = np.linalg.inv(S)
    K = PHt @ S_inv
    A = np.eye(len(x)) - K @ H
    P = A @ P @ A.T + K @ R @ K.T
    return x + K @ y, 0.5 * (P + P.T), Innovation(y, S, float(y @ S_inv @ y))


class KalmanFilter:
    """A linear Kalman filter holding its estimate and covariance.

    Parameters
    ----------
    x0 : array_like, shape (n,)
        Initial estimate.
    P0 : array_like, shape (n, n)
        Initial covariance (symmetric positive semi-definite).

    Attributes
    ----------
    x : ndarray, shape (n,)
    P : ndarray, shape (n, n)
    """

    def __init__(self, x0, P0):
        x0 = np.array(x0, dtype=float)
        P0 = np.array(P0, dtype=float)
        if x0.ndim != 1 or P0.shape != (len(x0), len(x0)):
            raise ValueError(f"P0 must be (n, n) for x0 of length n, got {x0.shape} and {P0.shape}")
        if not (np.all(np.isfinite(x0)) and np.all(np.isfinite(P0))):
            raise ValueError("x0 and P0 must be finite")
        if not np.allclose(P0, P0.T, rtol=0.0, atol=1e-12 * np.max(np.abs(P0))):
            raise ValueError("P0 must be symmetric")
        self.x = x0
        self.P = 0.5 * (P0 + P0.T)

    @property
    def sigma(self):
        """Standard deviations sqrt(diag P), shape (n,)."""
        return np.sqrt(np.diag(self.P))

    def predict(self, Phi, Q):
        """Propagate over one filter period (see :func:`predict`)."""
        self.x, self.P = predict(self.x, self.P, Phi, Q)

    def update(self, z, H, R):
        """Process one measurement (see :func:`update`); returns its :class:`Innovation`."""
        self.x, self.P, innovation = update(self.x, self.P, z, H, R)
        return innovation


def per_axis(value):
    """A per-axis prior as a float array of shape (3,); a scalar applies to every axis."""
    return np.broadcast_to(np.asarray(value, dtype=float), (3,)).copy()


def check_priors(what, *values):
    """Raise ValueError unless every prior sigma and noise density in ``values`` (scalars or
    arrays) is finite and >= 0; ``what`` names the priors in the message."""
    flat = np.concatenate([np.ravel(np.asarray(v, dtype=float)) for v in values])
    if not np.all(np.isfinite(flat)) or np.any(flat < 0):
        raise ValueError(f"{what} must be finite and >= 0")
