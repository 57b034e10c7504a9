"""Transfer alignment on fly products, a fly run directory, or any user files.

Gathers what :func:`sinsalign.transfer.transfer_align` needs -- master navigation,
master and slave increments on common time stamps, lever arm, grades, flexure
statistics and, for simulated runs, the truth -- runs it, and writes the run
directory (``summary.json``, ``transfer_history.parquet``, ``manifest.json``).

The inputs are gathered by :mod:`testbed.commands.transfer_inputs`.

Without a master IMU (``--master-nav`` and ``--slave-imu`` alone, or a fly run directory
with a bus, ``nav_master_bus.parquet``) the master is taken as an aircraft's data bus
delivers it (:mod:`sinsalign.transfer.bus`): the slave is aligned over the span the bus
covers at the given latency, and the latency can be estimated (``--estimate-latency``).

The master's error model (:class:`testbed.commands.master_accuracy.MasterAccuracy`): the
filter's navigation-grade default, ``--master-accuracy`` for plain files, or, for fly runs,
the statistics of their own free-inertial master INS over the record.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from sinsalign.transfer import parse_scheme
from sinsalign.io import write_json, write_table
from sinsalign.errors import InputError
from sinsalign.units import ARCMIN, DPH, UG
from sinsalign.sensors import get_grade
from sinsalign.transfer import TransferPriors, transfer_align
from sinsalign.transfer.latency import LatencyModel, check_latency
from sinsalign.transfer.schemes import SIZE

from testbed.campaigns.storage import MU_AXES, PHI_AXES
from testbed.commands.master_accuracy import master_accuracy
from testbed.commands.transfer_inputs import (plain_numbers, bending_prior, broadband_vibration,
                                              bus_span, flexure_model, inputs_from_files,
                                              inputs_from_run_dir)
from testbed.commands.transfer_picture import plot_transfer
from testbed.manifest import write_manifest

#: How flexure enters the filter: ignored, as correlated measurement noise, or as states.
FLEXURE_HANDLING = ("none", "noise", "states")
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
    """Write ``summary.json``, ``transfer_history.parquet``, ``transfer.png`` and
    ``manifest.json``.

    ``notes`` (dict) are added to the summary as they are.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = {"scheme": result.scheme, "model": result.model,
               **result.summary(),
               # A whole number of IMU intervals; drop the rounding noise of the sum.
               "filter_period_s": round(result.filter_period_s, 9),
               **(notes or {})}
    history = history_frame(result)
    write_table(history, out / "transfer_history.parquet")
    where = inputs.source.get("scenario") or inputs.source.get("run_dir") or "user files"
    plot_transfer(history, out / "transfer.png",
                  f"transfer: {result.scheme}, model {result.model}, "
                  f"T = {result.filter_period_s:.3g} s ({where})",
                  sum(SIZE[c] for c in parse_scheme(result.scheme)))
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
                                   else plain_numbers(master_accuracy_values)),
               "master_error_tau_s": master_error_tau_s}
    return write_transfer(result, inputs, out_dir, options, notes)
