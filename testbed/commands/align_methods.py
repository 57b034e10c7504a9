"""The static methods of ``sins-testbed align``, each as one :class:`Estimate` with its sigma.

Every method starts from the inertial-frame (i0) coarse attitude and reports the attitude
at the last sample with a covariance against the truth: the static limit its grade's
biases set plus the noise the record holds (:mod:`sinsalign.static.accuracy`). Where the
grade's east gyro bias puts heading beyond the small-angle regime the heading variance is
inf: "no bound", never a number. Each estimate also carries a history (the estimate and
its sigma against time) for the picture and the report.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from sinsalign import earth
from sinsalign.errormodel import STATIC_STATE_NAMES
from sinsalign.io import ImuRecord
from sinsalign.rotations import dcm_to_euler
from sinsalign.static import coarse, pi as pi_align
from sinsalign.static.accuracy import (HEADING_SIGMA_MAX_RAD, coarse_covariance,
                                       heading_determinable, limit_covariance,
                                       without_heading)
from sinsalign.static.kf import PHI, fine_align, limit_deviation_sigma
from sinsalign.static.noise import (base_motion_velocity, increment_noise, mean_velocity_noise,
                                    record_quantum)
from sinsalign.static.priors import FILTER_PERIOD_S, AlignmentPriors
from sinsalign.units import ARCMIN, DPH, UG

#: Points of the coarse and PI histories (each one a whole method run on a prefix).
HISTORY_POINTS = 12
#: Shortest prefix of those histories [s].
MIN_PREFIX_S = 30.0
#: Noise of the step's mean velocity, in units of the VRW's share of a filter step
#: ``vrw sqrt(T)``, above which the filter takes that mean as its measurement.
AVERAGE_MIN_RATIO = 5.5
#: The Kalman filter's usual initial misalignment sigma [E, N, U] [arcmin].
DEFAULT_SIGMA_PHI0_ARCMIN = (3.0, 3.0, 10.0)


@dataclass
class Estimate:
    """One method's attitude at the last sample, its covariance and history.

    Attributes
    ----------
    name : str
    C_bn : ndarray, shape (3, 3)
    cov_phi : ndarray, shape (3, 3)
        Covariance of the misalignment [E, N, U] against the truth [rad^2]; heading
        variance inf when heading is not determinable.
    sigma_noise : ndarray, shape (3,)
        1-sigma of what is not shared with another method or another part of the same
        record [rad]: the deviation from the static limit (noise) plus the limit of the
        biases' drift (their instability), which methods that weight the record
        differently, or its two halves, see differently.
    history : pandas.DataFrame
        ``t_s`` and the attitude ``pitch_deg``, ``roll_deg``, ``yaw_deg`` with
        ``sigma_{E,N,U}_arcmin`` (and for the Kalman filter ``nis``).
    extra : dict
        Method-specific summary entries.
    C_bn0 : ndarray, shape (3, 3) or None
        Attitude at the record start (the batch methods).
    """

    name: str
    C_bn: np.ndarray
    cov_phi: np.ndarray
    sigma_noise: np.ndarray
    history: pd.DataFrame
    extra: dict = field(default_factory=dict)
    C_bn0: np.ndarray | None = None

    @property
    def sigma_arcmin(self):
        """1-sigma [E, N, U] [arcmin]; inf where there is no bound."""
        return np.sqrt(np.diag(self.cov_phi)) / ARCMIN

    @property
    def heading_determinable(self):
        return bool(np.isfinite(self.cov_phi[2, 2]))

    def summary(self):
        """The summary entries: attitude, sigma (null where unbounded) and the extras."""
        pitch, roll, yaw = (float(np.degrees(a)) for a in dcm_to_euler(self.C_bn))
        out = {"pitch_deg": pitch, "roll_deg": roll, "yaw_deg": yaw,
               "heading_deg": float((-yaw) % 360.0),
               "sigma_phi_arcmin": [float(s) if np.isfinite(s) else None
                                    for s in self.sigma_arcmin],
               "sigma_noise_arcmin": (self.sigma_noise / ARCMIN).tolist(),
               "heading_determinable": self.heading_determinable}
        if not self.heading_determinable:
            out["heading_note"] = (
                f"heading not determinable: the grade's gyro bias puts its sigma beyond "
                f"{np.degrees(HEADING_SIGMA_MAX_RAD):g} deg (small-angle models fail); the "
                f"heading shown has no bound")
        out.update(self.extra)
        return out


@dataclass(frozen=True)
class Context:
    """What every method needs: the record, the site, the grade, the gravity model."""

    imu: ImuRecord
    site: tuple
    grade: object
    gravity: str

    @property
    def g(self):
        return float(np.linalg.norm(earth.gravity_n(*self.site, self.gravity)))

    def bias_sigmas(self):
        return self.grade.bias_sigmas(earth.OMEGA_IE, self.g)

    def unshared_sigma(self, cov_noise, C_bn):
        """sqrt(diag) of ``cov_noise`` plus the limit of the biases' instability [rad], (3,)."""
        drift = limit_covariance(self.site[0], C_bn, self.grade.gyro_instability_rad_s,
                                 self.grade.accel_instability_mps2, self.g)
        return np.sqrt(np.diag(cov_noise) + np.diag(drift))


def _history_frame(t, C_bn, sigma_rad):
    pitch, roll, yaw = dcm_to_euler(np.asarray(C_bn))
    df = pd.DataFrame({"t_s": np.asarray(t, dtype=float)})
    df["pitch_deg"], df["roll_deg"], df["yaw_deg"] = np.degrees([pitch, roll, yaw])
    for i, axis in enumerate("ENU"):
        df[f"sigma_{axis}_arcmin"] = np.asarray(sigma_rad)[:, i] / ARCMIN
    return df


def _prefix_ends(imu):
    """End times of the prefixes a batch method's history is made of."""
    t0, t1 = imu.t0, imu.t[-1]
    first = min(t1, t0 + MIN_PREFIX_S)
    return np.unique(np.r_[np.geomspace(first - t0, t1 - t0, HISTORY_POINTS) + t0, t1])


def i0_covariance(ctx, imu, C_bn, noise):
    """Covariance of an i0 coarse attitude at the last sample, against the truth and its
    noise part [rad^2], both (3, 3); the heading's row "no bound" where not determinable.

    :func:`sinsalign.static.accuracy.coarse_covariance`, plus what the gyros add while
    they carry the attitude from the fit's weight centre (late in the record) to the
    last sample: up to half the record of ARW walk, ``arw^2 T / 2``, and of gyro bias,
    ``(s_eps T / 2)^2``, per axis (0.03 arcmin for a navigation grade in 300 s, 25 for a
    tactical one).
    """
    s_eps, s_nab = ctx.bias_sigmas()
    arw, vrw = np.sqrt(noise[0]), np.sqrt(noise[2])
    T = imu.t[-1] - imu.t0
    lat = ctx.site[0]
    walk = np.eye(3) * arw**2 * 0.5 * T
    cov = (coarse_covariance(lat, C_bn, s_eps, s_nab, arw, vrw, T, ctx.g) + walk
           + np.eye(3) * (0.5 * s_eps * T) ** 2)
    cov_noise = coarse_covariance(lat, C_bn, 0.0, 0.0, arw, vrw, T, ctx.g) + walk
    if not heading_determinable(cov):
        cov = without_heading(cov)
    return cov, cov_noise


def _coarse_one(ctx, imu, noise):
    res = coarse.inertial_frame(imu, *ctx.site, gravity=ctx.gravity)
    return (res, *i0_covariance(ctx, imu, res.C_bn, noise))


def run_coarse(ctx, noise):
    """The i0 coarse attitude (with the analytic and TRIAD ones as extras)."""
    res, cov, cov_noise = _coarse_one(ctx, ctx.imu, noise)
    ends = _prefix_ends(ctx.imu)
    hist = [_coarse_one(ctx, ctx.imu.slice_time(-np.inf, te), noise) for te in ends[:-1]]
    hist.append((res, cov, cov_noise))
    args = (ctx.imu, *ctx.site)
    extra = {"coarse_methods": {
        name: dict(zip(("pitch_deg", "roll_deg", "yaw_deg"),
                       (float(np.degrees(a)) for a in dcm_to_euler(C))))
        for name, C in (("inertial_frame", res.C_bn),
                        ("analytic", coarse.analytic(*args, gravity=ctx.gravity).C_bn),
                        ("double_vector", coarse.double_vector(*args, gravity=ctx.gravity).C_bn))}}
    history = _history_frame(ends, [h[0].C_bn for h in hist],
                             [np.sqrt(np.diag(h[1])) for h in hist])
    return Estimate("coarse", res.C_bn, cov, ctx.unshared_sigma(cov_noise, res.C_bn), history, extra,
                    res.C_bn0)


def run_pi(ctx, start):
    """Parameter identification from the coarse start ``start`` (a CoarseResult)."""
    def one(imu):
        return pi_align.align(imu, *ctx.site, start.C_bn0, gravity=ctx.gravity, grade=ctx.grade)

    res = one(ctx.imu)
    ends = _prefix_ends(ctx.imu)
    hist = [one(ctx.imu.slice_time(-np.inf, te)) for te in ends[:-1]] + [res]
    history = _history_frame(ends, [h.C_bn for h in hist],
                             [np.sqrt(np.diag(h.cov_phi)) for h in hist])
    extra = {"noise_measured": {"vrw_mps_rts": float(res.walk_mps_rts[0]),
                                "white_velocity_mps": float(res.white_mps[0]),
                                "arw_rad_rts": float(res.arw_rad_rts)}}
    return Estimate("pi", res.C_bn, res.cov_phi, ctx.unshared_sigma(res.cov_phi_noise, res.C_bn),
                    history,
                    extra, res.C_bn0)


def kf_priors(ctx, start, base_motion_mps, period_s):
    """The Kalman filter's sensor model for this record, its measurement, and their origin.

    Where the base shakes (the mean velocity's noise above ``AVERAGE_MIN_RATIO`` times the
    VRW's share of a step) the filter takes the mean velocity of each filter period, and its
    noise is measured per axis in the record
    (:func:`sinsalign.static.noise.mean_velocity_noise`): quantisation and the base's
    jitter as they survive the average. (On the recorded
    laser-gyro van file the sampled velocity, with an isotropic R of the quantum and the
    jitter, gave a mean NIS of 3.8 to 4.0: the vertical shakes three times more than the
    level axes, and engine tones alias at the filter rate.) On a quiet base, or with
    ``base_motion_mps`` given, the sampled velocity with R from the record's quantum (integer counts,
    :func:`sinsalign.static.noise.record_quantum`, else the grade's) and that jitter.
    The jitter estimate (:func:`sinsalign.static.noise.base_motion_velocity`) is
    reported either way.
    """
    quantum = record_quantum(ctx.imu.dv) or ctx.grade.accel_quant_mps
    jitter = base_motion_velocity(ctx.imu, start.C_bn0, ctx.site, ctx.grade.vrw_mps_rts,
                                  quantum, ctx.gravity)
    # The initial sigma is the usual (3, 3, 10) arcmin unless the coarse start is known to
    # be worse: a tactical gyro's bias carries the i0 tilt tens of arcminutes off, and a
    # filter held to 3 arcmin by its prior then settles there, 5 sigma wrong.
    cov, _ = i0_covariance(ctx, ctx.imu, start.C_bn, increment_noise(ctx.imu))
    sigma0 = np.array(DEFAULT_SIGMA_PHI0_ARCMIN)
    sigma0[:2] = np.maximum(sigma0[:2], np.sqrt(np.diag(cov))[:2] / ARCMIN)
    info = {"base_motion_mps": jitter if base_motion_mps is None else base_motion_mps,
            "accel_quantum_mps": quantum, "sigma_phi0_arcmin": sigma0.tolist()}
    priors = AlignmentPriors.from_grade(ctx.grade, sigma_phi0_arcmin=sigma0,
                                        sway_velocity_mps=info["base_motion_mps"],
                                        accel_quant_mps=quantum)
    if base_motion_mps is not None:
        return priors, "sample", {**info, "measurement": "sample"}
    noise = mean_velocity_noise(ctx.imu, start.C_bn0, ctx.site, period_s,
                                ctx.grade.vrw_mps_rts, ctx.gravity)
    info["measurement_noise_mps"] = noise.tolist()
    # A step's mean velocity shares part of the step's VRW walk with the state, which the
    # filter does not model: it overstates the innovation variance by up to
    # (2/3) vrw^2 T. Where the averaged noise is below AVERAGE_MIN_RATIO vrw sqrt(T) (a
    # quiet base, or tones the average cancels) that would show (NIS 2.0 to 2.5 instead
    # of 3), and the sampled velocity is the right measurement; above it, the share is
    # at most 2 % of the innovation variance.
    if np.min(noise) < AVERAGE_MIN_RATIO * ctx.grade.vrw_mps_rts * np.sqrt(period_s):
        return priors, "sample", {**info, "measurement": "sample"}
    return (dataclasses.replace(priors, sigma_z=noise), "average",
            {**info, "measurement": "average"})


def run_kf(ctx, start, base_motion_mps=None, filter_period_s=None, name="kf"):
    """The 12-state Kalman filter from the coarse start."""
    period = filter_period_s or FILTER_PERIOD_S
    priors, measurement, info = kf_priors(ctx, start, base_motion_mps, period)
    res = fine_align(ctx.imu, *ctx.site, start.C_bn0, priors, filter_period_s=period,
                     gravity=ctx.gravity, measurement=measurement)
    cov = res.P[PHI, PHI]
    # The filter's heading is linear in phi_U: with the coarse heading off by degrees (the
    # grade's gyro bias) its covariance describes a model that does not hold.
    limit = limit_covariance(ctx.site[0], start.C_bn, *ctx.bias_sigmas(), ctx.g)
    if not (heading_determinable(limit) and heading_determinable(cov)):
        cov = without_heading(cov)
    history = _history_frame(res.t, res.C_bn_history, res.sigma[:, PHI])
    history["pass"] = res.pass_index
    for i, state in enumerate(STATIC_STATE_NAMES):
        history[state] = res.x[:, i]
        history[f"sigma_{state}"] = res.sigma[:, i]
    history["nis"] = res.nis
    extra = {"gyro_bias_dph": (res.gyro_bias / DPH).tolist(),
             "accel_bias_ug": (res.accel_bias / UG).tolist(),
             "filter_period_s": period, **info,
             "mean_nis": float(np.mean(res.nis)), "expected_nis": 3.0}
    dev = limit_deviation_sigma(res.P, ctx.site[0], res.C_bn)
    return Estimate(name, res.C_bn, cov, ctx.unshared_sigma(np.diag(dev**2), res.C_bn),
                    history, extra)


def run_halves(ctx, base_motion_mps=None, filter_period_s=None):
    """The Kalman filter on each half of the record, each from its own coarse start."""
    mid = 0.5 * (ctx.imu.t0 + ctx.imu.t[-1])
    out = []
    for name, (a, b) in (("kf_first_half", (-np.inf, mid)), ("kf_second_half", (mid, np.inf))):
        half = Context(ctx.imu.slice_time(a, b), ctx.site, ctx.grade, ctx.gravity)
        start = coarse.inertial_frame(half.imu, *ctx.site, gravity=ctx.gravity)
        out.append(run_kf(half, start, base_motion_mps, filter_period_s, name=name))
    return out


def run_all(ctx, base_motion_mps=None, filter_period_s=None):
    """Every method of the comparison: coarse, pi, kf and the kf on the two halves."""
    noise = increment_noise(ctx.imu)
    start = coarse.inertial_frame(ctx.imu, *ctx.site, gravity=ctx.gravity)
    return [run_coarse(ctx, noise), run_pi(ctx, start),
            run_kf(ctx, start, base_motion_mps, filter_period_s),
            *run_halves(ctx, base_motion_mps, filter_period_s)]
