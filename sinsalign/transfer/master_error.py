"""The master INS's error in the transfer filter: first-order Gauss-Markov states.

A master INS's attitude, velocity and position errors are slowly varying (initial alignment
error, gyro-drift growth, the Schuler oscillation), so white measurement noise would average
them out. The filter carries them instead as first-order Gauss-Markov states of stationary
std sigma and correlation time tau (``x' = -x / tau + w``, PSD of w ``2 sigma^2 / tau``;
a random constant for ``tau = inf``), as optional state groups
(:attr:`sinsalign.transfer.states.Layout.extras`), all ENU:

``master_att_epoch`` (3) ``psi_m``
    the master's attitude error, the phi convention: ``C_mn_hat = exp(-[psi x]) C_mn``.
    Carried whenever mu is a state or velocity / position matching has a lever arm. The
    slave starts from the master's attitude, so ``phi_0 = C_mn (mu + theta_0) + psi_m(0)``;
    attitude-matrix matching ``z = -C_ref^T (phi - psi_m) + da`` (Euler matching
    ``-M^-1 (phi - psi_m) + ...``), i.e. ``H_psi = -H_phi``. The lever-arm compensation
    turns with the computed attitude: ``v_ref_hat = v_m_hat + (I - [psi x]) u``,
    ``u = C_mn (omega x r)``, so velocity matching gets ``-[u x] psi_m`` (5.5 m/s of lever-arm
    velocity in 0.5 Hz wing rock at 5 m: 0.8 mm/s per 0.5 arcmin, a systematic signal a
    filter must not read as the slave's tilt), position matching ``-D [d_n x] psi_m``.
``master_vel_epoch`` (3) ``dv_m``
    the master's velocity error, with velocity matching: ``z = dv - dv_m + ...``.
``master_pos_epoch`` (2) ``dr_m``
    its horizontal position error [m, E N], with position matching:
    ``z = [dL, dlambda] - D dr_m + ...``.

Measurements are window means; each master-error block is the regression of the window mean
on the state at the filter epoch (:func:`gm1_window`): ``H = a H_0``, and R gets the rest,
``(c - a^2) H_0 diag(sigma^2) H_0^T`` -- so the blocks refer to the epoch's state (hence the
``_epoch`` group names: no lag correction). ``tau -> inf``: ``a = 1`` and nothing in R;
``tau`` much shorter than the sample spacing: ``a -> 0`` and R gets the white average.
A group not carried (``tau = 0``, the white model of old, or a sigma of zero) puts its whole
variance ``H_0 diag(sigma^2) H_0^T`` into R per filter period. Only the master's output noise
(``TransferPriors.sigma_*_master_white``) is white in either case.

With ``psi_m`` a state, ``mu`` is the mounting relative to the master's TRUE body frame. The
master's COMPUTED body frame is ``C_mc,n = C_mn_hat``, so the slave relative to it is
``C_mn_hat^T C_sn = C_mn^T exp([psi x]) C_mn C_sm = exp([(C_nm psi) x]) C_sm``:
``mu_c = mu + C_nm psi_m`` (master-body axes), what the data alone can show.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sinsalign import earth
from sinsalign.errormodel import nav_error_F
from sinsalign.kalman import van_loan
from sinsalign.rotations import dcm_to_rotvec, rotvec_to_dcm
from sinsalign.transfer.states import MU
from sinsalign.units import ARCSEC
from sinsalign.transfer.windows import lag_weights, sandwich, window_spacing

ATT, VEL, POS = "master_att_epoch", "master_vel_epoch", "master_pos_epoch"
GROUP_STATES = {ATT: ("psi_m_E", "psi_m_N", "psi_m_U"),
                VEL: ("dv_m_E", "dv_m_N", "dv_m_U"),
                POS: ("dr_m_E", "dr_m_N")}


class MasterNoise(NamedTuple):
    """The master's correlated error as the measurement models see it (SI, ENU).

    Attributes
    ----------
    var_att, var_v : ndarray, shape (3,)
        Stationary variances of the attitude [rad^2] and velocity [m^2/s^2] errors.
    var_pos : float
        Of the horizontal position error [m^2].
    tau_s : float
        Correlation time [s] (inf: random constants).
    groups : frozenset of str
        The groups carried as states (the others go into R as white).
    """

    var_att: np.ndarray
    var_v: np.ndarray
    var_pos: float
    tau_s: float
    groups: frozenset


def master_noise(priors, groups):
    """:class:`MasterNoise` of the priors with the state groups ``groups`` carried."""
    return MasterNoise(priors.sigma_att_master**2, priors.sigma_v_master**2,
                       float(priors.sigma_pos_master_m) ** 2, float(priors.master_error_tau_s),
                       frozenset(groups))


def master_extras(priors, model, components, lever_arm_m):
    """The master-error state groups a filter carries, as ``Layout.extras`` pairs.

    None with ``master_error_tau_s = 0`` (the white model); the attitude error whenever mu
    is a state or the lever-arm terms of velocity / position matching carry it, the
    velocity / position errors with velocity / position matching, each only when its sigma
    is non-zero.
    """
    if priors.master_error_tau_s == 0:
        return ()
    lever = bool({"velocity", "position"} & set(components)) and np.any(lever_arm_m != 0)
    wanted = {ATT: (model != "nav" or lever) and np.any(priors.sigma_att_master > 0),
              VEL: "velocity" in components and np.any(priors.sigma_v_master > 0),
              POS: "position" in components and priors.sigma_pos_master_m > 0}
    return tuple((g, GROUP_STATES[g]) for g in (ATT, VEL, POS) if wanted[g])


def process_terms(priors, layout):
    """Diagonal F [1/s] and PSD q of the carried groups: ``(slice, -1/tau, 2 sigma^2/tau)``."""
    tau = priors.master_error_tau_s
    var = {ATT: priors.sigma_att_master**2, VEL: priors.sigma_v_master**2,
           POS: np.full(2, priors.sigma_pos_master_m**2)}
    out = []
    for group, _ in layout.extras:
        if group in var:
            rate = 0.0 if np.isinf(tau) else 1.0 / tau
            out.append((layout.extra(group), -rate, 2.0 * var[group] * rate))
    return out


def gm1_window(tau_s, n, dt):
    """A first-order GM's window mean regressed on its last sample.

    The mean y of n samples spaced dt ending at the epoch, with correlation
    ``rho_j = exp(-j dt / tau)``: ``E[y x] = a sigma^2``, ``a = sum_{j<n} rho_j / n``, and
    ``var y = c sigma^2``, ``c = sum_{|j|<n} (n - |j|) rho_j / n^2``.

    Parameters
    ----------
    tau_s : float
        Correlation time [s], > 0 (inf allowed).
    n : ndarray of int, shape (m,)
    dt : ndarray, shape (m,)
        Sample spacing [s].

    Returns
    -------
    a, resid : ndarray, shape (m,)
        The regression gain and the residual variance ``c - a^2`` per unit variance.
    """
    j, weight = lag_weights(n)
    rho = np.exp(-j[None, :] * dt[:, None] / tau_s)                  # (m, L)
    inside = j[None, :] < n[:, None]
    a = np.sum(rho * inside, axis=1) / n
    c = np.sum(weight * rho, axis=1) / n**2
    return a, np.maximum(c - a**2, 0.0)


def master_rows(seg, w0, w1, master, group, H0):
    """H block (or None) and R (m, p, p) of the master error ``group`` in some rows.

    ``H0`` (m, p, k) maps the master error (ENU) into the rows' z (before windowing).
    """
    var = {ATT: master.var_att, VEL: master.var_v, POS: np.full(2, master.var_pos)}[group]
    if group not in master.groups:
        return None, sandwich(H0, var)
    n, dt = window_spacing(seg, w0, w1)
    a, resid = gm1_window(master.tau_s, n, dt)
    return a[:, None, None] * H0, sandwich(H0, resid[:, None] * var)


def free_inertial_sigmas(grade, att0_rad, vel0_mps, pos0_m, duration_s, lat_rad, h_m, v_n,
                         rotation_rad=0.0):
    """Largest 1-sigma errors of a free-inertial INS over a record, from its error model.

    The 9-state navigation error model (:func:`sinsalign.errormodel.nav_error_F`, level flight
    ``f = [0, 0, g]`` at ``v_n``, vertical channel included) with the grade's constant gyro
    and accelerometer biases (turn-on and instability, plus the scale-factor and
    non-orthogonality errors under the Earth rate and g; isotropic so body axes do not
    matter), their instability random walks and the angle / velocity random walks,
    propagated exactly from the initial sigmas over 64 steps of the record; the largest std
    per axis. The gyros' ``K = S + M`` turn a net rotation Theta into an attitude error
    ``K Theta`` (a 450 deg turn with 2 arcsec non-orthogonality: 16 arcsec of tilt): an extra
    gyro bias ``sqrt(s^2 + 2 m^2) rotation / duration`` (one gyro row's K per unit rotation)
    reaches it at the record's end.

    Parameters
    ----------
    grade : sinsalign.sensors.ImuGrade
    att0_rad, vel0_mps, pos0_m : array_like, shape (3,)
        Initial errors (1 sigma) ENU [rad], [m/s], [m].
    duration_s : float
    lat_rad, h_m : float
    v_n : array_like, shape (3,)
        Velocity [m/s] ENU.
    rotation_rad : float
        Largest net rotation of the body over the record [rad] (e.g. the largest
        ``|sum dtheta|``).

    Returns
    -------
    att_rad, vel_mps : ndarray, shape (3,)
    pos_m : float
        Largest horizontal position std [m].
    """
    R_M, R_N = earth.radii(lat_rad)
    g = float(earth.gravity_somigliana(lat_rad, h_m))
    F = np.zeros((15, 15))
    F[:9, :9] = nav_error_F(lat_rad, h_m, np.asarray(v_n, float), np.array([0.0, 0.0, g]))
    F[0:3, 9:12] = -np.eye(3)
    F[3:6, 12:15] = np.eye(3)
    eps, nabla = grade.bias_sigmas(earth.OMEGA_IE, g)
    k_row = np.hypot(grade.gyro_scale_ppm * 1e-6, np.sqrt(2.0) * grade.gyro_misalign_arcsec
                     * ARCSEC)
    eps = np.hypot(eps, k_row * rotation_rad / duration_s)
    to_rad = np.array([1.0 / (R_M + h_m), 1.0 / ((R_N + h_m) * np.cos(lat_rad)), 1.0])
    pos0 = np.asarray(pos0_m, float)[[1, 0, 2]] * to_rad
    P = np.diag(np.concatenate([np.asarray(att0_rad, float)**2, np.asarray(vel0_mps, float)**2,
                                pos0**2, np.full(3, eps**2), np.full(3, nabla**2)]))
    q = np.concatenate([np.full(3, grade.arw_rad_rts**2), np.full(3, grade.vrw_mps_rts**2),
                        np.zeros(3), np.full(3, grade.gyro_instability_rw**2),
                        np.full(3, grade.accel_instability_rw**2)])
    Phi, Q = van_loan(F, np.diag(q), duration_s / 64)
    peak = np.diag(P).copy()
    for _ in range(64):
        P = Phi @ P @ Phi.T + Q
        peak = np.maximum(peak, np.diag(P))
    std = np.sqrt(peak)
    pos_m = max(std[6] / to_rad[0], std[7] / to_rad[1])
    return std[0:3], std[3:6], float(pos_m)


def readout(layout, xs, sig, mu, var_mu, C_nm, P, var_att_body, white):
    """mu against the master's true and computed body frames, and the psi_m history.

    Models with mu get ``mu`` (the state: the true frame) and ``mu_c = mu + C_nm psi_hat``;
    ``"nav"`` gets ``mu`` read off against the computed frame (``mu_c``, its variance
    ``var_mu`` exact) and ``mu = mu_c - C_nm psi_hat``. The histories hold no covariance
    between mu (or phi) and psi_m, so a sigma combining them is bounded by the sum of the
    sigmas (``sum_j |C_ij| sigma_j`` for a rotation); the final computed-frame sigma of the
    models with mu is exact, from the final P.

    Parameters
    ----------
    layout : Layout
    xs, sig : ndarray, shape (m, N)
        State estimates and sigmas at the epochs.
    mu, var_mu : ndarray, shape (m, 3)
        Models with mu: the state's mu and variance; ``"nav"``: the read-off and its
        variance against the computed frame [rad], [rad^2].
    C_nm : ndarray, shape (m, 3, 3)
        The master's computed attitude, transposed.
    P : ndarray, shape (N, N)
        Final covariance.
    var_att_body : ndarray, shape (m, 3)
        Variance of the master's correlated attitude error in master-body axes [rad^2] (for
        the white model, where it is no state).
    white : float
        Variance of its white output noise [rad^2] (part of the computed frame at an epoch).

    Returns
    -------
    dict
        ``mu, sigma_mu`` (true frame), ``mu_computed`` (m, 3), ``sigma_mu_computed`` (3,) at
        the last epoch, ``psi_master, sigma_psi_master`` (m, 3) or None.
    """
    cols = layout.extra(ATT)
    psi = None if cols is None else xs[:, cols]
    out = dict(psi_master=psi, sigma_psi_master=None if cols is None else sig[:, cols])
    if cols is None:                # no psi state: its error is uncorrelated with the rest
        if layout.has_mu:
            return dict(out, mu=mu, sigma_mu=np.sqrt(var_mu), mu_computed=mu,
                        sigma_mu_computed=np.sqrt(var_mu[-1] + var_att_body[-1] + white))
        sigma_mu = np.sqrt(var_mu + var_att_body + white)
        return dict(out, mu=mu, sigma_mu=sigma_mu, mu_computed=mu,
                    sigma_mu_computed=np.sqrt(var_mu[-1] + white))
    psi_b = np.einsum("kij,kj->ki", C_nm, psi)
    if layout.has_mu:
        J = np.zeros((3, layout.n))
        J[:, MU], J[:, cols] = np.eye(3), C_nm[-1]
        return dict(out, mu=mu, sigma_mu=np.sqrt(var_mu),
                    mu_computed=dcm_to_rotvec(rotvec_to_dcm(psi_b) @ rotvec_to_dcm(mu)),
                    sigma_mu_computed=np.sqrt(np.diag(J @ P @ J.T) + white))
    sigma_c = np.sqrt(var_mu + white)
    sigma_psi_b = np.einsum("kij,kj->ki", np.abs(C_nm), out["sigma_psi_master"])
    return dict(out, mu=dcm_to_rotvec(rotvec_to_dcm(-psi_b) @ rotvec_to_dcm(mu)),
                sigma_mu=sigma_c + sigma_psi_b, mu_computed=mu, sigma_mu_computed=sigma_c[-1])


def describe(priors, layout):
    """The master-error model as summary values: sigmas (ENU; arcsec, m/s, m), ``tau_s``
    (None: infinite), the white part of R and the state groups carried."""
    tau = priors.master_error_tau_s
    return {"sigma_pos_m": float(priors.sigma_pos_master_m),
            "sigma_v_mps": [float(v) for v in priors.sigma_v_master],
            "sigma_att_arcsec": [float(v / ARCSEC) for v in priors.sigma_att_master],
            "tau_s": None if np.isinf(tau) else float(tau),
            "white": {"pos_m": float(priors.sigma_pos_master_white_m),
                      "v_mps": float(priors.sigma_v_master_white),
                      "att_arcsec": float(priors.sigma_att_master_white / ARCSEC)},
            "states": [g for g, _ in layout.extras if g in GROUP_STATES]}
