"""Transfer alignment on fly products, a fly run directory, or any user files.

Gathers what :func:`sinsalign.transfer.transfer_align` needs -- master navigation,
master and slave increments on common time stamps, lever arm, grades, flexure
statistics and, for simulated runs, the truth -- runs it, and writes the run
directory (``summary.json``, ``transfer_history.parquet``, ``manifest.json``).

A slave IMU sampled faster than the master (the fly pipeline raises the slave rate
for wing vibration) is brought onto the master's stamps by summing its increments
over each master interval: that is exactly what the same instrument would output at
the lower rate (angle and velocity increments are integrals).

Without a master IMU (``--master-nav`` and ``--slave-imu`` alone, or a fly run directory
with a bus, ``nav_master_bus.parquet``) the master is taken as an aircraft's data bus
delivers it (:mod:`sinsalign.transfer.bus`): the slave is aligned over the span the bus
covers at the given latency, and the latency can be estimated (``--estimate-latency``).

The master's error model (:class:`testbed.commands.master_accuracy.MasterAccuracy`): the
filter's navigation-grade default, ``--master-accuracy`` for plain files, or, for fly runs,
the statistics of their own free-inertial master INS over the record.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from sinsalign.transfer import parse_scheme
from sinsalign.io import ImuRecord, read_imu, read_nav, read_table, write_json, write_table
from sinsalign.errors import InputError
from sinsalign.units import ARCMIN, DEG, DPH, MRAD, UG
from sinsalign.vibration import Vibration
from sinsalign.sensors import get_grade
from sinsalign.strapdown import NavSolution
from sinsalign.transfer import FlexureModel, TransferPriors, TransferTruth, transfer_align
from sinsalign.transfer.bending import BendingModel
from sinsalign.transfer.latency import LatencyModel, check_latency

from aircraft_scenarios.sensors import Vibration as SpecVibration
from testbed.campaigns.storage import MU_AXES, PHI_AXES
from testbed.commands.fly import BUS_NAV_FILE
from testbed.commands.master_accuracy import MasterAccuracy, fly_master_accuracy, master_accuracy
from testbed.commands.master_accuracy import master_psi
from testbed.manifest import write_manifest

#: How flexure enters the filter: ignored, as correlated measurement noise, or as states.
FLEXURE_HANDLING = ("none", "noise", "states")
#: Tolerance on time stamps that should coincide [s].
_STAMP_TOL_S = 1e-6


@dataclass
class TransferInputs:
    """Everything a transfer alignment run needs.

    Attributes
    ----------
    slave_imu : ImuRecord
        Slave increments.
    master_imu : ImuRecord or None
        Master increments on the slave's stamps; None: the master as a bus delivers it
        (``master_nav`` alone).
    master_nav : NavSolution
        Master INS solution (the reference).
    lever_arm_m : ndarray, shape (3,)
        Master IMU to slave IMU, master-body axes [m].
    slave_grade, master_grade : str
        IMU grade names of the filter's sensor model.
    flexure : FlexureModel or None
        Flexure statistics (dynamic part), where known.
    truth : TransferTruth or None
        Truth of a simulated run.
    source : dict
        Where the inputs came from (for the manifest).
    vibration : sinsalign.vibration.Vibration or None
        The slave's (wing) vibration relative to the master, where known.
    master_vibration : sinsalign.vibration.Vibration or None
        Airframe (engine) vibration at the master, shared by the slave.
    bending : sinsalign.transfer.bending.BendingModel or None
        Prior of the slave station's quasi-static bending per load factor, where the
        flexure is known to bend under load.
    master_error : MasterAccuracy or None
        The master's error model (None: the filter's default).
    """

    slave_imu: ImuRecord
    master_imu: ImuRecord | None
    master_nav: NavSolution
    lever_arm_m: np.ndarray
    slave_grade: str
    master_grade: str
    flexure: FlexureModel | None
    truth: TransferTruth | None
    source: dict
    vibration: Vibration | None = None
    master_vibration: Vibration | None = None
    bending: BendingModel | None = None
    master_error: MasterAccuracy | None = None


def onto_stamps(imu, edges, what="slave IMU"):
    """Sum increments over the intervals between ``edges``, which must be stamps of ``imu``.

    Parameters
    ----------
    imu : ImuRecord
        The faster (or equally fast) record.
    edges : ndarray, shape (m + 1,)
        Interval boundaries: the start of the first interval, then every end time.

    Returns
    -------
    ImuRecord
        m increments stamped ``edges[1:]``.
    """
    t_all = np.concatenate([[imu.t0], imu.t])
    k = np.minimum(np.searchsorted(t_all, edges - _STAMP_TOL_S), len(t_all) - 1)
    if np.any(np.abs(t_all[k] - edges) > _STAMP_TOL_S):
        raise InputError(f"{what}: its time stamps do not contain the master's "
                         "(rates must be whole multiples on a common time base)")
    c_th = np.vstack([np.zeros(3), np.cumsum(imu.dtheta, axis=0)])
    c_v = np.vstack([np.zeros(3), np.cumsum(imu.dv, axis=0)])
    return ImuRecord(edges[1:].copy(), np.diff(c_th[k], axis=0), np.diff(c_v[k], axis=0))


def common_records(slave, master):
    """Master and slave increments over their common span, on the master's stamps."""
    t0 = max(slave.t0, master.t0)
    t1 = min(slave.t[-1], master.t[-1])
    if t1 - t0 <= 0:
        raise InputError(f"master IMU [{master.t0:g}, {master.t[-1]:g}] s and slave IMU "
                         f"[{slave.t0:g}, {slave.t[-1]:g}] s do not overlap")
    m = master.slice_time(t0 + _STAMP_TOL_S, t1 + _STAMP_TOL_S)
    if len(m) < 2:
        raise InputError("master and slave IMU overlap by less than two master samples")
    return onto_stamps(slave, np.concatenate([[m.t0], m.t])), m


def _plain(values):
    """Numbers as a user wrote them (no numpy reprs in messages)."""
    return np.asarray(values, dtype=float).tolist()


def flexure_model(sigma_arcmin, tau_s):
    """The filter's flexure statistics, or None when there is no dynamic flexure."""
    sigma = np.asarray(sigma_arcmin, dtype=float) * ARCMIN
    tau = np.asarray(tau_s, dtype=float)
    if not (np.all(np.isfinite(sigma)) and np.all(sigma >= 0)):
        raise InputError(f"flexure sigma must be >= 0 arcmin, got {_plain(sigma_arcmin)}")
    if not (np.all(np.isfinite(tau)) and np.all(tau > 0)):
        raise InputError(f"flexure correlation time must be > 0 s, got {_plain(tau_s)}")
    if not np.any(sigma > 0):
        return None
    return FlexureModel(sigma_rad=sigma, tau_s=tau)


#: Least prior sigma of the bending per load factor on every axis [rad/g] (a wing station
#: bends by about 1 mrad/g; the scenario's own value, where larger, is taken instead).
BENDING_PRIOR_RAD_PER_G = 1.0e-3


def bending_model(bending_rad_per_g):
    """The bending prior of a scenario's flexure: per axis the larger of its own
    ``|bending_rad_per_g|`` and :data:`BENDING_PRIOR_RAD_PER_G`; None for a station that
    does not bend under load."""
    b = np.abs(np.asarray(bending_rad_per_g, dtype=float))
    if not np.any(b > 0):
        return None
    return BendingModel(np.maximum(b, BENDING_PRIOR_RAD_PER_G))


def bending_prior(sigma_mrad_per_g):
    """The bending prior given on the command line [mrad/g per axis]."""
    sigma = np.asarray(sigma_mrad_per_g, dtype=float)
    if not (np.all(np.isfinite(sigma)) and np.all(sigma >= 0) and np.any(sigma > 0)):
        raise InputError(f"--flexure-bending-mrad-per-g must be >= 0 and not all 0, got "
                         f"{_plain(sigma_mrad_per_g)}")
    return BendingModel(sigma * MRAD)


def vibration_model(vibration):
    """The filter's :class:`sinsalign.vibration.Vibration` from a scenario's
    ``sensors.vibration`` / ``sensors.engine_vibration`` (model or its JSON dict); None
    when there is none."""
    if vibration is None:
        return None
    if isinstance(vibration, dict):
        vibration = SpecVibration.model_validate(vibration)
    out = vibration.to_si()
    return None if out.is_empty else out


def broadband_vibration(accel_rms_mps2=0.0, rate_rms_dps=0.0):
    """Broadband vibration statistics given by their RMS per axis (in the testbed's band)."""
    for name, value in (("--vibration-accel-rms-mps2", accel_rms_mps2),
                        ("--vibration-rate-rms-dps", rate_rms_dps)):
        if not (np.isfinite(value) and value >= 0):
            raise InputError(f"{name} must be >= 0, got {value}")
    out = Vibration((), accel_rms_mps2, rate_rms_dps * DEG)
    return None if out.is_empty else out


def inputs_from_products(p, spec):
    """Inputs of a fly run held in memory (:class:`testbed.synth.run.FlyProducts`)."""
    s = spec.sensors
    slave, master = common_records(ImuRecord(p.imu_slave.t, p.imu_slave.dtheta, p.imu_slave.dv),
                                   ImuRecord(p.imu_master.t, p.imu_master.dtheta, p.imu_master.dv))
    truth = TransferTruth(mu=np.asarray(s.mu_arcmin, dtype=float) * ARCMIN, t=p.truth_slave.t,
                          theta=p.flex.theta, C_sn=p.truth_slave.C_bn,
                          psi_master=master_psi(p.nav_master, p.truth_master, p.truth_slave.t))
    accuracy = fly_master_accuracy(s.master_grade, s.imu_errors, p.nav_master, master)
    nav = p.nav_master
    if p.nav_bus is not None:           # as an aircraft: the bus alone (see inputs_from_run_dir)
        nav, master = p.nav_bus, None
    return TransferInputs(slave, master, nav, np.asarray(s.lever_arm_m, dtype=float),
                          s.slave_grade, s.master_grade,
                          flexure_model(s.flexure.sigma_arcmin, s.flexure.tau_s), truth,
                          {"scenario": spec.name}, vibration_model(s.vibration),
                          vibration_model(getattr(s, "engine_vibration", None)),
                          bending_model(s.flexure.bending_rad_per_g), accuracy)


def inputs_from_run_dir(run_dir):
    """Inputs of a ``fly`` run directory (lever arm, grades, flexure and truth from it)."""
    run_dir = Path(run_dir)
    manifest_path = run_dir / "manifest.json"
    if not manifest_path.is_file():
        raise InputError(f"{run_dir} is not a fly run directory (no manifest.json)")
    try:
        scenario = json.loads(manifest_path.read_text())["inputs"]["scenario"]
        sensors = scenario["sensors"]
    except (ValueError, KeyError) as exc:
        raise InputError(f"{manifest_path}: not a fly manifest ({exc})") from None
    slave, master = common_records(read_imu(run_dir / "imu_slave.parquet"),
                                   read_imu(run_dir / "imu_master.parquet"))
    truth_s = read_table(run_dir / "truth_slave.parquet", "slave truth")
    nav_s = NavSolution.from_frame(truth_s)
    theta = truth_s[[f"theta_flex_{a}_rad" for a in "xyz"]].to_numpy(dtype=float)
    nav_m = read_nav(run_dir / "nav_master.parquet")
    truth = TransferTruth(mu=np.asarray(sensors["mu_arcmin"], dtype=float) * ARCMIN,
                          t=nav_s.t, theta=theta, C_sn=nav_s.C_bn,
                          psi_master=master_psi(nav_m, read_nav(run_dir / "truth_master.parquet"),
                                                nav_s.t))
    accuracy = fly_master_accuracy(sensors["master_grade"], sensors.get("imu_errors", True),
                                   nav_m, master)
    if (run_dir / BUS_NAV_FILE).is_file():
        # As an aircraft: the bus navigation alone, no master IMU (its stamps only set
        # the slave's rate).
        nav_m, master = read_nav(run_dir / BUS_NAV_FILE), None
    return TransferInputs(slave, master, nav_m, np.asarray(sensors["lever_arm_m"], dtype=float),
                          sensors["slave_grade"], sensors["master_grade"],
                          flexure_model(sensors["flexure"]["sigma_arcmin"],
                                        sensors["flexure"]["tau_s"]), truth,
                          {"run_dir": str(run_dir)}, vibration_model(sensors.get("vibration")),
                          vibration_model(sensors.get("engine_vibration")),
                          bending_model(sensors["flexure"]["bending_rad_per_g"]), accuracy)


def inputs_from_files(master_nav, master_imu, slave_imu, lever_arm_m, slave_grade,
                      master_grade="navigation", flexure=None, vibration=None):
    """Inputs from user files (no truth); ``vibration`` the slave's, e.g.
    :func:`broadband_vibration`; ``master_imu`` None: the master as a bus delivers it."""
    r = np.asarray(lever_arm_m, dtype=float)
    if r.shape != (3,) or not np.all(np.isfinite(r)):
        raise InputError(f"--lever-arm-m must be three finite numbers X,Y,Z, got "
                         f"{_plain(lever_arm_m)}")
    if master_imu is None:
        slave, master = read_imu(slave_imu, min_rows=4), None
    else:
        slave, master = common_records(read_imu(slave_imu), read_imu(master_imu))
    return TransferInputs(slave, master, read_nav(master_nav), r, slave_grade, master_grade,
                          flexure, None, {"master_nav": str(master_nav),
                                          "master_imu": None if master_imu is None
                                          else str(master_imu),
                                          "slave_imu": str(slave_imu)}, vibration)


def bus_span(slave, nav, latency_s, margin_s=0.0):
    """The slave increments whose intervals the bus ``nav`` covers at ``latency_s`` [s],
    ``margin_s`` [s] inside each end (room for an estimated latency)."""
    t0, t1 = nav.t[0] - latency_s + margin_s, nav.t[-1] - latency_s - margin_s
    out = slave.slice_time(t0 + float(np.median(slave.dt)) - _STAMP_TOL_S, t1 + _STAMP_TOL_S)
    if len(out) < 4 or out.t0 < t0 - _STAMP_TOL_S:
        raise InputError(f"the master navigation [{nav.t[0]:g}, {nav.t[-1]:g}] s (less the "
                         f"latency {latency_s:g} s) covers under 4 samples of the slave IMU "
                         f"[{slave.t0:g}, {slave.t[-1]:g}] s")
    return out


def _check_period(inputs, filter_period_s):
    dt = float(np.median(inputs.slave_imu.dt))
    if not np.isfinite(filter_period_s) or filter_period_s < dt * (1 - 1e-9):
        raise InputError(f"--filter-period-s {filter_period_s} is shorter than the IMU "
                         f"interval {dt:.6g} s")


def run_transfer(inputs, scheme, filter_period_s=0.1, *, flexure_handling="noise",
                 measurement="average", sigma_mu0_arcmin=60.0, use_vibration=True,
                 master_latency_s=0.0, estimate_latency=False):
    """Transfer-align the slave of ``inputs`` with one matching scheme.

    Parameters
    ----------
    inputs : TransferInputs
    scheme : str
        A name of :data:`sinsalign.transfer.SCHEMES`.
    filter_period_s : float
        Filter period [s], not shorter than the IMU interval.
    flexure_handling : {"none", "noise", "states"}
        Ignore flexure, treat it as correlated measurement noise (17 states), or
        estimate it (23 states); the latter two need known flexure statistics.
    measurement : {"average", "sample"}
        Measurements averaged over the filter period or sampled at its end.
    sigma_mu0_arcmin : float
        Prior sigma of the mounting misalignment [arcmin].
    use_vibration : bool
        Pass the inputs' vibration statistics to the filter (False: the filter ignores
        vibration, as before they were known).
    master_latency_s : float
        Bus latency of the master navigation [s] (0 to 1 s; no master IMU only).
    estimate_latency : bool
        Estimate the latency as a filter state (prior sigma 50 ms about
        ``master_latency_s``; no master IMU only).

    The master's error model is ``inputs.master_error`` (None: the filter's default); the
    result's ``master_error`` (summary key) says which, under ``source``.

    Returns
    -------
    sinsalign.transfer.TransferResult
    """
    parse_scheme(scheme)
    if flexure_handling not in FLEXURE_HANDLING:
        raise InputError(f"unknown flexure handling {flexure_handling!r}; use one of "
                         f"{', '.join(FLEXURE_HANDLING)}")
    _check_period(inputs, filter_period_s)
    flexure = None if flexure_handling == "none" else inputs.flexure
    model = "flexure" if flexure_handling == "states" and flexure is not None else "mu"
    accuracy = inputs.master_error
    priors = TransferPriors.from_grade(get_grade(inputs.slave_grade),
                                       get_grade(inputs.master_grade),
                                       sigma_mu0_arcmin=sigma_mu0_arcmin,
                                       **({} if accuracy is None else accuracy.prior_fields()))
    latency_s = check_latency(master_latency_s)
    slave = inputs.slave_imu
    if inputs.master_imu is None:
        margin = 3.0 * LatencyModel().sigma0_s if estimate_latency else 0.0
        slave = bus_span(slave, inputs.master_nav, latency_s, margin)
    elif latency_s or estimate_latency:
        raise InputError("--master-latency-s and --estimate-latency are for a master "
                         "delivered by a bus: leave --master-imu out")
    result = transfer_align(slave, inputs.master_imu, inputs.master_nav,
                            inputs.lever_arm_m, scheme, priors, model=model, flexure=flexure,
                            filter_period_s=filter_period_s, measurement=measurement,
                            truth=inputs.truth,
                            vibration=inputs.vibration if use_vibration else None,
                            master_vibration=inputs.master_vibration if use_vibration else None,
                            latency_s=latency_s,
                            latency=LatencyModel() if estimate_latency else None,
                            bending=None if flexure_handling == "none" else inputs.bending)
    result.master_error = {**result.master_error,
                           "source": "default" if accuracy is None else accuracy.source}
    return result


def history_frame(result):
    """The filter's time histories as a table (arc-minutes, deg/h, micro-g)."""
    data = {"t_s": result.t, "nis": result.nis}
    series = {"mu": (result.mu, result.sigma_mu, ARCMIN, "arcmin", MU_AXES),
              "phi": (result.phi, result.sigma_phi, ARCMIN, "arcmin", PHI_AXES),
              "gyro_bias": (result.gyro_bias, result.sigma_gyro_bias, DPH,
                            "dph", MU_AXES),
              "accel_bias": (result.accel_bias, result.sigma_accel_bias, UG, "ug", MU_AXES)}
    if result.theta is not None:
        series["theta_flex"] = (result.theta, result.sigma_theta, ARCMIN, "arcmin", MU_AXES)
    for name, (x, s, unit, suffix, axes) in series.items():
        for i, a in enumerate(axes):
            data[f"{name}_{a}_{suffix}"] = x[:, i] / unit
            data[f"sigma_{name}_{a}_{suffix}"] = s[:, i] / unit
    errors = {"mu_error": result.mu_error, "phi_error": result.phi_error}
    for name, e in errors.items():
        if e is not None:
            for i, a in enumerate(MU_AXES if name == "mu_error" else PHI_AXES):
                data[f"{name}_{a}_arcmin"] = e[:, i] / ARCMIN
    return pd.DataFrame(data)


def write_transfer(result, inputs, out_dir, options, notes=None):
    """Write ``summary.json``, ``transfer_history.parquet`` and ``manifest.json``.

    ``notes`` (dict) are added to the summary as they are.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = {"scheme": result.scheme, "model": result.model,
               **result.summary(),
               # A whole number of IMU intervals; drop the rounding noise of the sum.
               "filter_period_s": round(result.filter_period_s, 9),
               **(notes or {})}
    write_table(history_frame(result), out / "transfer_history.parquet")
    write_manifest(out, command="transfer", inputs={**inputs.source, **options,
                                                    "lever_arm_m": inputs.lever_arm_m.tolist(),
                                                    "slave_grade": inputs.slave_grade,
                                                    "master_grade": inputs.master_grade})
    write_json(summary, out / "summary.json")
    return summary


def _gather_inputs(run_dir, master_nav, master_imu, slave_imu, lever_arm_m, grade,
                   master_grade):
    files = (master_nav, master_imu, slave_imu)
    if run_dir is not None:
        if any(f is not None for f in files) or lever_arm_m is not None:
            raise InputError("give either RUN_DIR or --master-nav/--master-imu/--slave-imu/"
                             "--lever-arm-m, not both")
        inputs = inputs_from_run_dir(run_dir)
        if grade is not None:
            inputs.slave_grade = grade
        return inputs
    missing = [n for n, v in zip(("--master-nav", "--slave-imu", "--lever-arm-m"),
                                 (master_nav, slave_imu, lever_arm_m)) if v is None]
    if missing:
        raise InputError(f"missing {', '.join(missing)} (or give a fly RUN_DIR)")
    return inputs_from_files(*files, lever_arm_m, grade or "tactical", master_grade)


def transfer_command(out_dir, scheme, filter_period_s, *, run_dir=None, master_nav=None,
                     master_imu=None, slave_imu=None, lever_arm_m=None, grade=None,
                     master_grade="navigation", flexure=None, flexure_sigma_arcmin=None,
                     flexure_tau_s=None, measurement="average",
                     vibration_accel_rms_mps2=None, vibration_rate_rms_dps=None,
                     master_latency_s=None, estimate_latency=False,
                     bending_sigma_mrad_per_g=None, accept_inconsistent=False,
                     master_accuracy_values=None, master_error_tau_s=None):
    """``sins-testbed transfer``: gather the inputs, align, write the run directory.

    The inputs come from a fly ``run_dir`` or from the three files and the lever arm.
    ``flexure`` None (the default) means ``"noise"`` when the flexure statistics are
    known (the run's, or ``flexure_sigma_arcmin`` / ``flexure_tau_s``) and ``"none"``
    otherwise; the summary's ``flexure`` says which, and ``flexure_note`` why when the
    default fell back to none. The vibration options replace the inputs' slave vibration.
    ``bending_sigma_mrad_per_g`` (per axis) carries the slave station's bending under load
    as states with that prior (a run directory's flexure sets it itself).
    Without ``master_imu`` (or from a run directory with a bus) the summary's
    ``master_data`` is ``"bus"`` and it holds the latency given and, with
    ``estimate_latency``, the estimate (``latency_s``, ``sigma_latency_s``).
    A run whose data do not follow the master (``result.consistency``) raises, unless
    ``accept_inconsistent``: then it is written and its summary says ``consistent: false``
    and why.
    ``master_accuracy_values`` (``--master-accuracy POS_M,VEL_MPS,ATT_ARCSEC``, with
    ``master_error_tau_s``) replace the master's error model (the default's, or a fly run's
    own master INS's); the summary's ``master_error`` says which was used.

    Returns
    -------
    dict
        The summary (also in ``out_dir/summary.json``).

    Raises
    ------
    InputError
        For bad inputs, and for an inconsistent run without ``accept_inconsistent`` (the
        message names the likely cause).
    """
    inputs = _gather_inputs(run_dir, master_nav, master_imu, slave_imu, lever_arm_m, grade,
                            master_grade)
    if (flexure_sigma_arcmin is None) != (flexure_tau_s is None):
        raise InputError("give both --flexure-sigma-arcmin and --flexure-tau-s, or neither")
    if flexure_sigma_arcmin is not None:
        inputs.flexure = flexure_model(flexure_sigma_arcmin, flexure_tau_s)
    if bending_sigma_mrad_per_g is not None:
        inputs.bending = bending_prior(bending_sigma_mrad_per_g)
    known = inputs.flexure is not None or run_dir is not None or flexure_sigma_arcmin is not None
    notes = {}
    if flexure is None:
        flexure = "noise" if known else "none"
        if not known:
            notes["flexure_note"] = ("no flexure statistics given (--flexure-sigma-arcmin, "
                                     "--flexure-tau-s): flexure ignored, as --flexure none")
    elif flexure != "none" and not known:
        raise InputError(f"--flexure {flexure} needs the flexure statistics: give "
                         "--flexure-sigma-arcmin and --flexure-tau-s, or --flexure none")
    notes["flexure"] = flexure
    if vibration_accel_rms_mps2 is not None or vibration_rate_rms_dps is not None:
        inputs.vibration = broadband_vibration(vibration_accel_rms_mps2 or 0.0,
                                               vibration_rate_rms_dps or 0.0)
    if master_accuracy_values is not None:
        inputs.master_error = master_accuracy(master_accuracy_values, master_error_tau_s)
    elif master_error_tau_s is not None:
        raise InputError("--master-error-tau-s goes with --master-accuracy POS_M,VEL_MPS,"
                         "ATT_ARCSEC")
    result = run_transfer(inputs, scheme, filter_period_s, flexure_handling=flexure,
                          measurement=measurement, master_latency_s=master_latency_s or 0.0,
                          estimate_latency=estimate_latency)
    notes["master_data"] = "imu" if inputs.master_imu is not None else "bus"
    check = result.consistency
    if not (check.consistent or accept_inconsistent):
        # Unmodelled flexure is the commonest cause the data checks cannot name.
        hint = ("; flexure is ignored: if the slave's mount flexes, give "
                "--flexure-sigma-arcmin and --flexure-tau-s"
                if flexure == "none" and check.cause == "unknown" else "")
        raise InputError(f"inconsistent transfer alignment: {check.reason} (window NIS "
                         f"{check.nis_window_median:.3g} times its expected value, bound "
                         f"{check.nis_bound:.3g}){hint}; --accept-inconsistent writes the run "
                         "anyway")
    options = {"scheme": scheme, "filter_period_s": filter_period_s, "flexure": flexure,
               "measurement": measurement,
               "vibration_accel_rms_mps2": vibration_accel_rms_mps2,
               "vibration_rate_rms_dps": vibration_rate_rms_dps,
               "master_latency_s": master_latency_s, "estimate_latency": estimate_latency,
               "bending_sigma_mrad_per_g": bending_sigma_mrad_per_g,
               "accept_inconsistent": accept_inconsistent,
               "master_accuracy": (None if master_accuracy_values is None
                                   else _plain(master_accuracy_values)),
               "master_error_tau_s": master_error_tau_s}
    return write_transfer(result, inputs, out_dir, options, notes)
