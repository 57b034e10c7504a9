"""The master data's bus latency as a filter state: its prior, drift and measurement rows.

The bus delivers the master's navigation ``L`` seconds after it was valid, stamped with
its receive time, so the master at slave time ``t`` is the bus sample stamped ``t + L``.
The filter evaluates the reference at ``t + L_hat`` and carries the residual
``dL = L - L_hat`` as the optional state group ``"latency"``
(:class:`sinsalign.transfer.states.Layout` ``extras``), fed back into ``L_hat`` at every
segment end like the sensor biases. Every measurement is ``z = slave - ref(t + L_hat)``
and ``ref(t + L) = ref(t + L_hat) + dL d ref / dt``, so each component's latency column is
``+ d ref / dt`` averaged over its window as the component averages:

position
    the rate of the reference latitude and longitude [rad/s];
velocity
    the reference acceleration (lever-arm terms included) [m/s^2];
attitude-matrix
    the body rate of ``C_ref = C_mn C_sm_hat`` over the n-frame, slave axes
    (``C_ref(t + dL) = C_ref exp([omega dL x])``);
attitude
    the rate of the reference's Euler angles;
angular-rate
    the window mean of the angular acceleration, ``C_ms_hat (omega(e) - omega(s)) / T``;
acceleration
    the window mean of the specific force's derivative,
    ``C_ms_hat (f_lev(e) - f_lev(s)) / T``, ``f_lev = f + omega_dot x r + omega x (omega x r)``.

Derivatives of sampled quantities are second-order central differences over the slave
samples (one-sided at the ends); tests/sinsalign/transfer/test_latency.py checks every
column against finite differences of the measurement in the latency.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sinsalign.errors import InputError
from sinsalign.rotations import dcm_to_euler, dcm_to_rotvec
from sinsalign.transfer.reference import sample_rates
from sinsalign.transfer.states import DV, PHI, POS
from sinsalign.transfer.windows import mean_samples, sum_increments

#: The optional state group of the latency (``Layout.extras`` entry).
GROUP = ("latency", ("latency_s",))
#: Largest latency a bus may have, given or estimated [s].
MAX_LATENCY_S = 1.0


class LatencyModel(NamedTuple):
    """Prior and drift of the latency state.

    Attributes
    ----------
    sigma0_s : float
        Prior sigma of the latency about its start value [s].
    rw_s_per_sqrt_s : float
        Random-walk density of a slowly varying latency [s/sqrt(s)] (0: constant).
    """

    sigma0_s: float = 0.05
    rw_s_per_sqrt_s: float = 0.0


def check_latency(latency_s, what="--master-latency-s"):
    """A latency [s] as a float, or a one-line InputError unless 0 <= latency <= 1 s."""
    value = float(latency_s)
    if not (np.isfinite(value) and 0.0 <= value <= MAX_LATENCY_S):
        raise InputError(f"{what} must be within [0, {MAX_LATENCY_S:g}] s, got {latency_s}")
    return value


def add_prior(P, Q, layout, model, ref, ts):
    """Put the latency's prior and drift into P and Q (in place), with its initial coupling.

    The slave starts from the reference at ``t0 + L_hat``, where all its measurements are
    zero: ``0 = -C_mn^T phi_0 + d_mu + omega^m dL`` (attitude), ``0 = dv_0 + v_dot dL``,
    ``0 = [dL, dlambda]_0 + [L_dot, lambda_dot] dL``, so
    ``phi_0 += C_mn omega^m dL``, ``dv_0 -= v_dot dL``, ``pos_0 -= [L_dot, lambda_dot] dL``
    (75 arcmin of roll for 20 ms of a 1.1 rad/s wing rock: left out, the filter reads it
    as mounting misalignment). ``ref`` is the reference (lat, lon, h, v_n, C_mn) at the
    samples ``ts``.
    """
    k = layout.extra(GROUP[0])
    t = ts[:4] - ts[0]
    g = np.zeros(layout.n)
    g[PHI] = ref[4][0] @ _body_rate(ref[4][:4], t)[0]
    g[DV] = -_rate_of(ref[3][:4], t)[0]
    g[POS] = -_rate_of(np.column_stack([ref[0][:4], np.unwrap(ref[1][:4])]), t)[0]
    var = model.sigma0_s**2
    P += var * np.outer(g, g)
    P[k, :] += var * g
    P[:, k] += var * g[:, None]
    P[k, k] = var
    Q[k, k] = model.rw_s_per_sqrt_s**2


def _times(seg):
    return np.concatenate([[0.0], np.cumsum(seg.dt)])


def _rate_of(q, t):
    """d q / dt of samples q (n+1, ...) at times t, second order (one-sided at the ends)."""
    return np.gradient(q, t, axis=0, edge_order=2)


def _body_rate(C, t):
    """Body rate of the rotations C (n+1, 3, 3) over their reference frame [rad/s]."""
    C_T = np.swapaxes(C, -1, -2)
    w = np.empty(C.shape[:-1])
    w[1:-1] = dcm_to_rotvec(C_T[:-2] @ C[2:]) / (t[2:] - t[:-2])[:, None]
    # Ends: the interior central differences extrapolated linearly (second order).
    w[0], w[-1] = 2.0 * w[1] - w[2], 2.0 * w[-2] - w[-3]
    return w


def _position(seg, w0, w1):
    lat_lon = np.column_stack([seg.lat_ref, np.unwrap(seg.lon_ref)])
    return mean_samples(_rate_of(lat_lon, _times(seg)), w0, w1)


def _velocity(seg, w0, w1):
    return mean_samples(_rate_of(seg.v_ref, _times(seg)), w0, w1)


def _attitude_matrix(seg, w0, w1):
    return mean_samples(_body_rate(seg.C_mn @ seg.C_sm_hat, _times(seg)), w0, w1)


def _attitude(seg, w0, w1):
    euler = np.unwrap(np.stack(dcm_to_euler(seg.C_mn @ seg.C_sm_hat), -1), axis=0)
    return mean_samples(_rate_of(euler, _times(seg)), w0, w1)


def _window_change(seg, w0, w1, q):
    """``C_ms_hat (q(e) - q(s)) / T`` of samples q (n+1, 3), master axes."""
    T = sum_increments(seg.dt, w0, w1)
    return (q[w1] - q[w0]) @ seg.C_sm_hat / T[:, None]


def _angular_rate(seg, w0, w1):
    return _window_change(seg, w0, w1, seg.omega_m)


def _acceleration(seg, w0, w1):
    r, w = seg.lever_arm, seg.omega_m
    f_lev = (sample_rates(seg.dv_m, seg.dt) + np.cross(_rate_of(w, _times(seg)), r)
             + np.cross(w, np.cross(w, r)))
    return _window_change(seg, w0, w1, f_lev)


#: The latency column of each component: ``column(seg, w0, w1) -> (m, p)``.
COLUMNS = {"position": _position, "velocity": _velocity, "attitude-matrix": _attitude_matrix,
           "attitude": _attitude, "angular-rate": _angular_rate, "acceleration": _acceleration}


def with_latency(measurements, components, seg, w0, w1):
    """The measurements with their ``"latency"`` block (m, p, 1) added."""
    return [mm._replace(blocks={**mm.blocks, GROUP[0]: COLUMNS[c](seg, w0, w1)[..., None]})
            for mm, c in zip(measurements, components)]
