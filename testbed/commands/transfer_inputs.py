"""What a transfer alignment is given: the inputs of a fly run (in memory or its
directory) or of any user files, brought onto common time stamps.

A slave IMU sampled faster than the master (the fly pipeline raises the slave rate
for wing vibration) is brought onto the master's stamps by summing its increments
over each master interval: that is exactly what the same instrument would output at
the lower rate (angle and velocity increments are integrals). Without a master IMU the
master is its navigation alone, as a data bus delivers it (:func:`bus_span`).

The filter's models of what the inputs do not say are built here too: flexure
(:func:`flexure_model`), bending under load (:func:`bending_model`), vibration
(:func:`vibration_model`, :func:`broadband_vibration`) and the master's error
(:mod:`testbed.commands.master_accuracy`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sinsalign.io import ImuRecord, read_imu, read_nav, read_table
from sinsalign.errors import InputError
from sinsalign.units import ARCMIN, DEG, MRAD
from sinsalign.vibration import Vibration
from sinsalign.strapdown import NavSolution
from sinsalign.transfer import FlexureModel, TransferTruth
from sinsalign.transfer.bending import BendingModel

from aircraft_scenarios.sensors import Vibration as SpecVibration
from testbed.commands.fly import BUS_NAV_FILE
from testbed.commands.master_accuracy import MasterAccuracy, fly_master_accuracy, master_psi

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


def plain_numbers(values):
    """Numbers as a user wrote them (no numpy reprs in messages)."""
    return np.asarray(values, dtype=float).tolist()


def flexure_model(sigma_arcmin, tau_s):
    """The filter's flexure statistics, or None when there is no dynamic flexure."""
    sigma = np.asarray(sigma_arcmin, dtype=float) * ARCMIN
    tau = np.asarray(tau_s, dtype=float)
    if not (np.all(np.isfinite(sigma)) and np.all(sigma >= 0)):
        raise InputError(f"flexure sigma must be >= 0 arcmin, got {plain_numbers(sigma_arcmin)}")
    if not (np.all(np.isfinite(tau)) and np.all(tau > 0)):
        raise InputError(f"flexure correlation time must be > 0 s, got {plain_numbers(tau_s)}")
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
                         f"{plain_numbers(sigma_mrad_per_g)}")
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
                         f"{plain_numbers(lever_arm_m)}")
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
