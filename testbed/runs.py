"""Run kinds: what one run of a campaign computes.

A run kind is a pydantic parameter model (``extra='forbid'``, so a misspelt
field is an error naming it) and a function ``run(params, rng) -> RunOutput``.
The function builds everything it needs itself -- it runs in a worker process
or on a Dask worker, and nothing unpicklable (a JSBSim ``FGFDMExec``) may
cross that boundary -- and draws every random number from ``rng``, so a run
is reproduced exactly by its parameters and seed.

Kinds
-----
``static``
    Static-base self-alignment (course notes 7.2) on simulated data: a
    (swaying, or two-position) base, a drawn instrument of an IMU grade,
    then coarse (inertial-frame), parameter identification or the Kalman
    filter; errors against the truth and the physical limit.
``observability``
    The static / two-position observability analysis (ranks, SVD and
    covariance degrees); deterministic, so it ignores the seed.
``probe``
    A synthetic run for measuring the runner and checking a cluster: draws
    normal numbers, optionally sleeps, optionally fails with a message.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from typing import Callable, Literal

import numpy as np
import pandas as pd
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

#: Output schema version of the run kinds' results; part of every run id, so
#: bumping it after a change of what a kind computes invalidates stored runs.
KIND_VERSION = {"static": 1, "observability": 1, "probe": 1}


@dataclass
class RunOutput:
    """What a run returns.

    Attributes
    ----------
    metrics : dict of str -> float, int, bool or str
        Flat scalar results; they become columns of the campaign index.
    info : dict
        Nested, JSON-serialisable details (stored in ``result.json`` only).
    tables : dict of str -> pandas.DataFrame
        Time series and tables, stored as ``<name>.parquet``.
    """

    metrics: dict
    info: dict = field(default_factory=dict)
    tables: dict = field(default_factory=dict)


@dataclass(frozen=True)
class RunKind:
    """A registered run kind: its parameter model, its function, whether it is seeded."""

    name: str
    params: type
    run: Callable
    seeded: bool = True

    @property
    def version(self):
        return KIND_VERSION[self.name]


class _Params(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _grade_name(value):
    from sinsalign.sensors import GRADES

    if value not in GRADES:
        raise ValueError(f"unknown IMU grade {value!r}; use one of {', '.join(GRADES)}")
    return value


# --------------------------------------------------------------------------------------
# static: self-alignment on a static, swaying or two-position base
# --------------------------------------------------------------------------------------

#: Sway of a parked vehicle in wind: pitch, roll, yaw amplitude [deg] and period [s].
SWAY_AMPLITUDE_DEG = (0.1, 0.1, 0.02)
SWAY_PERIOD_S = (7.0, 5.0, 11.0)
#: Length of the 180 deg heading turn of a two-position alignment, centred mid-record [s].
TURN_S = 20.0
AXES = ("E", "N", "U")


class StaticParams(_Params):
    """Parameters of a ``static`` run (angles in degrees, times in seconds)."""

    method: Literal["coarse", "pi", "kf"]
    grade: str = "navigation"
    duration_s: float = Field(300.0, gt=0.0, le=86400.0)
    rate_hz: float = Field(100.0, gt=0.0, le=2000.0)
    lat_deg: float = Field(34.0, gt=-89.0, lt=89.0)
    lon_deg: float = Field(108.0, ge=-180.0, le=360.0)
    h_m: float = Field(400.0, ge=-500.0, le=20000.0)
    attitude_deg: tuple[float, float, float] = (1.0, -2.0, 30.0)
    sway: bool = False
    two_position: bool = False
    passes: int = Field(1, ge=1, le=9)
    filter_period_s: float | None = Field(None, gt=0.0, le=10.0)
    #: A Kalman axis has converged once it stays this close to its target [arcmin].
    conv_tol_arcmin: tuple[float, float, float] = (0.1, 0.1, 1.0)

    @field_validator("grade")
    @classmethod
    def _known_grade(cls, value):
        return _grade_name(value)

    @model_validator(mode="after")
    def _consistent(self):
        if self.method != "kf":
            for name, default in (("passes", 1), ("filter_period_s", None),
                                  ("two_position", False)):
                if getattr(self, name) != default:
                    raise ValueError(f"{name} applies to method 'kf' only "
                                     f"(got method {self.method!r})")
        if self.passes % 2 == 0:
            raise ValueError(f"passes must be odd (forward, backward, forward, ...), "
                             f"got {self.passes}")
        if self.two_position and self.duration_s < 3.0 * TURN_S:
            raise ValueError(f"two_position needs duration_s >= {3 * TURN_S:g} s")
        if self.filter_period_s is not None and self.filter_period_s * self.rate_hz < 0.999:
            raise ValueError("filter_period_s is shorter than the IMU interval 1/rate_hz")
        if self.duration_s * self.rate_hz < 100:
            raise ValueError("duration_s * rate_hz must give at least 100 IMU samples")
        if any(not v > 0 for v in self.conv_tol_arcmin):
            raise ValueError("conv_tol_arcmin values must be > 0")
        return self


def _static_truth(p):
    from sinsalign.profiles import swaying_base

    lat, lon = np.radians(p.lat_deg), np.radians(p.lon_deg)
    turn = None
    if p.two_position:
        t1 = 0.5 * (p.duration_s - TURN_S)
        turn = (t1, t1 + TURN_S, np.pi)
    amp = np.radians(SWAY_AMPLITUDE_DEG) if p.sway else np.zeros(3)
    return swaying_base(lat, lon, p.h_m, np.radians(p.attitude_deg), p.duration_s, p.rate_hz,
                        sway_amplitude=amp, sway_period_s=SWAY_PERIOD_S, heading_change=turn)


def _limit(p, errors, C_bn):
    """Physical limit [rad] of a single-position alignment at attitude C_bn, and the
    effective biases (scale factor and misalignment acting on Earth rate and gravity)."""
    from sinsalign import earth
    from sinsalign.fine_kf import physical_limit

    lat = np.radians(p.lat_deg)
    g = float(earth.gravity_somigliana(lat, 0.0))
    omega_b = C_bn.T @ earth.omega_ie_n(lat)
    f_b = C_bn.T @ np.array([0.0, 0.0, g])
    eps_b, nabla_b = errors.effective_bias(omega_b, f_b)
    return physical_limit(lat, C_bn, eps_b, nabla_b, g=g), C_bn @ eps_b, C_bn @ nabla_b


def _convergence_time(t, err, target, tol):
    """First time after which |err - target| stays <= tol to the end; NaN if never."""
    outside = np.abs(err - target) > tol
    if outside[-1]:
        return np.nan
    last_out = np.flatnonzero(outside)
    return float(t[0] if len(last_out) == 0 else t[last_out[-1] + 1])


def _kf_history(p, truth, res):
    """Attitude error and filter sigma at every filter step [arcmin], as a table."""
    from sinsalign.fine_kf import PHI
    from sinsalign.rotations import ARCMIN, misalignment

    k = np.rint((res.t - truth.t[0]) * p.rate_hz).astype(int)
    phi = misalignment(truth.C_bn[k], res.C_bn_history) / ARCMIN
    sigma = res.sigma[:, PHI] / ARCMIN
    table = pd.DataFrame({"t_s": res.t - truth.t[0], "pass": res.pass_index})
    for i, a in enumerate(AXES):
        table[f"phi_{a}_arcmin"] = phi[:, i]
        table[f"sigma_{a}_arcmin"] = sigma[:, i]
    return table


def run_static(p, rng):
    """One static-base alignment: simulate, align with ``p.method``, compare with truth."""
    from sinsalign import coarse, pi_align
    from sinsalign.fine_kf import AlignmentPriors, fine_align, limit_deviation_sigma
    from sinsalign.rotations import ARCMIN, DPH, euler_to_dcm, misalignment
    from sinsalign.sensors import GRADES, UG, corrupt
    from sinsalign.strapdown import increments_from_trajectory

    truth = _static_truth(p)
    t, dtheta, dv = increments_from_trajectory(truth)
    grade = GRADES[p.grade]
    errors = grade.draw(rng)
    dtheta, dv = corrupt(t, dtheta, dv, errors, grade, rng)
    site = (np.radians(p.lat_deg), np.radians(p.lon_deg), p.h_m)
    # i0 tolerates sway and the turn; every method starts from it.
    start = coarse.inertial_frame(t, dtheta, dv, *site)
    tables, sigma, dev_sigma = {}, np.full(3, np.nan), np.full(3, np.nan)
    if p.method == "coarse":
        C_end = start.C_bn
    elif p.method == "pi":
        res = pi_align.align(t, dtheta, dv, start.C_bn0, *site)
        C_end, sigma = res.C_bn, np.sqrt(np.diag(res.cov_phi)) / ARCMIN
    else:
        res = fine_align(t, dtheta, dv, *site, start.C_bn0, AlignmentPriors.from_grade(grade),
                         filter_period_s=p.filter_period_s or 0.1, passes=p.passes)
        C_end, sigma = res.C_bn, res.sigma_phi_arcmin
        if not p.two_position:
            dev_sigma = limit_deviation_sigma(res.P, site[0], C_end) / ARCMIN
        tables["history"] = _kf_history(p, truth, res)
    phi = misalignment(truth.C_bn[-1], C_end) / ARCMIN
    limit, eps_n, nabla_n = _limit(p, errors, euler_to_dcm(*np.radians(p.attitude_deg)))
    # A two-position record makes the biases observable: there is no static floor.
    limit = limit / ARCMIN if not p.two_position else np.full(3, np.nan)
    metrics = {}
    for i, a in enumerate(AXES):
        metrics[f"phi_{a}_arcmin"] = float(phi[i])
        metrics[f"sigma_{a}_arcmin"] = float(sigma[i])
        metrics[f"limit_{a}_arcmin"] = float(limit[i])
        metrics[f"dev_{a}_arcmin"] = float(phi[i] - limit[i])
        metrics[f"dev_sigma_{a}_arcmin"] = float(dev_sigma[i])
        metrics[f"eps_{a}_dph"] = float(eps_n[i] / DPH)
        metrics[f"nabla_{a}_ug"] = float(nabla_n[i] / UG)
    metrics.update(_convergence(p, tables.get("history"), phi, limit))
    dev = phi - limit
    metrics["nees_dev"] = float(np.sum((dev / dev_sigma) ** 2))
    info = {"grade": asdict(grade),
            "sway": {"amplitude_deg": SWAY_AMPLITUDE_DEG, "period_s": SWAY_PERIOD_S},
            "turn_s": TURN_S if p.two_position else None}
    return RunOutput(metrics, info, tables)


def _convergence(p, history, phi, limit):
    """Convergence time of each axis in the first forward pass [s] (kf only)."""
    out = {f"t_conv_{a}_s": np.nan for a in AXES}
    if history is None:
        return out
    first = history[history["pass"] == 0]
    t = first["t_s"].to_numpy()
    for i, a in enumerate(AXES):
        err = first[f"phi_{a}_arcmin"].to_numpy()
        # Single position: converge onto the physical limit; two-position: onto the end value.
        target = limit[i] if np.isfinite(limit[i]) else err[-1]
        out[f"t_conv_{a}_s"] = _convergence_time(t, err, target, p.conv_tol_arcmin[i])
    return out


# --------------------------------------------------------------------------------------
# observability: static vs two-position analysis
# --------------------------------------------------------------------------------------

class ObservabilityParams(_Params):
    """Parameters of an ``observability`` run."""

    case: Literal["static", "two-position"]
    grade: str = "navigation"
    lat_deg: float = Field(34.0, gt=-89.0, lt=89.0)
    attitude_deg: tuple[float, float, float] = (1.0, -2.0, 30.0)
    duration_s: float = Field(600.0, ge=2.0 * TURN_S + 2.0, le=86400.0)
    filter_period_s: float = Field(1.0, gt=0.0, le=60.0)
    heading_change_deg: float = Field(180.0, gt=0.0, le=360.0)

    @field_validator("grade")
    @classmethod
    def _known_grade(cls, value):
        return _grade_name(value)

    @model_validator(mode="after")
    def _consistent(self):
        if self.case == "static" and self.heading_change_deg != 180.0:
            raise ValueError("heading_change_deg applies to case 'two-position' only")
        return self


def run_observability(p, rng):
    """Ranks and degrees of observability of the 12-state static model (rng unused)."""
    from sinsalign.observability import (StaticAlignmentModel, static_base_analysis,
                                         two_position_analysis)
    from sinsalign.rotations import ARCMIN
    from sinsalign.sensors import GRADES

    g = GRADES[p.grade]
    model = StaticAlignmentModel(gyro_bias_dph=g.gyro_bias_dph, accel_bias_ug=g.accel_bias_ug,
                                 arw_deg_rth=g.arw_deg_rth, vrw_ug_rthz=g.vrw_ug_rthz,
                                 filter_period_s=p.filter_period_s)
    lat, att = np.radians(p.lat_deg), np.radians(p.attitude_deg)
    if p.case == "static":
        res = static_base_analysis(lat, att, p.duration_s, model)
    else:
        res = two_position_analysis(lat, att, np.radians(p.heading_change_deg),
                                    position_s=0.5 * (p.duration_s - TURN_S), turn_s=TURN_S,
                                    model=model)
    states = res.table.reset_index()
    metrics = {"rank": int(res.svd.rank), "n_states": len(states)}
    for row in states.itertuples():
        metrics[f"sv_{row.state}"] = float(row.sv_degree)
        metrics[f"eta_{row.state}"] = float(row.eta_cov)
    sigma = pd.DataFrame({"t_s": np.arange(len(res.sigma)) * p.filter_period_s})
    for i, name in enumerate(states["state"]):
        scale = 1.0 / ARCMIN if name.startswith("phi") else 1.0
        sigma[f"sigma_{name}" + ("_arcmin" if scale != 1.0 else "")] = res.sigma[:, i] * scale
    return RunOutput(metrics, {"case": res.case, "directions": list(res.directions)},
                     {"states": states, "sigma": sigma})


# --------------------------------------------------------------------------------------
# probe: the runner's own test and benchmark load
# --------------------------------------------------------------------------------------

class ProbeParams(_Params):
    """Parameters of a ``probe`` run."""

    n: int = Field(1, ge=1, le=10_000_000)
    sleep_s: float = Field(0.0, ge=0.0, le=3600.0)
    fail_message: str | None = None
    label: str = ""


def run_probe(p, rng):
    """Draw ``n`` standard normals, sleep, then fail with ``fail_message`` if it is set."""
    x = rng.standard_normal(p.n)
    time.sleep(p.sleep_s)
    if p.fail_message is not None:
        raise RuntimeError(p.fail_message)
    return RunOutput({"mean": float(x.mean()), "first": float(x[0])})


KINDS = {k.name: k for k in (
    RunKind("static", StaticParams, run_static),
    RunKind("observability", ObservabilityParams, run_observability, seeded=False),
    RunKind("probe", ProbeParams, run_probe),
)}


def get_kind(name):
    """The run kind called ``name``; a one-line error naming the known ones."""
    try:
        return KINDS[name]
    except KeyError:
        raise ValueError(f"unknown run kind {name!r}; use one of {', '.join(KINDS)}") from None
