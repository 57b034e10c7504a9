"""Dynamics of the transfer filter: F of every filter step, process noise and P0.

:func:`sinsalign.errormodel.nav_error_F` without the height error (rows and columns of
``dh`` dropped), ``phi' += -C_sn eps``, ``dv' += C_sn nabla``, random-walk biases,
constant mu, the flexure's second-order Gauss-Markov model
``theta'' = -beta^2 theta - 2 beta theta' + w`` and, with the scale states,
``phi' += -C_sn K_g omega_ib^s``, ``dv' += C_sn K_a f^s``, and the master's
first-order Gauss-Markov errors ``x' = -x / tau + w`` (:mod:`sinsalign.transfer.master_error`).
"""

from __future__ import annotations

import numpy as np

from sinsalign import earth, kalman
from sinsalign.closed_loop import step_means, step_sums
from sinsalign.errormodel import nav_error_F
from sinsalign.transfer.master_error import ATT, POS, VEL, process_terms
from sinsalign.transfer.position_velocity import displacement_jacobians
from sinsalign.transfer.states import DV, EPS, MU, NABLA, PHI, THETA, THETA_DOT


def _scale_coupling(C_bn, u, bounds, T):
    """Step means (m, 3, 9) of ``C_bn kron(I, u_b^T)`` from per-interval increments u (n, 3)."""
    per_interval = np.einsum("kai,kj->kaij", C_bn[:-1], u).reshape(len(u), 3, 9)
    return step_sums(per_interval, bounds) / T[:, None, None]


def state_F(nav, dth, dv, bounds, layout, flexure, master_terms=()):
    """F (m, N, N) of every filter step from the slave mechanisation's step means.

    Returns F and the step lengths T (m,) [s]; dth, dv (n, 3) are the increments used;
    ``master_terms`` the master-error groups' :func:`~sinsalign.transfer.master_error.process_terms`.
    """
    T = step_sums(np.diff(nav.t), bounds)
    C_sn = step_means(nav.C_bn, bounds)
    f_n = step_sums(np.einsum("kij,kj->ki", nav.C_bn[:-1], dv), bounds) / T[:, None]
    F9 = nav_error_F(step_means(nav.lat, bounds), step_means(nav.h, bounds),
                     step_means(nav.v_n, bounds), f_n)
    F = np.zeros((len(T), layout.n, layout.n))
    F[:, :8, :8] = F9[:, :8, :8]
    F[:, PHI, EPS] = -C_sn
    F[:, DV, NABLA] = C_sn
    if layout.has_flex:
        F[:, THETA, THETA_DOT] = np.eye(3)
        F[:, THETA_DOT, THETA] = -np.diag(flexure.beta**2)
        F[:, THETA_DOT, THETA_DOT] = -np.diag(2.0 * flexure.beta)
    if layout.scale:
        F[:, PHI, layout.KG] = -_scale_coupling(nav.C_bn, dth, bounds, T)
        F[:, DV, layout.KA] = _scale_coupling(nav.C_bn, dv, bounds, T)
    for cols, rate, _ in master_terms:
        k = np.arange(cols.start, cols.stop)
        F[:, k, k] = rate
    return F, T


def discretize(F, GQG, T, master_terms, max_norm):
    """Phi, Q (m, N, N) of every step: the series (:func:`sinsalign.kalman.discretize`) on
    the coupled states, the master errors' closed form ``exp(-T / tau)``,
    ``sigma^2 (1 - exp(-2 T / tau))`` on theirs (they are decoupled, diagonal, and the
    batched products grow faster than N^3 past ~44 states)."""
    if not master_terms:
        return kalman.discretize(F, GQG, T, max_norm=max_norm)
    own = np.concatenate([np.arange(c.start, c.stop) for c, _, _ in master_terms])
    rest = np.setdiff1d(np.arange(F.shape[-1]), own)
    Phi_r, Q_r = kalman.discretize(F[:, rest[:, None], rest], GQG[rest[:, None], rest], T,
                                   max_norm=max_norm)
    Phi, Q = np.zeros_like(F), np.zeros_like(F)
    Phi[:, rest[:, None], rest], Q[:, rest[:, None], rest] = Phi_r, Q_r
    for cols, rate, psd in master_terms:
        k = np.arange(cols.start, cols.stop)
        decay = np.exp(rate * T)[:, None]                               # (m, 1)
        Phi[:, k, k] = decay
        # sigma^2 (1 - exp(-2 T / tau)) = psd (1 - decay^2) / (2 / tau); T psd when tau = inf
        Q[:, k, k] = psd * np.where(rate < 0, (1.0 - decay**2) / (-2.0 * min(rate, -1e-300)),
                                    T[:, None])
    return Phi, Q


def process_noise(priors, layout, flexure):
    """Continuous process noise ``G Qc G^T`` (N, N).

    The random walks of the slave (angle, velocity, biases), the flexure's drive
    ``4 beta^3 sigma^2`` and the master errors' ``2 sigma^2 / tau``.
    """
    q = np.zeros(layout.n)
    q[PHI], q[DV] = priors.arw**2, priors.vrw**2
    q[EPS], q[NABLA] = priors.eps_rw**2, priors.nabla_rw**2
    if layout.has_flex:
        q[THETA_DOT] = 4.0 * flexure.beta**3 * flexure.sigma_rad**2
    for cols, _, psd in process_terms(priors, layout):
        q[cols] = psd
    return np.diag(q)


def initial_covariance(priors, layout, flexure, C, lat_h, geometry):
    """Initial covariance with phi_0 = C_mn (mu + theta_0) + psi_m(0) + the master's white
    attitude noise; dv_0 and the position error likewise start as the master's.

    C is the master attitude C_mn, lat_h the slave's latitude and height and geometry
    the master rate and the lever arm ``(omega, r)`` at the start. Master-error states
    carried start stationary and fully correlated with the slave error they initialise.
    """
    lat, h = lat_h
    P_mu = np.diag(priors.sigma_mu0**2)
    P_th = np.zeros((3, 3)) if flexure is None else np.diag(flexure.sigma_rad**2)
    P = np.zeros((layout.n, layout.n))
    var_att, var_v = priors.sigma_att_master**2, priors.sigma_v_master**2
    P[PHI, PHI] = C @ (P_mu + P_th) @ C.T + np.diag(var_att + priors.sigma_att_master_white**2)
    P[DV, DV] = np.diag(var_v + priors.sigma_v_master_white**2)
    R_M, R_N = earth.radii(lat)
    to_rad = np.array([1.0 / (R_M + h), 1.0 / ((R_N + h) * np.cos(lat))])   # [dL, dlambda]/m
    var_pos = priors.sigma_pos_master_m**2
    P[6:8, 6:8] = np.diag(to_rad**2 * (var_pos + priors.sigma_pos_master_white_m**2))
    _master_P0(P, layout, var_att, var_v, var_pos, to_rad)
    P[EPS, EPS] = np.eye(3) * priors.sigma_eps0**2
    P[NABLA, NABLA] = np.eye(3) * priors.sigma_nabla0**2
    if layout.has_mu:
        P[MU, MU] = P_mu
        P[PHI, MU] = C @ P_mu
        P[MU, PHI] = P[PHI, MU].T
    if layout.has_flex:
        P[THETA, THETA] = P_th
        P[THETA_DOT, THETA_DOT] = np.diag(flexure.rate_var)
        P[PHI, THETA] = C @ P_th
        P[THETA, PHI] = P[PHI, THETA].T
    if flexure is not None:
        _displacement_P0(P, layout, flexure, C, geometry)
    if layout.scale:
        k = np.arange(layout.n_base, layout.n_scale_end)
        P[k, k] = priors.scale_variances()
    return P


def _master_P0(P, layout, var_att, var_v, var_pos, to_rad):
    """The master-error states' stationary variances and their correlation with the slave
    errors they initialise (in place); dr_m is [E, N] metres, the slave's [dL, dlambda]."""
    for group, slave, var in ((ATT, PHI, var_att), (VEL, DV, var_v)):
        cols = layout.extra(group)
        if cols is not None:
            P[cols, cols] = P[slave, cols] = P[cols, slave] = np.diag(var)
    cols = layout.extra(POS)
    if cols is not None:
        e, n = cols.start, cols.start + 1
        P[e, e] = P[n, n] = var_pos
        P[6, n] = P[n, 6] = var_pos * to_rad[0]
        P[7, e] = P[e, 7] = var_pos * to_rad[1]


def _displacement_P0(P, layout, flexure, C, geometry):
    """Add ``dv_0 = -(G_theta theta_0 + G_theta_dot theta_dot_0)`` to P (in place).

    theta_0 is also in phi_0 (``C_mn theta_0``), hence ``P[phi, dv]``.
    """
    _, G, G_dot = displacement_jacobians(C, *geometry, flexure.span_factor)
    P_th, P_thd = np.diag(flexure.sigma_rad**2), np.diag(flexure.rate_var)
    P[DV, DV] += G @ P_th @ G.T + G_dot @ P_thd @ G_dot.T
    P[PHI, DV] -= C @ P_th @ G.T
    P[DV, PHI] = P[PHI, DV].T
    if layout.has_flex:
        P[DV, THETA], P[DV, THETA_DOT] = -G @ P_th, -G_dot @ P_thd
        P[THETA, DV], P[THETA_DOT, DV] = P[DV, THETA].T, P[DV, THETA_DOT].T
