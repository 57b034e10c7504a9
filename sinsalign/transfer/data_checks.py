"""Direct checks of a transfer run's IMU records: does the slave see what the master sees?

Rigidly mounted (up to a small mounting misalignment ``C_sm``) at the lever arm r, the
slave's rates are ``C_sm`` times the master's and its specific force ``C_sm (f_m +
omega_dot x r + omega x (omega x r))``, at the same time stamps. :func:`diagnose` tests
that, vectorised on window means of the records (no filter run), and names the first
thing that does not hold: units, a time offset, the axes, a large mounting rotation,
the lever arm.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.spatial.transform import Rotation

from sinsalign.rotations import skew
from sinsalign.transfer.reference import sample_rates
from sinsalign.units import DEG

#: Averaging window of the checks [s] (washes out 5-30 Hz vibration).
DATA_WINDOW_S = 0.1
#: Rate excitation below which the rate-based checks say nothing [rad/s] (demeaned RMS).
MIN_RATE_RAD_S = 0.01
#: Master specific-force changes below which a record without rotation says nothing of
#: its axes [m/s^2] (demeaned RMS; a 0.5 m/s^2 acceleration and back gives 0.24, level
#: flight 0.001 on the master, whose noise the slave's vibration does not share).
MIN_ACCEL_MPS2 = 0.1
#: Magnitude ratios outside [1/UNIT_RATIO, UNIT_RATIO] are a units error.
UNIT_RATIO = 1.5
#: Largest time offset searched [s] (and at most a quarter of the record).
MAX_LAG_S = 30.0
#: Smallest time offset reported [IMU intervals].
MIN_LAG_SAMPLES = 2
#: Rotation between master and slave axes above which the mounting is not "small" [deg].
MAX_MOUNT_DEG = 3.0
#: A lever arm fits when its specific-force residual is within LEVER_FIT_RATIO times the
#: best fit's, or that times MIN_LEVER_MPS2 [m/s^2] (what the lever-arm terms of a
#: manoeuvre too gentle to show them stay below).
LEVER_FIT_RATIO = 3.0
MIN_LEVER_MPS2 = 0.05


class Finding(NamedTuple):
    """What the data checks found.

    Attributes
    ----------
    cause : {"units", "time-offset", "axes", "mounting", "lever-arm"}
    text : str
        One line naming the likely cause, with its numbers.
    """

    cause: str
    text: str


class _Windows:
    """Window means of both records over ``DATA_WINDOW_S``: rates (k, 3) [rad/s], specific
    forces (k, 3) [m/s^2], and the lever-arm matrix A (k, 3, 3) with
    ``omega_dot x r + omega x (omega x r) = A r`` (master rates, window means)."""

    def __init__(self, slave, master):
        ts = np.concatenate([[slave.t0], slave.t])
        dt = np.diff(ts)
        # At least 4 windows, however short the record.
        n = max(1, min(int(round(DATA_WINDOW_S / float(np.median(dt)))), len(dt) // 4))
        k = len(dt) // n
        edges = np.arange(k + 1) * n
        T = ts[edges[1:]] - ts[edges[:-1]]

        def mean(q):
            return q[:k * n].reshape(k, n, *q.shape[1:]).sum(axis=1) / T.reshape(
                (k,) + (1,) * (q.ndim - 1))

        self.w_s, self.w_m = mean(slave.dtheta), mean(master.dtheta)
        self.f_s, self.f_m = mean(slave.dv), mean(master.dv)
        # Centripetal: the mean of [w x]^2 = w w^T - |w|^2 I over each window's intervals.
        w = master.dtheta / dt[:, None]
        sq = np.einsum("ki,kj->kij", w, w) - np.einsum("ki,ki->k", w, w)[:, None, None] * np.eye(3)
        omega = sample_rates(master.dtheta, dt)
        d_omega = (omega[edges[1:]] - omega[edges[:-1]]) / T[:, None]
        self.A = skew(d_omega) + mean(sq * dt[:, None, None])
        self.n, self.T_s = n, float(np.median(T))
        self.dw_s = self.w_s - self.w_s.mean(axis=0)
        self.dw_m = self.w_m - self.w_m.mean(axis=0)


def _rms_norm(q):
    return float(np.sqrt(np.mean(np.sum(q**2, axis=-1))))


def diagnose(slave_imu, master_imu, lever_arm_m):
    """The likely reason the slave does not follow the master, from the IMU records alone.

    The checks, in order (the first finding is returned): units (slave to master ratio
    of the demeaned rate RMS, and of the mean specific force), a time offset (the lag of
    the best rate correlation under any rotation of the axes), axes (the rotation best
    taking master rates to slave rates: a signed permutation, a reflection, or a large
    angle), the lever arm (residual of the slave-minus-master specific force against
    ``A r`` for the given r, -r and the best-fitting r). The rate-based checks need a
    demeaned master rate RMS of at least :data:`MIN_RATE_RAD_S`; without it only units
    and swapped axes (:func:`_axes_without_rates`) can show.

    Parameters
    ----------
    slave_imu, master_imu : ImuRecord
        Increments on common stamps.
    lever_arm_m : ndarray, shape (3,)
        [m], master-body axes.

    Returns
    -------
    Finding or None
        None when the data show nothing wrong.
    """
    win = _Windows(slave_imu, master_imu)
    units = _units(win)
    if units:
        return Finding("units", units)
    if _rms_norm(win.dw_m) < MIN_RATE_RAD_S:
        return _axes_without_rates(win)
    lag = _time_offset(win, slave_imu, master_imu)
    if lag:
        return Finding("time-offset", lag)
    R, axes = _axes(win)
    if axes:
        return axes
    lever = _lever_arm(win, R, np.asarray(lever_arm_m, dtype=float))
    return Finding("lever-arm", lever) if lever else None


def _units(win):
    rate_m = _rms_norm(win.dw_m)
    if rate_m >= MIN_RATE_RAD_S:
        k = _rms_norm(win.dw_s) / rate_m
        if abs(np.log(k * DEG)) < np.log(UNIT_RATIO):
            return (f"slave angle increments in degrees, not radians (slave rates {k:.3g}x "
                    "the master's)")
        if abs(np.log(k / DEG)) < np.log(UNIT_RATIO):
            return (f"master angle increments in degrees, not radians (master rates "
                    f"{1 / k:.3g}x the slave's)")
        if abs(np.log(k)) > np.log(UNIT_RATIO):
            return f"angle increments in another unit (slave rates {k:.3g}x the master's)"
    # The mean specific force is about g on both, whatever the manoeuvre and the lever arm.
    k = np.linalg.norm(win.f_s.mean(axis=0)) / np.linalg.norm(win.f_m.mean(axis=0))
    if abs(np.log(k)) > np.log(UNIT_RATIO):
        return (f"velocity increments in another unit, m/s expected (slave specific force "
                f"{k:.3g}x the master's)")
    return None


def _rotation_score(C):
    """Largest trace of R^T C over proper rotations R (C (..., 3, 3)): the singular values'
    sum, the smallest taken negative when the best orthogonal matrix is a reflection."""
    U, s, Vt = np.linalg.svd(C)
    sign = np.sign(np.linalg.det(U @ Vt))
    return s[..., 0] + s[..., 1] + sign * s[..., 2]


def _lag_scores(w_s, w_m, lags, by_fft):
    """Cross-covariances ``C[L] = sum_t w_s(t) w_m(t - L)^T`` (len(lags), 3, 3) of demeaned
    series (n, 3), and their rotation scores normalised by the energies of the overlapping
    parts (a plain 1/n would pull the peak of a slow manoeuvre towards 0: 0.03 s at 0.2 Hz
    over 20 s). ``by_fft``: all nine cross-correlations by FFT (many lags), else one
    product per lag (a few)."""
    n = len(w_s)
    pos, neg = np.maximum(lags, 0), np.maximum(-lags, 0)
    if by_fft:
        S = np.fft.rfft(w_s, 2 * n, axis=0)
        M = np.fft.rfft(w_m, 2 * n, axis=0)
        C = np.fft.irfft(S[:, :, None] * np.conj(M[:, None, :]), 2 * n, axis=0)[lags % (2 * n)]
    else:
        C = np.array([w_s[p:n - q].T @ w_m[q:n - p] for p, q in zip(pos, neg)])
    e_s = np.concatenate([[0.0], np.cumsum(np.sum(w_s**2, axis=1))])
    e_m = np.concatenate([[0.0], np.cumsum(np.sum(w_m**2, axis=1))])
    energy = (e_s[n - neg] - e_s[pos]) * (e_m[n - pos] - e_m[neg])
    return C, _rotation_score(C) / np.sqrt(energy)


def _time_offset(win, slave, master):
    """The lag L [s] at which slave rates best match the master's L earlier, when not 0.

    Searched on the window means (up to :data:`MAX_LAG_S`, a quarter of the record), then
    sample by sample within a window of the best.
    """
    max_lag = int(min(len(win.dw_s) // 4, round(MAX_LAG_S / win.T_s)))
    if max_lag < 1:
        return None
    lags = np.arange(-max_lag, max_lag + 1)
    C, score = _lag_scores(win.dw_s, win.dw_m, lags, by_fft=True)
    # A periodic manoeuvre scores alike at peaks a period (or, turned by 180 deg, half a
    # period) apart: of the near-best peaks take those whose axes agree best, then the
    # nearest to 0.
    peak = np.flatnonzero((score >= np.roll(score, 1)) & (score >= np.roll(score, -1)))
    peak = peak[score[peak] >= 0.95 * score.max()]
    trace = np.trace(C[peak], axis1=1, axis2=2)
    peak = peak[trace >= trace.max() - 0.05 * np.abs(trace).max()]
    coarse = lags[peak[np.argmin(np.abs(lags[peak]))]]
    fine = coarse * win.n + np.arange(-win.n, win.n + 1)
    _, score = _lag_scores(slave.dtheta - slave.dtheta.mean(axis=0),
                           master.dtheta - master.dtheta.mean(axis=0), fine, by_fft=False)
    best = int(np.argmax(score))
    if abs(fine[best]) < MIN_LAG_SAMPLES:
        return None
    # Sub-sample peak: the parabola through the score at the best lag and its neighbours.
    y0, y1, y2 = score[max(best - 1, 0)], score[best], score[min(best + 1, len(fine) - 1)]
    den = y0 - 2.0 * y1 + y2
    lag_s = (fine[best] + (0.5 * (y0 - y2) / den if den < 0 else 0.0)) * float(
        np.median(slave.dt))
    # C peaks where w_s(t) = w_m(t - L): the slave shows at t what the master showed at t - L.
    return (f"time offset: the slave's data {'lag' if lag_s > 0 else 'lead'} the master's "
            f"by {abs(lag_s):.2f} s")


def _nearest_signed_permutation(R):
    idx = np.argmax(np.abs(R), axis=1)
    if len(set(idx)) != 3:
        return None
    P = np.zeros((3, 3))
    P[np.arange(3), idx] = np.sign(R[np.arange(3), idx])
    return P


def _swapped(R, unsigned=None):
    """A Finding when R is near a signed permutation other than the identity; the master
    axis ``unsigned`` (an index) is named without its sign (the data cannot tell it)."""
    P = _nearest_signed_permutation(R)
    if P is None or np.allclose(P, np.eye(3)) or np.linalg.norm(R - P) >= 0.35:
        return None
    names = [("+-" if j == unsigned else "-" if P[i, j] < 0 else "+") + "xyz"[j]
             for i, j in enumerate(np.argmax(np.abs(P), axis=1))]
    return Finding("axes", "swapped or sign-flipped axes: slave x, y, z follow master "
                           + ", ".join(names))


def _axes_without_rates(win):
    """Swapped axes told by the specific forces alone, for a record without rotation.

    Without rotation the lever-arm terms vanish and ``f_s = C_sm f_m``: the proper
    rotation best taking the master's mean specific force (gravity) and its changes (an
    acceleration, a deceleration) to the slave's. Two directions fix it up to the sign of
    the third axis, so only a swap is reported, from changes of at least
    :data:`MIN_ACCEL_MPS2`.
    """
    df_s = win.f_s - win.f_s.mean(axis=0)
    df_m = win.f_m - win.f_m.mean(axis=0)
    if _rms_norm(df_m) < MIN_ACCEL_MPS2:
        return None
    g_s, g_m = win.f_s.mean(axis=0), win.f_m.mean(axis=0)
    M = df_s.T @ df_m / np.sum(df_m**2) + np.outer(g_s, g_m) / (g_m @ g_m)
    U, _, Vt = np.linalg.svd(M)
    return _swapped(U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt,
                    unsigned=int(np.argmax(np.abs(Vt[2]))))


def _axes(win):
    """The orthogonal R taking master rates to slave rates (w_s = R w_m), and a Finding.

    Rates exciting two axes or more fix R up to a reflection; exciting one, they fix only
    the image of that axis, and R is the rotation about it (with or without a reflection
    keeping it) that fits the specific forces best (:func:`_best_turn`). Of the
    candidates the one under which the specific forces fit best (lever arm free) is taken.
    """
    sv = np.linalg.svd(win.dw_m, compute_uv=False) / np.sqrt(len(win.dw_m))
    U, _, Vt = np.linalg.svd(win.dw_s.T @ win.dw_m)
    flip = np.diag([1.0, 1.0, -1.0])
    R0 = U @ Vt if np.linalg.det(U @ Vt) > 0 else U @ flip @ Vt
    # The reflection through the master's least excited direction (it keeps the others).
    H = np.eye(3) - 2.0 * np.outer(Vt[2], Vt[2])
    if sv[1] >= MIN_RATE_RAD_S:
        candidates = np.array([R0, R0 @ H])
    else:
        candidates = np.array([_best_turn(win, R0, Vt[0]), _best_turn(win, R0 @ H, Vt[0])])
    R = candidates[np.argmin(_lever_fits(win, candidates)[1])]
    swap = _swapped(R)
    if swap:
        return R, swap
    if np.linalg.det(R) < 0:
        return R, Finding("axes", "slave axes are a left-handed frame against the master's")
    angle = np.degrees(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))
    if angle > MAX_MOUNT_DEG:
        return R, Finding("mounting", f"slave axes turned from the master's by {angle:.3g} "
                                      "deg, beyond the filter's small mounting misalignment")
    return R, None


def _best_turn(win, R0, u):
    """The R = R0 Rot(u, a) under which the specific forces fit best, lever arm free.

    ``R^T f_s = Rot(u, -a) g``, ``g = R0^T f_s``, is ``p + cos(a) q + sin(a) (g x u)`` (p, q
    the parts of g along and across u), so the residual of ``R^T f_s - f_m`` after the
    least-squares lever arm and bias is a quadratic form in ``(1, cos a, sin a)``: three
    least-squares residuals give it at every angle (searched every 0.05 deg).
    """
    g = win.f_s @ R0
    p = np.outer(g @ u, u)
    parts = np.stack([p - win.f_m, g - p, np.cross(g, u)])        # (3, k, 3)
    parts = parts - parts.mean(axis=1, keepdims=True)
    A = win.A - win.A.mean(axis=0)
    Q = np.linalg.qr(A.reshape(-1, 3))[0]
    flat = parts.reshape(3, -1).T                                  # (3k, 3)
    resid = flat - Q @ (Q.T @ flat)
    a = np.radians(np.arange(0.0, 360.0, 0.05))
    v = np.stack([np.ones_like(a), np.cos(a), np.sin(a)])
    best = a[np.argmin(np.einsum("in,ij,jn->n", v, resid.T @ resid, v))]
    return R0 @ Rotation.from_rotvec(best * u).as_matrix()


def _lever_fits(win, R, r=None):
    """Fit ``R^T f_s - f_m = A r + b`` (b: the slave's accelerometer bias, constant) for
    each candidate R (c, 3, 3).

    Returns the lever arms (c, 3) (the given ``r``, or the least-squares ones) and the RMS
    residuals (c,) [m/s^2].
    """
    d = np.einsum("kj,cji->cki", win.f_s, R) - win.f_m
    d = d - d.mean(axis=1, keepdims=True)
    A = win.A - win.A.mean(axis=0)
    if r is None:
        r = np.linalg.lstsq(A.reshape(-1, 3), d.reshape(len(R), -1).T, rcond=None)[0].T
    else:
        r = np.broadcast_to(r, (len(R), 3))
    e = d - np.einsum("kij,cj->cki", A, r)
    return r, np.sqrt(np.mean(np.sum(e**2, axis=2), axis=1))


def _lever_arm(win, R, r):
    """A finding when the given lever arm does not fit the slave's specific force."""
    R = R[None]
    r_fit, j_fit = (v[0] for v in _lever_fits(win, R))
    floor = LEVER_FIT_RATIO * max(j_fit, MIN_LEVER_MPS2)
    if _lever_fits(win, R, r)[1][0] < floor:
        return None
    fit = ", ".join(f"{v:.2f}" for v in np.round(r_fit, 2) + 0.0)
    if _lever_fits(win, R, -r)[1][0] < floor:
        return f"lever arm of the wrong sign: the slave's specific force fits -r = ({fit}) m"
    return f"lever arm does not fit the slave's specific force, which fits r = ({fit}) m"
