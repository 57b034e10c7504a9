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
``transfer``
    Transfer alignment (course notes 7.4) of a slave IMU on a JSBSim flight of a
    built-in scenario: flexure and vibration presets, one matching scheme, filter
    period and flexure handling; mounting-misalignment errors against the truth,
    convergence times, filter honesty. The flight is flown inside the worker and
    cached per process (it does not depend on the seed).
``probe``
    A synthetic run for measuring the runner and checking a cluster: draws
    normal numbers, optionally sleeps, optionally fails with a message.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from typing import Callable, Literal

import numpy as np
import pandas as pd
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

#: Output schema version of the run kinds' results; part of every run id, so
#: bumping it after a change of what a kind computes invalidates stored runs.
KIND_VERSION = {"static": 2, "observability": 2, "probe": 1, "transfer": 2}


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
    from sinsalign.static.kf import physical_limit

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
    from sinsalign.static.kf import PHI
    from sinsalign.units import ARCMIN
    from sinsalign.rotations import misalignment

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
    from sinsalign.io import ImuRecord
    from sinsalign.static import coarse, pi as pi_align
    from sinsalign.static.kf import fine_align, limit_deviation_sigma
    from sinsalign.static.priors import AlignmentPriors
    from sinsalign.units import ARCMIN, DPH
    from sinsalign.rotations import euler_to_dcm, misalignment
    from sinsalign.sensors import GRADES, corrupt
    from sinsalign.units import UG
    from sinsalign.strapdown import increments_from_trajectory

    truth = _static_truth(p)
    t, dtheta, dv = increments_from_trajectory(truth)
    grade = GRADES[p.grade]
    errors = grade.draw(rng)
    dtheta, dv = corrupt(t, dtheta, dv, errors, grade, rng)
    site = (np.radians(p.lat_deg), np.radians(p.lon_deg), p.h_m)
    # i0 tolerates sway and the turn; every method starts from it.
    imu = ImuRecord(t, dtheta, dv)
    start = coarse.inertial_frame(imu, *site)
    tables, sigma, dev_sigma = {}, np.full(3, np.nan), np.full(3, np.nan)
    if p.method == "coarse":
        C_end = start.C_bn
    elif p.method == "pi":
        res = pi_align.align(imu, *site, start.C_bn0)
        C_end, sigma = res.C_bn, np.sqrt(np.diag(res.cov_phi)) / ARCMIN
    else:
        res = fine_align(imu, *site, start.C_bn0, AlignmentPriors.from_grade(grade),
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
    filter_period_s: float = Field(0.1, gt=0.0, le=60.0)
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
    from sinsalign.static.observability import static_base_analysis, two_position_analysis
    from sinsalign.static.priors import AlignmentPriors
    from sinsalign.units import ARCMIN
    from sinsalign.sensors import GRADES

    priors = AlignmentPriors.from_grade(GRADES[p.grade])
    lat, att = np.radians(p.lat_deg), np.radians(p.attitude_deg)
    if p.case == "static":
        res = static_base_analysis(lat, att, priors, p.duration_s, p.filter_period_s)
    else:
        res = two_position_analysis(lat, att, priors, np.radians(p.heading_change_deg),
                                    position_s=0.5 * (p.duration_s - TURN_S), turn_s=TURN_S,
                                    filter_period_s=p.filter_period_s)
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
# transfer: transfer alignment of a slave IMU on a JSBSim flight
# --------------------------------------------------------------------------------------

#: Flexure presets: quasi-static bending [rad/g], dynamic std [arcmin], correlation time [s]
#: per master-body axis (x torsion, y bending of a right-wing station, z in-plane).
FLEXURE_PRESETS = {
    "rigid": {"bending_rad_per_g": (0.0, 0.0, 0.0), "sigma_arcmin": (0.0, 0.0, 0.0),
              "tau_s": (0.5, 0.5, 0.5)},
    "light": {"bending_rad_per_g": (0.0, -1.0e-3, 0.0), "sigma_arcmin": (1.5, 2.5, 1.0),
              "tau_s": (0.5, 0.5, 0.5)},
    "heavy": {"bending_rad_per_g": (0.0, -2.0e-3, 0.0), "sigma_arcmin": (5.0, 8.0, 3.0),
              "tau_s": (8.0, 8.0, 8.0)},
}
#: Vibration presets: sinusoidal modes plus broadband vibration (testbed.flexure).
VIBRATION_PRESETS = {
    "none": {"modes": [], "broadband_accel_rms_mps2": 0.0, "broadband_gyro_rms_dps": 0.0},
    "nominal": {"modes": [{"freq_hz": 12.0, "accel_amplitude_mps2": 0.2,
                           "angular_amplitude_arcsec": 5.0}],
                "broadband_accel_rms_mps2": 0.05, "broadband_gyro_rms_dps": 0.0},
    "strong": {"modes": [{"freq_hz": 12.0, "accel_amplitude_mps2": 2.0,
                          "angular_amplitude_arcsec": 60.0},
                         {"freq_hz": 23.0, "accel_amplitude_mps2": 1.0,
                          "angular_amplitude_arcsec": 30.0}],
                "broadband_accel_rms_mps2": 0.5, "broadband_gyro_rms_dps": 0.05},
}
MU_AXES = ("x", "y", "z")
#: Thresholds of the convergence times: name -> rad.
THRESHOLDS = {"1mrad": 1e-3, "1arcmin": np.pi / 180 / 60}


def _toml(value):
    """A TOML literal of a number, bool, string, list or table (for scenario overrides)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + "}"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(float(value))


class TransferParams(_Params):
    """Parameters of a ``transfer`` run (angles in arcmin, lengths in m, times in s).

    ``scenario`` is a built-in scenario name; ``duration_s`` replaces its record
    length; ``wing_rock_hz`` / ``wing_rock_deg`` (wing-rock scenarios only) its
    rocking. ``flexure`` and ``vibration`` are presets (:data:`FLEXURE_PRESETS`,
    :data:`VIBRATION_PRESETS`); ``history_step_s`` and ``flight_step_s`` thin
    the stored error history and flight picture.
    """

    scenario: str = "wing-rock"
    duration_s: float = Field(60.0, gt=0.0, le=7200.0)
    wing_rock_hz: float | None = Field(None, gt=0.0, le=2.0)
    wing_rock_deg: float | None = Field(None, gt=0.0, le=60.0)
    scheme: str = "velocity+attitude"
    filter_period_s: float = Field(0.1, ge=0.01, le=2.0)
    measurement: Literal["average", "sample"] = "average"
    flexure: Literal["rigid", "light", "heavy"] = "light"
    vibration: Literal["none", "nominal", "strong"] = "nominal"
    flexure_handling: Literal["none", "noise", "states"] = "noise"
    slave_grade: str = "tactical"
    master_grade: str = "navigation"
    lever_arm_m: tuple[float, float, float] = (5.0, 0.0, 0.0)
    mu_arcmin: tuple[float, float, float] = (10.0, 20.0, 30.0)
    sigma_mu0_arcmin: float = Field(60.0, gt=0.0, le=600.0)
    imu_errors: bool = True
    history_step_s: float = Field(0.5, gt=0.0, le=60.0)
    flight_step_s: float = Field(0.1, gt=0.0, le=60.0)

    @field_validator("slave_grade", "master_grade")
    @classmethod
    def _known_grade(cls, value):
        return _grade_name(value)

    @field_validator("scheme")
    @classmethod
    def _known_scheme(cls, value):
        from sinsalign.transfer import SCHEMES

        if value not in SCHEMES:
            raise ValueError(f"unknown matching scheme {value!r}; use one of {', '.join(SCHEMES)}")
        return value

    @model_validator(mode="after")
    def _consistent(self):
        from aircraft_scenarios import ScenarioError

        try:
            scenario_spec(self)
        except ScenarioError as exc:
            raise ValueError(str(exc)) from None
        return self


def _flight_overrides(p):
    """Scenario overrides that change the flight (not the sensors)."""
    out = [f"duration_s={_toml(p.duration_s)}"]
    for key, value in (("frequency_hz", p.wing_rock_hz), ("amplitude_deg", p.wing_rock_deg)):
        if value is not None:
            out.append(f"wing_rock.{key}={_toml(value)}")
    return out


def _base_spec(p):
    from aircraft_scenarios import ScenarioError, apply_overrides, list_builtin, load_scenario

    names = [s["name"] for s in list_builtin()]
    if p.scenario not in names:
        raise ScenarioError(f"scenario: unknown built-in {p.scenario!r}; use one of "
                            f"{', '.join(names)}")
    spec = load_scenario(p.scenario)
    if spec.manoeuvre != "wing-rock" and (p.wing_rock_hz or p.wing_rock_deg):
        raise ScenarioError(f"wing_rock_hz / wing_rock_deg: scenario {p.scenario!r} is "
                            f"{spec.manoeuvre}, not wing-rock")
    return apply_overrides(spec, _flight_overrides(p))


def scenario_spec(p, seed=0):
    """The scenario of a :class:`TransferParams` with its sensors set (``seed``: sensors)."""
    from aircraft_scenarios import apply_overrides

    sensors = {"lever_arm_m": list(p.lever_arm_m), "mu_arcmin": list(p.mu_arcmin),
               "slave_grade": p.slave_grade, "master_grade": p.master_grade,
               "imu_errors": p.imu_errors, "seed": int(seed),
               "flexure": FLEXURE_PRESETS[p.flexure], "vibration": VIBRATION_PRESETS[p.vibration]}
    return apply_overrides(_base_spec(p), [f"sensors.{k}={_toml(v)}"
                                           for k, v in sensors.items()])


@lru_cache(maxsize=8)
def _cached_flight(scenario, overrides):
    """The JSBSim CG flight of a built-in scenario with flight overrides (per process).

    The flight does not depend on the sensors, so every run of a worker that shares
    ``(scenario, overrides)`` reuses it; JSBSim is deterministic, so the result does not
    depend on which worker flew it first.
    """
    from aircraft_scenarios import apply_overrides, load_scenario
    from testbed.flight.simulate import fly_truth

    return fly_truth(apply_overrides(load_scenario(scenario), list(overrides)))


def _thin(t, step_s):
    """Indices of the samples of t nearest to every multiple of step_s (and the last)."""
    k = np.unique(np.searchsorted(t, np.arange(t[0], t[-1], step_s) - 1e-9))
    return np.unique(np.append(k, len(t) - 1))


def _transfer_history(res, step_s):
    """mu and phi errors and sigmas [arcmin] and NIS every ``step_s``, as a table
    (time since the start of the record)."""
    from sinsalign.units import ARCMIN

    k = _thin(res.t, step_s)
    table = pd.DataFrame({"t_s": res.t[k], "nis": res.nis[k]})
    for i, a in enumerate(MU_AXES):
        table[f"mu_err_{a}_arcmin"] = res.mu_error[k, i] / ARCMIN
        table[f"sigma_mu_{a}_arcmin"] = res.sigma_mu[k, i] / ARCMIN
    for i, a in enumerate(AXES):
        table[f"phi_err_{a}_arcmin"] = res.phi_error[k, i] / ARCMIN
        table[f"sigma_phi_{a}_arcmin"] = res.sigma_phi[k, i] / ARCMIN
    return table


def _flight_table(products, step_s):
    """Flight picture data: track, height, attitude, load factor, flexure every step_s."""
    from sinsalign import earth
    from sinsalign.units import ARCMIN

    tm = products.truth_master
    k = _thin(tm.t, step_s)
    R_M, R_N = earth.radii(tm.lat[0])
    table = pd.DataFrame({
        "t_s": tm.t[k],
        "east_km": (tm.lon[k] - tm.lon[0]) * (R_N + tm.h[0]) * np.cos(tm.lat[0]) / 1e3,
        "north_km": (tm.lat[k] - tm.lat[0]) * (R_M + tm.h[0]) / 1e3,
        "h_m": tm.h[k], "load_factor_g": products.load_factor_g[k]})
    euler = tm.to_frame().iloc[k]
    for col in ("pitch_deg", "roll_deg"):
        table[col] = euler[col].to_numpy()
    table["heading_deg"] = np.mod(-euler["yaw_deg"].to_numpy(), 360.0)
    for i, a in enumerate(MU_AXES):  # the slave samples factor times per master step
        table[f"theta_flex_{a}_arcmin"] = products.flex.theta[k * products.factor, i] / ARCMIN
    return table


def _axis_metrics(res):
    """Per-axis final errors, sigmas, normalised errors and convergence times."""
    from sinsalign.units import ARCMIN

    err, sig = res.mu_error[-1] / ARCMIN, res.sigma_mu[-1] / ARCMIN
    conv = res.converged()
    metrics = {}
    for i, a in enumerate(MU_AXES):
        metrics[f"mu_err_{a}_arcmin"] = float(err[i])
        metrics[f"sigma_mu_{a}_arcmin"] = float(sig[i])
        metrics[f"nerr_{a}"] = float(err[i] / sig[i])
        metrics[f"converged_mu_{a}"] = conv[f"mu_{a}"]
    for name, thr in THRESHOLDS.items():
        for use, tag in (("sigma", "sigma"), ("error", "err")):
            t = res.time_to_reach(thr, use)
            for i, a in enumerate(MU_AXES):
                metrics[f"t_{name}_{tag}_{a}_s"] = float(t[i])
            # All axes: the slowest axis, NaN when any axis never gets there.
            metrics[f"t_{name}_{tag}_s"] = float(np.max(t))
    return metrics


def run_transfer_kind(p, rng):
    """One transfer alignment: fly (cached), synthesise the IMUs with a drawn seed, align."""
    from sinsalign.units import ARCMIN
    from testbed.commands.fly import synthesize_run
    from testbed.commands.transfer import inputs_from_products, run_transfer

    seed = int(rng.integers(0, 2**62))
    spec = scenario_spec(p, seed)
    flight = _cached_flight(p.scenario, tuple(_flight_overrides(p))).copy()
    products = synthesize_run(spec, flight)
    res = run_transfer(inputs_from_products(products, spec), p.scheme, p.filter_period_s,
                       flexure_handling=p.flexure_handling, measurement=p.measurement,
                       sigma_mu0_arcmin=p.sigma_mu0_arcmin)
    metrics = _axis_metrics(res)
    err, sig = res.mu_error[-1], res.sigma_mu[-1]
    phi = res.phi_error[-1] / ARCMIN
    theta_rms = np.sqrt(np.mean(products.flex.theta**2, axis=0)) / ARCMIN
    metrics.update({
        "mu_err_norm_arcmin": float(np.linalg.norm(err) / ARCMIN),
        "sigma_mu_norm_arcmin": float(np.linalg.norm(sig) / ARCMIN),
        "nees_mu": float(np.sum((err / sig) ** 2)),
        "nis_mean": float(np.mean(res.nis)),
        **{f"phi_err_{a}_arcmin": float(phi[i]) for i, a in enumerate(AXES)},
        **{f"theta_flex_rms_{a}_arcmin": float(theta_rms[i]) for i, a in enumerate(MU_AXES)},
    })
    info = {"scenario": {k: getattr(spec, k) for k in
                         ("name", "description", "aircraft", "manoeuvre", "speed_mps", "alt_m",
                          "duration_s", "rate_hz")},
            "wing_rock": spec.wing_rock.model_dump(mode="json"),
            "flexure": FLEXURE_PRESETS[p.flexure], "vibration": VIBRATION_PRESETS[p.vibration],
            "sensor_seed": seed, "slave_rate_hz": spec.rate_hz * products.factor,
            "model": res.model, "sensor_errors": res.sensor_errors,
            "filter_period_used_s": round(res.filter_period_s, 9),
            "n_states": len(res.state_names)}
    tables = {"history": _transfer_history(res, p.history_step_s),
              "flight": _flight_table(products, p.flight_step_s)}
    return RunOutput(metrics, info, tables)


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
    RunKind("transfer", TransferParams, run_transfer_kind),
    RunKind("probe", ProbeParams, run_probe),
)}


def get_kind(name):
    """The run kind called ``name``; a one-line error naming the known ones."""
    try:
        return KINDS[name]
    except KeyError:
        raise ValueError(f"unknown run kind {name!r}; use one of {', '.join(KINDS)}") from None
