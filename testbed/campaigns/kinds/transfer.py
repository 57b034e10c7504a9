"""The ``transfer`` run kind: transfer alignment of a slave IMU on a JSBSim flight.

Transfer alignment (course notes 7.4) of a slave IMU on a JSBSim flight of a built-in
scenario: flexure and vibration presets (or the scenario's own pylon, :data:`OWN`), one
matching scheme, filter period and flexure handling; mounting-misalignment errors against
the truth, convergence times, filter honesty. The flight is flown inside the worker and
cached per process (it does not depend on the seed).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Literal

import numpy as np
import pandas as pd
from pydantic import Field, field_validator, model_validator

from aircraft_scenarios.base import GradeName
from aircraft_scenarios.sensors import Flexure, Vibration, VibrationMode
from sinsalign.units import ARCMIN, MRAD
from testbed.campaigns.kinds.base import KindParams, RunOutput, toml_literal
from testbed.campaigns.storage import MU_AXES, PHI_AXES

#: Flexure presets, as the scenario's ``sensors.flexure``: quasi-static bending [rad/g],
#: dynamic std [arcmin], correlation time [s] per master-body axis (x torsion, y bending of a
#: right-wing station, z in-plane).
FLEXURE_PRESETS = {
    "rigid": Flexure(bending_rad_per_g=(0.0, 0.0, 0.0), sigma_arcmin=(0.0, 0.0, 0.0),
                     tau_s=(0.5, 0.5, 0.5)),
    "light": Flexure(bending_rad_per_g=(0.0, -1.0e-3, 0.0), sigma_arcmin=(1.5, 2.5, 1.0),
                     tau_s=(0.5, 0.5, 0.5)),
    "heavy": Flexure(bending_rad_per_g=(0.0, -2.0e-3, 0.0), sigma_arcmin=(5.0, 8.0, 3.0),
                     tau_s=(8.0, 8.0, 8.0)),
}
#: Wing-vibration presets, as the scenario's ``sensors.vibration`` (its ``.to_si()`` is the
#: model the truth and the filter use): sinusoidal modes plus broadband vibration.
#: ``nominal`` is the scenario default.
VIBRATION_PRESETS = {
    "none": Vibration(modes=(), broadband_accel_rms_mps2=0.0, broadband_gyro_rms_dps=0.0),
    "nominal": Vibration(),
    "strong": Vibration(modes=(VibrationMode(freq_hz=12.0, accel_amplitude_mps2=2.0,
                                             angular_amplitude_arcsec=60.0),
                               VibrationMode(freq_hz=23.0, accel_amplitude_mps2=1.0,
                                             angular_amplitude_arcsec=30.0)),
                        broadband_accel_rms_mps2=0.5, broadband_gyro_rms_dps=0.05),
}
#: The value of ``flexure``, ``vibration`` and ``lever_arm_m`` that keeps the scenario's own
#: ``sensors`` value: a platform's pylon (the fighter's) instead of the 737-wing presets.
OWN = "scenario"
#: Thresholds of the convergence times: name -> [rad].
THRESHOLDS = {"1mrad": 1.0 * MRAD, "1arcmin": 1.0 * ARCMIN}


class TransferParams(KindParams):
    """Parameters of a ``transfer`` run (angles in arcmin, lengths in m, times in s).

    ``scenario`` is a built-in scenario name; ``duration_s`` replaces its record
    length; ``wing_rock_hz`` / ``wing_rock_deg`` (scenarios with a wing rock: every
    wing-rock phase of a sequence) its rocking, ``s_turn_bank_deg`` /
    ``s_turn_half_period_s`` (scenarios with S-turns: every S-turn phase) its S-turns' bank
    and the time each bank is held (:data:`MANOEUVRE_OVERRIDES`); None keeps the
    scenario's own. The scenario's envelope checks every value (bank, roll rate, roll
    bandwidth, time at bank). ``flexure`` and ``vibration`` are presets
    (:data:`FLEXURE_PRESETS`, :data:`VIBRATION_PRESETS`, values of a 737 wing station) and
    ``lever_arm_m`` a master-to-slave lever arm (RFU); each may instead be ``"scenario"``
    (:data:`OWN`) to keep the scenario's own ``sensors`` value, e.g. a fighter's pylon.
    ``flexure_sigma_scale`` multiplies the flexure preset's dynamic std and ``flexure_tau_s``
    replaces its correlation time on every axis (a sweep of the flexure study).
    ``history_step_s`` and ``flight_step_s`` thin the stored error history and flight picture.
    ``master_error`` is the filter's model of the master INS's error: ``"own"`` the
    Gauss-Markov states of the run's own master INS statistics, ``"white"`` the former
    white-noise model (0.5 arcmin, 0.02 m/s, 1 m per filter period, no states) and
    ``"white-own"`` that model told the run's own master statistics -- kept to show what
    white noise claims on long records.
    """

    scenario: str = "wing-rock"
    duration_s: float = Field(60.0, gt=0.0, le=7200.0)
    wing_rock_hz: float | None = Field(None, gt=0.0, le=2.0)
    wing_rock_deg: float | None = Field(None, gt=0.0, le=60.0)
    s_turn_bank_deg: float | None = Field(None, gt=0.0, le=60.0)
    s_turn_half_period_s: float | None = Field(None, gt=0.0, le=600.0)
    scheme: str = "velocity+attitude"
    filter_period_s: float = Field(0.1, ge=0.01, le=2.0)
    measurement: Literal["average", "sample"] = "average"
    flexure: Literal["rigid", "light", "heavy", "scenario"] = "light"
    vibration: Literal["none", "nominal", "strong", "scenario"] = "nominal"
    flexure_handling: Literal["none", "noise", "states"] = "noise"
    flexure_sigma_scale: float | None = Field(None, ge=0.0, le=100.0)
    flexure_tau_s: float | None = Field(None, gt=0.0, le=3600.0)
    slave_grade: GradeName = "tactical"
    master_grade: GradeName = "navigation"
    lever_arm_m: tuple[float, float, float] | Literal["scenario"] = (5.0, 0.0, 0.0)
    mu_arcmin: tuple[float, float, float] = (10.0, 20.0, 30.0)
    sigma_mu0_arcmin: float = Field(60.0, gt=0.0, le=600.0)
    imu_errors: bool = True
    master_error: Literal["own", "white", "white-own"] = "own"
    history_step_s: float = Field(0.5, gt=0.0, le=60.0)
    flight_step_s: float = Field(0.1, gt=0.0, le=60.0)

    @field_validator("scheme")
    @classmethod
    def _known_scheme(cls, value):
        from sinsalign.transfer import parse_scheme

        parse_scheme(value)          # an InputError (a ValueError) names the schemes
        return value

    @field_validator("lever_arm_m", mode="before")
    @classmethod
    def _lever_arm_or_own(cls, value):
        if isinstance(value, str) and value != OWN:
            raise ValueError(f"use [x, y, z] in m or {OWN!r} (the scenario's own), "
                             f"not {value!r}")
        return value

    @model_validator(mode="after")
    def _consistent(self):
        from aircraft_scenarios import ScenarioError

        if self.flexure == OWN and (self.flexure_sigma_scale, self.flexure_tau_s) != (None,) * 2:
            raise ValueError("flexure_sigma_scale / flexure_tau_s: only with a flexure preset, "
                             f"not flexure = {OWN!r}")
        try:
            scenario_spec(self)
        except ScenarioError as exc:
            raise ValueError(str(exc)) from None
        return self


#: The manoeuvre parameters a run may override: manoeuvre -> (its parameter table in the
#: scenario, its name in messages, ((parameter field, table field), ...)).
MANOEUVRE_OVERRIDES = {
    "wing-rock": ("wing_rock", "wing rock", (("wing_rock_hz", "frequency_hz"),
                                             ("wing_rock_deg", "amplitude_deg"))),
    "s-turn": ("s_turn", "S-turn", (("s_turn_bank_deg", "bank_deg"),
                                    ("s_turn_half_period_s", "half_period_s"))),
}


def _prefixes(spec, manoeuvre):
    """Override prefixes of the scenario's ``manoeuvre`` (every such phase of a sequence)."""
    if spec.manoeuvre == "sequence":
        return [f"sequence.{i}." for i, ph in enumerate(spec.sequence)
                if ph.manoeuvre == manoeuvre]
    return [""] if spec.manoeuvre == manoeuvre else []


def _flight_overrides(p, spec):
    """Scenario overrides that change the flight (not the sensors)."""
    out = [f"duration_s={toml_literal(p.duration_s)}"]
    for manoeuvre, (table, _, fields) in MANOEUVRE_OVERRIDES.items():
        for name, key in fields:
            value = getattr(p, name)
            if value is not None:
                out += [f"{pre}{table}.{key}={toml_literal(value)}"
                        for pre in _prefixes(spec, manoeuvre)]
    return out


def _base_spec(p):
    from aircraft_scenarios import ScenarioError, apply_overrides, list_builtin, load_scenario

    names = [s["name"] for s in list_builtin()]
    if p.scenario not in names:
        raise ScenarioError(f"scenario: unknown built-in {p.scenario!r}; use one of "
                            f"{', '.join(names)}")
    spec = load_scenario(p.scenario)
    for manoeuvre, (_, text, fields) in MANOEUVRE_OVERRIDES.items():
        given = [name for name, _ in fields if getattr(p, name) is not None]
        if given and not _prefixes(spec, manoeuvre):
            raise ScenarioError(f"{' / '.join(given)}: scenario {p.scenario!r} is "
                                f"{spec.manoeuvre}, with no {text}")
    return apply_overrides(spec, _flight_overrides(p, spec))


def _flexure(p):
    """The flexure preset with the sweep's overrides (None for the scenario's own)."""
    preset = FLEXURE_PRESETS.get(p.flexure)
    scale, tau = p.flexure_sigma_scale, p.flexure_tau_s
    if preset is None or (scale is None and tau is None):
        return preset
    return preset.model_copy(update={
        "sigma_arcmin": tuple(s * (1.0 if scale is None else scale) for s in preset.sigma_arcmin),
        "tau_s": preset.tau_s if tau is None else (tau,) * 3})


def scenario_spec(p, seed=0):
    """The scenario of a :class:`TransferParams` with its sensors set (``seed``: sensors)."""
    from aircraft_scenarios import apply_overrides

    sensors = {"lever_arm_m": p.lever_arm_m, "mu_arcmin": list(p.mu_arcmin),
               "slave_grade": p.slave_grade, "master_grade": p.master_grade,
               "imu_errors": p.imu_errors, "seed": int(seed),
               "flexure": _flexure(p),
               "vibration": VIBRATION_PRESETS.get(p.vibration)}
    sensors = {k: v for k, v in sensors.items() if not (v is None or v == OWN)}
    return apply_overrides(_base_spec(p), [f"sensors.{k}={toml_literal(v)}"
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


def thin(t, step_s):
    """Indices of the samples of t nearest to every multiple of step_s (and the last)."""
    k = np.unique(np.searchsorted(t, np.arange(t[0], t[-1], step_s) - 1e-9))
    return np.unique(np.append(k, len(t) - 1))


def _transfer_history(res, step_s):
    """mu and phi errors and sigmas [arcmin] and NIS every ``step_s``, as a table
    (time since the start of the record)."""
    k = thin(res.t, step_s)
    table = pd.DataFrame({"t_s": res.t[k], "nis": res.nis[k], "nees_mu": res.nees_mu[k]})
    for i, a in enumerate(MU_AXES):
        table[f"mu_err_{a}_arcmin"] = res.mu_error[k, i] / ARCMIN
        table[f"sigma_mu_{a}_arcmin"] = res.sigma_mu[k, i] / ARCMIN
    for i, a in enumerate(PHI_AXES):
        table[f"phi_err_{a}_arcmin"] = res.phi_error[k, i] / ARCMIN
        table[f"sigma_phi_{a}_arcmin"] = res.sigma_phi[k, i] / ARCMIN
    return table


def _flight_table(products, step_s):
    """Flight picture data: track, height, attitude, load factor, flexure every step_s."""
    from sinsalign import earth
    from sinsalign.rotations import wrap_pi
    tm = products.truth_master
    k = thin(tm.t, step_s)
    R_M, R_N = earth.radii(tm.lat[0])
    table = pd.DataFrame({
        "t_s": tm.t[k],
        "east_km": wrap_pi(tm.lon[k] - tm.lon[0]) * (R_N + tm.h[0]) * np.cos(tm.lat[0]) / 1e3,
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
    from testbed.synth.run import synthesize_run
    from testbed.commands.master_accuracy import as_white, white_master_accuracy
    from testbed.commands.transfer import run_transfer
    from testbed.commands.transfer_inputs import inputs_from_products

    seed = int(rng.integers(0, 2**62))
    spec = scenario_spec(p, seed)
    flight = _cached_flight(p.scenario, tuple(_flight_overrides(p, spec))).copy()
    products = synthesize_run(spec, flight)
    inputs = inputs_from_products(products, spec)
    if p.master_error == "white":
        inputs.master_error = white_master_accuracy()
    elif p.master_error == "white-own":
        inputs.master_error = as_white(inputs.master_error)
    res = run_transfer(inputs, p.scheme, p.filter_period_s,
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
        "consistent": res.consistency.consistent,
        **{f"phi_err_{a}_arcmin": float(phi[i]) for i, a in enumerate(PHI_AXES)},
        **{f"theta_flex_rms_{a}_arcmin": float(theta_rms[i]) for i, a in enumerate(MU_AXES)},
    })
    info = {"scenario": {k: getattr(spec, k) for k in
                         ("name", "description", "aircraft", "manoeuvre", "speed_mps", "alt_m",
                          "duration_s", "rate_hz")},
            **{table: next((getattr(ph, table) for ph in spec.phases if ph.manoeuvre == m),
                           getattr(spec, table)).model_dump(mode="json")
               for m, (table, _, _) in MANOEUVRE_OVERRIDES.items()},
            "phases": [ph.text() for ph in spec.phases],
            "flexure": spec.sensors.flexure.model_dump(mode="json"),
            "vibration": spec.sensors.vibration.model_dump(mode="json"),
            "lever_arm_m": list(spec.sensors.lever_arm_m),
            "sensor_seed": seed, "slave_rate_hz": spec.rate_hz * products.factor,
            "model": res.model, "sensor_errors": res.sensor_errors,
            "filter_period_used_s": round(res.filter_period_s, 9),
            "n_states": len(res.state_names), "consistency_reason": res.consistency.reason}
    tables = {"history": _transfer_history(res, p.history_step_s),
              "flight": _flight_table(products, p.flight_step_s)}
    return RunOutput(metrics, info, tables)

