"""Transfer alignment of a slave SINS to a master INS (course notes 7.4): the filter.

:func:`transfer_align` runs one error-state Kalman filter, in closed-loop feedback
segments, over the slave's and the master's records with any matching scheme of
:mod:`sinsalign.transfer.schemes` and any state model of :mod:`sinsalign.transfer.states`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sinsalign.closed_loop import epoch_bounds, run_segments, segment_spans
from sinsalign.errors import InputError
from sinsalign.io import ImuRecord
from sinsalign.rotations import dcm_to_rotvec, rotvec_to_dcm
from sinsalign.strapdown import NavSolution
from sinsalign.transfer import bending as bend
from sinsalign.transfer.consistency import check_consistency
from sinsalign.transfer.dynamics import discretize, initial_covariance, process_noise, state_F
from sinsalign.transfer.master_error import master_extras, process_terms
from sinsalign.transfer.master_error import describe, readout as master_readout
from sinsalign.transfer.noise import match_noise
from sinsalign.transfer.priors import FlexureModel, TransferPriors
from sinsalign.transfer import latency as lat_state
from sinsalign.transfer.bus import bus_noise
from sinsalign.transfer.reference import MasterSource
from sinsalign.transfer.result import TransferResult
from sinsalign.transfer.schemes import COMPONENT_MODELS, NEEDS_MU, assemble, parse_scheme
from sinsalign.transfer.states import (DV, EPS, MODELS, MU, NABLA, PHI, THETA, THETA_DOT,
                                       make_layout)
from sinsalign.transfer.windows import SegmentData
from sinsalign.vibration import Vibration

MEASUREMENTS = ("average", "sample")
FILTER_PERIOD_RANGE_S = (0.01, 2.0)
#: Largest |F T| (infinity norm) handed to the series discretisation.
_SERIES_NORM = 0.5


class _SlaveState(NamedTuple):
    nav0: NavSolution          # slave state at the segment start
    eps: np.ndarray            # accumulated gyro bias estimate [rad/s]
    nabla: np.ndarray          # accumulated accelerometer bias estimate [m/s^2]
    C_sm_hat: np.ndarray       # mounting estimate, exp([mu_hat x])
    K_g: np.ndarray            # accumulated gyro S + M estimate (3, 3)
    K_a: np.ndarray            # accumulated accelerometer S + M estimate (3, 3)
    latency: float = 0.0       # accumulated latency estimate beyond the given [s]


class _Transfer:
    """The transfer filter as a :class:`sinsalign.closed_loop.SegmentModel`.

    ``ts`` (n+1,) are the slave's sample times, ``source`` the master's data there
    (:class:`sinsalign.transfer.reference.MasterSource`), ``ref`` its reference of the
    slave at the given latency (lat, lon, h, v_n, C_mn).
    """

    phi = PHI

    def __init__(self, ts, slave, source, layout, GQG, noise, components,
                 sample_mode, gravity, lever_arm, flexure, master_terms):
        self.ts, self.dtheta, self.dv, self.gravity = ts, slave.dtheta, slave.dv, gravity
        self.source, self.ref = source, source.ref
        self.latency = layout.extra(lat_state.GROUP[0])
        self.bending = layout.extra(bend.GROUP[0])
        # phi's covariance, and mu's where it is a state (its NEES over time).
        self.recorded = np.r_[np.arange(layout.n)[PHI], np.arange(layout.n)[MU] if layout.has_mu
                              else np.arange(0)]
        self.layout, self.GQG, self.noise, self.components = layout, GQG, noise, components
        self.sample_mode, self.lever_arm, self.flexure = sample_mode, lever_arm, flexure
        self.master_terms = master_terms

    def start(self, state, a):
        return state.nav0, state.eps, state.nabla, state.K_g, state.K_a

    def chunk_s(self, a, b):
        return 2.0 * (self.ts[b] - self.ts[a]) + 1.0

    def system(self, state, nav, dth, dvc, epochs):
        a, b = epochs[0], epochs[-1]
        local = epochs - a
        F, T = state_F(nav, dth, dvc, local, self.layout, self.flexure, self.master_terms)
        Phi, Q = discretize(F, self.GQG, T, self.master_terms, _SERIES_NORM)
        w1 = local[1:]
        w0 = w1 - 1 if self.sample_mode else local[:-1]
        ref, omega_m, dth_m, dv_m = self.source.at(a, b, state.latency)
        seg = SegmentData(
            nav.lat, nav.lon, nav.v_n, nav.C_bn, *ref, omega_m, dth, dvc, dth_m, dv_m,
            np.diff(self.ts[a:b + 1]), state.C_sm_hat, self.lever_arm,
            0.0 if self.flexure is None else self.flexure.span_factor)
        measurements = [COMPONENT_MODELS[c](seg, w0, w1, self.noise) for c in self.components]
        if self.latency is not None:
            measurements = lat_state.with_latency(measurements, self.components, seg, w0, w1)
        if self.bending is not None:
            measurements = bend.with_bending(measurements, seg, w0, w1)
        z, H, R = assemble(measurements, self.layout, F, state.C_sm_hat)
        return Phi, Q, z, H, R

    def feed_back(self, state, nav, epochs, x, steps):
        """Position, velocity and attitude into the slave; biases, K and mu accumulated;
        the flexure and master-error states carried on; the height reset to the master's
        reference."""
        layout, m, b = self.layout, len(steps.nis), epochs[-1]
        hist = (self.ts[epochs[1:]], steps.x, steps.var, steps.P_rec, steps.C_bn, steps.nis,
                np.broadcast_to(state.eps, (m, 3)), np.broadcast_to(state.nabla, (m, 3)),
                np.broadcast_to(state.C_sm_hat, (m, 3, 3)),
                np.broadcast_to(state.K_g, (m, 3, 3)), np.broadcast_to(state.K_a, (m, 3, 3)))
        scale = layout.scale
        new = _SlaveState(
            NavSolution(self.ts[b], nav.lat[-1] - x[6], nav.lon[-1] - x[7], self.ref[2][b],
                        nav.v_n[-1] - x[DV], steps.C_bn[-1]),
            state.eps + x[EPS], state.nabla + x[NABLA],
            rotvec_to_dcm(x[MU]) @ state.C_sm_hat if layout.has_mu else state.C_sm_hat,
            state.K_g + x[layout.KG].reshape(3, 3) if scale else state.K_g,
            state.K_a + x[layout.KA].reshape(3, 3) if scale else state.K_a,
            state.latency + (x[self.latency][0] if self.latency is not None else 0.0))
        kept = np.zeros_like(x)
        if layout.has_flex:
            kept[THETA], kept[THETA_DOT] = x[THETA], x[THETA_DOT]
        if self.bending is not None:
            kept[self.bending] = x[self.bending]
        for cols, _, _ in self.master_terms:
            kept[cols] = x[cols]
        return new, kept, hist


def _scale_result(xs, sig, K_g, K_a, layout):
    """Histories of the slave K estimates and sigmas (m, 3, 3), or Nones."""
    if not layout.scale:
        return dict.fromkeys(("gyro_matrix", "sigma_gyro_matrix", "accel_matrix",
                              "sigma_accel_matrix"))
    m = len(xs)
    return dict(gyro_matrix=K_g + xs[:, layout.KG].reshape(m, 3, 3),
                sigma_gyro_matrix=sig[:, layout.KG].reshape(m, 3, 3),
                accel_matrix=K_a + xs[:, layout.KA].reshape(m, 3, 3),
                sigma_accel_matrix=sig[:, layout.KA].reshape(m, 3, 3))


def _result(hist, model, P, sigma0, priors):
    t, xs, var, P_rec, C_fb, nis, eps, nabla, C_sm, K_g, K_a = (np.concatenate(h)
                                                                 for h in zip(*hist))
    P_phi = P_rec[:, :3, :3]
    sig = np.sqrt(var)
    layout = model.layout
    C_nm = np.swapaxes(model.ref[4][np.searchsorted(model.ts, t - 1e-9)], -1, -2)
    # The master's attitude error (ENU) in master-body axes, and its white output noise.
    var_att_m = np.einsum("kij,j,kij->ki", C_nm, priors.sigma_att_master**2, C_nm)
    white = priors.sigma_att_master_white**2
    if layout.has_mu:
        mu, var_mu = dcm_to_rotvec(rotvec_to_dcm(xs[:, MU]) @ C_sm), var[:, MU]
    else:
        # mu read off the aligned slave against the master's computed attitude,
        # log(C_mn_hat^T C_sn): error -C_nm dphi against the computed frame.
        mu = dcm_to_rotvec(C_nm @ C_fb)
        var_mu = np.diagonal(C_nm @ P_phi @ np.swapaxes(C_nm, -1, -2), axis1=1, axis2=2)
    frames = master_readout(layout, xs, sig, mu, var_mu, C_nm, P, var_att_m, white)
    flex = layout.has_flex
    kb = layout.extra(bend.GROUP[0])
    return dict(t=t, phi=xs[:, PHI], sigma_phi=sig[:, PHI],
                gyro_bias=eps + xs[:, EPS], sigma_gyro_bias=sig[:, EPS],
                accel_bias=nabla + xs[:, NABLA], sigma_accel_bias=sig[:, NABLA],
                theta=xs[:, THETA] if flex else None, sigma_theta=sig[:, THETA] if flex else None,
                bending=None if kb is None else xs[:, kb],
                sigma_bending=None if kb is None else sig[:, kb],
                C_sn=C_fb, nis=nis, sigma0=sigma0, P=P,
                P_mu=P_rec[:, 3:, 3:] if layout.has_mu else None,
                sensor_errors="bias+scale" if layout.scale else "bias", extras=layout.extras,
                C_mn=np.swapaxes(C_nm, -1, -2), master_error=describe(priors, layout), **frames,
                **_scale_result(xs, sig, K_g, K_a, layout))


def _check_inputs(slave_imu, master_imu, master_nav, lever_arm_m, scheme, model, flexure,
                  filter_period_s, measurement):
    for what, imu in (("slave_imu", slave_imu), ("master_imu", master_imu)):
        if not isinstance(imu, ImuRecord) and (imu is not None or what == "slave_imu"):
            raise ValueError(f"{what} must be an ImuRecord"
                             + (" or None" if what == "master_imu" else ""))
    if master_imu is not None and (len(master_imu) != len(slave_imu) or not np.allclose(
            master_imu.t, slave_imu.t, rtol=0.0, atol=1e-6)):
        raise InputError("master and slave IMU time stamps differ (resample one onto the other)")
    if not isinstance(master_nav, NavSolution):
        raise ValueError("master_nav must be a NavSolution")
    r = np.asarray(lever_arm_m, dtype=float)
    if r.shape != (3,) or not np.all(np.isfinite(r)):
        raise ValueError(f"lever arm must be 3 finite numbers [m], got {lever_arm_m!r}")
    components = parse_scheme(scheme)
    if model not in MODELS:
        raise ValueError(f"unknown state model {model!r}; use one of {', '.join(MODELS)}")
    if model == "nav" and NEEDS_MU.intersection(components):
        raise ValueError(f"scheme {scheme!r} needs the mounting misalignment: use model 'mu' "
                         "or 'flexure'")
    if model == "flexure" and flexure is None:
        raise ValueError("model 'flexure' needs a FlexureModel")
    if flexure is not None and not isinstance(flexure, FlexureModel):
        raise ValueError("flexure must be a FlexureModel or None")
    if measurement not in MEASUREMENTS:
        raise InputError(f"measurement must be one of {', '.join(MEASUREMENTS)}, "
                         f"got {measurement!r}")
    dt_imu = float(np.median(slave_imu.dt))
    lo, hi = FILTER_PERIOD_RANGE_S
    if not (np.isfinite(filter_period_s) and lo <= filter_period_s <= hi):
        raise InputError(f"filter period must be within [{lo}, {hi}] s, got {filter_period_s}")
    if filter_period_s < 0.999 * dt_imu:
        raise InputError(f"filter period {filter_period_s} s is shorter than the IMU "
                         f"interval {dt_imu:g} s")
    return r, components, dt_imu, max(1, int(round(filter_period_s / dt_imu)))


def transfer_align(slave_imu, master_imu, master_nav, lever_arm_m, scheme, priors, *,
                   model="mu", flexure=None, filter_period_s=0.1, measurement="average",
                   segment_s=5.0, gravity="j2", truth=None, sensor_errors="auto",
                   vibration=None, master_vibration=None, latency_s=0.0, latency=None,
                   bending=None):
    """Transfer alignment of a slave SINS to a master INS.

    Parameters
    ----------
    slave_imu : ImuRecord
        Slave increments (slave-body axes).
    master_imu : ImuRecord or None
        Master increments on the slave's stamps (master-body axes); None: the master as
        a bus delivers it, its rates and specific force derived from ``master_nav``
        (:mod:`sinsalign.transfer.bus`; its interpolation error goes into R).
    master_nav : NavSolution
        Master navigation solution (or truth) covering the record; interpolated
        onto the IMU samples when sampled otherwise (splines, attitude on SO(3)).
    lever_arm_m : array_like, shape (3,)
        Master IMU to slave IMU [m], master-body axes.
    scheme : str
        One of :data:`sinsalign.transfer.SCHEMES`.
    priors : TransferPriors
    model : {"nav", "mu", "flexure"}
        State model (see the notes).
    flexure : FlexureModel, optional
        Flexure statistics: states for ``model="flexure"``, measurement noise otherwise;
        its ``span_factor`` sets the slave's displacement ``d = k (theta x r)`` seen by
        position and velocity matching.
    filter_period_s : float
        Filter period, 0.01 to 2 s and not shorter than the IMU interval;
        rounded to a whole number of IMU intervals.
    measurement : {"average", "sample"}
        Measurements averaged over the filter period or sampled at its end.
    segment_s : float
        Length of the closed-loop feedback segments [s].
    gravity : {"j2", "somigliana"}
        Gravity model of the slave mechanisation.
    truth : TransferTruth, optional
        Known truth; the result then reports errors.
    sensor_errors : {"auto", "bias", "bias+scale"}
        Slave sensor-error states: the biases only, or also the 18 scale-factor /
        non-orthogonality states ``K = S + M`` of both triads (``phi' += -C_sn K_g
        omega_ib^s``, ``dv' += C_sn K_a f^s``; constant, priors from
        ``priors.sigma_*_scale`` / ``sigma_*_misalign``). ``"auto"`` carries them
        when any of those priors is non-zero (as :meth:`TransferPriors.from_grade`
        sets them): without them the filter is over-confident whenever the slave
        rotates fast (under 1.1 rad/s wing rock a 20 arcsec gyro non-orthogonality
        looks like a mounting misalignment).
    vibration : sinsalign.vibration.Vibration, optional
        The slave's vibration relative to the master (e.g. wing modes): its window-mean
        acceleration, rate, angle and velocity go into the R of the specific-force,
        rate, attitude and velocity rows. None: no vibration.
    master_vibration : sinsalign.vibration.Vibration, optional
        Airframe vibration shared by both IMUs (e.g. the engine's at the master): it
        cancels except through the sampled lever-arm term of specific-force matching,
        whose error goes into R.
    latency_s : float
        Bus latency of ``master_nav`` (stamped when received, valid that much earlier)
        [s], 0 to 1 s; only without ``master_imu``.
    latency : sinsalign.transfer.latency.LatencyModel, optional
        Estimate the latency as one more state (prior about ``latency_s``; only without
        ``master_imu``): :mod:`sinsalign.transfer.latency`.

    Returns
    -------
    TransferResult
        Its ``consistency`` says whether the data follow the filter's model
        (:func:`sinsalign.transfer.consistency.check_consistency`).

    Raises
    ------
    InputError
        For IMU records on different time stamps, a master navigation that does not
        cover the record, an IMU record of fewer than 4 samples, an unknown scheme or
        measurement forming, or a filter period outside 0.01 to 2 s or shorter than
        the IMU interval; without a master IMU also for a navigation with stamps not
        increasing, sampled below 5 Hz or with fewer than 16 samples, a latency outside
        0 to 1 s, and for a latency given or estimated with a master IMU.
    ValueError
        For arguments of the wrong type, an unknown state model or sensor-error set, a
        scheme that needs mu with ``model="nav"``, ``model="flexure"`` without a
        FlexureModel, or a segment shorter than the filter period.

    Notes
    -----
    One error-state Kalman filter serves every matching scheme of
    :mod:`sinsalign.transfer.schemes`; the state models are

    ``"nav"`` (14)
        the notes' ``[phi(3), dV(3), dL, dlambda, eps_b(3), nabla_b(3)]`` -- slave
        misalignment phi (ENU), velocity and horizontal position errors, slave gyro
        and accelerometer errors (slave-body axes). Only position / velocity
        matching; the mounting misalignment is read off the aligned slave attitude,
        ``mu = log(C_mn^T C_sn)``.
    ``"mu"`` (17)
        + the residual mounting misalignment ``d_mu`` (master-body axes, constant).
        A given :class:`FlexureModel` is then treated as time-correlated
        measurement noise: R grows by its white-equivalent variance
        ``S_theta(0) / T = 4 sigma^2 / (beta T)`` (at least ``sigma^2``) and, for
        rate matching, by the variance of the flexure rate; position and velocity R
        grow likewise by the slave's flexure displacement ``d = k (theta x r)`` and by
        its rate (the variance of its window mean,
        :func:`sinsalign.transfer.noise.mean_gm2_rate_var`).
    ``"flexure"`` (23)
        + the flexure angle and rate ``theta, theta_dot`` per axis, the
        second-order Gauss-Markov model ``theta'' = -beta^2 theta - 2 beta theta' + w``,
        ``beta = BETA_PER_TAU / tau`` (:mod:`sinsalign.gauss_markov`), PSD of w
        ``4 beta^3 sigma^2`` (stationary std sigma). The displacement ``d`` enters the
        position rows through theta and the velocity rows through theta and theta_dot
        (:func:`sinsalign.transfer.position_velocity.displacement_jacobians`).

    Each model optionally (``sensor_errors="bias+scale"``, or ``"auto"`` with non-zero
    scale priors) appends 18 constant states: the slave gyros' and accelerometers'
    scale-factor / non-orthogonality matrices ``K = S + M`` (row-major, slave-body
    axes), driving ``phi' += -C_sn K_g omega_ib^s`` and ``dv' += C_sn K_a f^s`` (F
    from the step means of ``C_sn kron(I, u^T)`` over the compensated increments u),
    with the rate / specific-force matching rows ``+ K omega`` / ``+ K f``. A common
    rotation of both triads' non-orthogonality looks exactly like a change of mu,
    so mu's sigma cannot fall below the prior of that rotation (~10-15 arcsec for a
    20 arcsec grade). Without these states a fast-rotating slave (1.1 rad/s wing
    rock) leaves mu biased by ~0.3 arcmin while the filter claims ~0.05 arcmin.

    The master's errors (``priors.sigma_*_master``, ``master_error_tau_s``) are first-order
    Gauss-Markov states appended last (:mod:`sinsalign.transfer.master_error`): its attitude
    error psi_m (3) whenever mu is a state, its velocity (3) / horizontal position (2) errors
    with velocity / position matching; only its white output noise is in R. ``mu`` is then
    relative to the master's true body frame, ``mu_computed = mu + C_nm psi_m`` to its
    computed one. ``master_error_tau_s = 0`` is the white model (no such states).

    Dynamics: :func:`sinsalign.errormodel.nav_error_F` without the height error
    (rows and columns of ``dh`` dropped), ``phi' += -C_sn eps``,
    ``dv' += C_sn nabla``, random-walk biases, constant mu.

    Initialisation: the slave starts from the master's attitude (``C_sm_hat = I``),
    its lever-arm-compensated velocity and position. Its initial misalignment is
    then ``phi_0 = C_mn (mu + theta_0) + psi_m``, so P0 carries the
    correlation ``P[phi, mu] = C_mn P_mu`` (and likewise for theta); its velocity
    error ``dv_0 = -C_mn (omega x d_0 + d_dot_0)`` carries the displacement rate
    (``P[dv, theta_dot]``; the initial displacement itself, millimetres, is left out of
    the position prior).

    Closed loop in segments (:func:`sinsalign.closed_loop.run_segments`, as the static
    filter :func:`sinsalign.static.kf.fine_align`): the slave increments are mechanised
    by :func:`sinsalign.strapdown.strapdown` over ``segment_s``; the filter runs over the
    segment's filter steps (Phi, Q and H built for all of them at once); at the segment's
    end phi, dv, dL, dlambda are fed back into the slave's state, the bias, K and mu
    estimates are accumulated (the next segment's increments are compensated,
    ``(I + K_hat)^-1 (d - b_hat dt)``, its measurements use ``C_sm_hat``) and those
    states zeroed; theta is not fed back. Both attitude-like errors
    are left (reference-axis) perturbations -- ``C_sn = exp([phi x]) C_sn_hat``,
    ``C_sm = exp([d_mu x]) C_sm_hat`` -- so a feedback keeps the unobservable
    direction of a rotation about a fixed axis (``phi = s C_mn e``, ``d_mu = s e``)
    the same in the new error coordinates and P needs no reset transformation.
    (An additive ``mu_hat + d_mu`` would turn that direction by ``mu_hat / 2``
    at each feedback, and the filter would make up information about it: tested.)
    The slave height is reset to the master's lever-arm-compensated height at every
    segment start, which holds the (unstable, unmodelled) vertical position channel.

    References
    ----------
    Course notes, section 7.4 (transfer alignment).
    """
    r, components, dt_imu, n_per = _check_inputs(
        slave_imu, master_imu, master_nav, lever_arm_m, scheme, model, flexure,
        filter_period_s, measurement)
    if not isinstance(priors, TransferPriors):
        raise ValueError("priors must be a TransferPriors")
    for name, v in (("vibration", vibration), ("master_vibration", master_vibration)):
        if v is not None and not isinstance(v, Vibration):
            raise ValueError(f"{name} must be a sinsalign.vibration.Vibration or None")
    if not (np.isfinite(segment_s) and segment_s >= n_per * dt_imu):
        raise ValueError("segment_s must be >= the filter period")
    latency_s = lat_state.check_latency(latency_s, "latency_s")
    if bending is not None and not isinstance(bending, bend.BendingModel):
        raise ValueError("bending must be a sinsalign.transfer.bending.BendingModel or None")
    if master_imu is not None and (latency_s or latency is not None):
        raise InputError("a bus latency (given or estimated) needs the master as the bus "
                         "delivers it: leave the master IMU out")
    ts = np.concatenate([[slave_imu.t0], slave_imu.t])
    extras = (master_extras(priors, model, components, r)
              + (() if latency is None else (lat_state.GROUP,))
              + (() if bending is None else (bend.GROUP,)))
    layout = make_layout(model, sensor_errors, priors.has_scale_errors, extras)
    T_filter = n_per * dt_imu
    GQG = process_noise(priors, layout, flexure)
    master_terms = process_terms(priors, layout)
    master_groups = [g for g, _ in extras]

    def run(start_s, spans):
        """The filter over ``spans`` with the bus data shifted by ``start_s``."""
        source = MasterSource(master_imu, master_nav, ts, r, gravity, start_s)
        ref, omega_m = source.ref, source.omega
        noise = match_noise(priors, flexure, model, T_filter, vibration, master_vibration,
                            master_groups)
        if master_imu is None:
            noise = bus_noise(noise, priors, source.bus.interpolation_sigmas(ts + start_s), r,
                              T_filter)
        flow = _Transfer(ts, slave_imu, source, layout, GQG, noise, components,
                         measurement == "sample", gravity, r, flexure, master_terms)
        P = initial_covariance(priors, layout, flexure, ref[4][0], (ref[0][0], ref[2][0]),
                               (omega_m[0], r))
        if latency is not None:
            lat_state.add_prior(P, GQG, layout, latency, ref, ts)
        if bending is not None:
            bend.add_prior(P, layout, bending)
        state = _SlaveState(NavSolution(ts[0], ref[0][0], ref[1][0], ref[2][0], ref[3][0],
                                        ref[4][0]), np.zeros(3), np.zeros(3), np.eye(3),
                            np.zeros((3, 3)), np.zeros((3, 3)))
        return (flow, np.sqrt(np.diag(P)),
                *run_segments(flow, bounds, spans, state, np.zeros(layout.n), P))

    bounds = epoch_bounds(len(slave_imu), n_per)
    n_seg = max(1, int(round(segment_s / T_filter)))
    # An estimated latency is fed back early (growing segments), and the filter is
    # linearised about a first pass's estimate over the first segment: 0.5 dL^2 of the
    # reference's second derivative (arc-minutes for 20 ms of wing rock) would bias mu.
    spans = segment_spans(len(bounds) - 1, n_seg, grow=latency is not None)
    start_s = latency_s
    if latency is not None:
        first = run(latency_s, [sp for sp in spans if sp[1] <= n_seg] or spans[:1])[2]
        start_s = float(np.clip(latency_s + first.latency, 0.0, lat_state.MAX_LATENCY_S))
    flow, sigma0, state, _, P, hist = run(start_s, spans)
    fields = _result(hist, flow, P, sigma0, priors)
    k = layout.extra(lat_state.GROUP[0])
    source = flow.source
    consistency = check_consistency(fields["nis"], scheme, T_filter, slave_imu,
                                    ImuRecord(slave_imu.t, source.dtheta, source.dv), r)
    return TransferResult(scheme=scheme, model=model, measurement=measurement,
                          filter_period_s=T_filter, t0=float(slave_imu.t0), truth=truth,
                          master_latency_s=latency_s if master_imu is None else None,
                          latency_s=None if k is None else start_s + state.latency,
                          sigma_latency_s=None if k is None else float(np.sqrt(P[k, k][0, 0])),
                          consistency=consistency, **fields)
