"""``sins-testbed fly``: fly a scenario, synthesise its IMU data, write the run directory.

:func:`fly_scenario` is the command's orchestrator: load the scenario, apply the
overrides, :func:`run_fly`. :func:`run_fly` flies it
(:func:`testbed.flight.simulate.fly_truth`), synthesises truths, IMUs and master INS
(:func:`testbed.synth.run.synthesize_run`) and writes
the run directory atomically (a temporary sibling directory renamed at the end):
``truth_master.parquet``, ``truth_slave.parquet`` (trajectory format at every JSBSim step,
plus extra columns), ``imu_master.parquet`` (JSBSim rate), ``imu_slave.parquet`` (the slave
rate), ``nav_master.parquet``, ``manifest.json`` and the picture ``flight.png``
(:mod:`testbed.commands.flight_picture`). Formats: docs/conventions.md.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from concurrent.futures import wait
from pathlib import Path

import numpy as np

from sinsalign.errors import InputError
from sinsalign.strapdown import NavSolution
from sinsalign.units import ARCMIN, ARCSEC
from sinsalign.vibration import BAND_HZ
from testbed.commands.flight_picture import picture_series, picture_worker, plot_flight
from testbed.manifest import provenance
from testbed.synth.imu import STREAMS, imu_to_frame
from testbed.synth.master_ins import nav_errors
from testbed.synth.run import (MASTER_SAMPLES_PER_CYCLE, OMEGA_COLUMNS, check_master_vibration,
    synthesize_run)
from testbed.truth.flexure import SPAN_FACTOR
from testbed.truth.vibration import BROADBAND_TONES

__all__ = ["RUN_FILES", "fly_scenario", "run_fly", "run_tables", "write_run"]

#: Files of a fly run directory.
RUN_FILES = ("truth_master.parquet", "truth_slave.parquet", "imu_master.parquet",
             "imu_slave.parquet", "nav_master.parquet", "manifest.json", "flight.png")


def run_tables(p):
    """The run directory's tables (name -> DataFrame) of a
    :class:`testbed.synth.run.FlyProducts`."""
    master = p.truth_master.to_frame()
    for i, c in enumerate(OMEGA_COLUMNS):
        master[c] = p.omega_im_m[:, i]
    master["load_factor_g"] = p.load_factor_g
    vib = p.airframe.every(p.factor) if p.airframe is not None else None
    for i, axis in enumerate("xyz"):
        master[f"alpha_vib_{axis}_rad"] = vib.alpha[:, i] if vib is not None else 0.0
        master[f"d_vib_{axis}_m"] = vib.d[:, i] if vib is not None else 0.0
    nodes = slice(None, None, p.factor)
    slave = NavSolution(*(getattr(p.truth_slave, a)[nodes] for a in
                          ("t", "lat", "lon", "h", "v_n", "C_bn"))).to_frame()
    for i, axis in enumerate("xyz"):
        slave[f"theta_flex_{axis}_rad"] = p.flex.theta[nodes, i]
        slave[f"theta_flex_dot_{axis}_radps"] = p.flex.theta_dot[nodes, i]
        slave[f"d_flex_{axis}_m"] = p.flex.d[nodes, i]
    slave["load_factor_g"] = p.load_factor_g
    return {"truth_master": master, "truth_slave": slave,
            "imu_master": imu_to_frame(p.imu_master), "imu_slave": imu_to_frame(p.imu_slave),
            "nav_master": p.nav_master.to_frame()}


# --- manifest ----------------------------------------------------------------------------

def _manifest(spec, p, flight_attrs):
    """manifest.json: inputs (the validated scenario, seeds, geometry), models, provenance."""
    s = spec.sensors
    jsb = {k: flight_attrs[k] for k in ("jsbsim_version", "settle_s", "gravity", "trim")
           if k in flight_attrs}
    inputs = {
        "scenario": spec.model_dump(mode="json"),
        "seeds": {"sensors.seed": s.seed, "streams": list(STREAMS),
                  "gusts.seed": spec.gusts.seed,
                  "method": "numpy.random.SeedSequence(sensors.seed).spawn(len(streams))"},
        "lever_arm_m": list(s.lever_arm_m),
        "master_offset_m": list(s.master_offset_m),
        "mu_arcmin": list(s.mu_arcmin),
        "slave_rate_factor": p.factor,
    }
    return {
        "command": "fly",
        "inputs": inputs,
        "master_rate_hz": float(spec.rate_hz),
        "slave_rate_hz": float(spec.rate_hz) * p.factor,
        "truth_gravity": "j2",
        "flexure_model": {"span_factor": SPAN_FACTOR,
                          "broadband_band_hz": list(BAND_HZ),
                          "broadband_tones": BROADBAND_TONES},
        "engine_vibration_model": {"applied": p.airframe is not None,
                                   "at": "master (rigid body), inherited by the slave",
                                   "master_samples_per_cycle_min": MASTER_SAMPLES_PER_CYCLE},
        "imu_errors": {"master": p.imu_master.errors_dict(), "slave": p.imu_slave.errors_dict()},
        "master_ins": {"gravity": "j2", "vertical_channel": "free",
                       "initial_errors": p.ins_errors.to_dict()},
        "jsbsim": jsb,
        "files": list(RUN_FILES),
        **provenance(),
    }


# --- writing -----------------------------------------------------------------------------

def _check_out_dir(out_dir, overwrite):
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"out_dir: {out} exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not overwrite:
        raise InputError(f"out_dir: {out} exists and is not empty (use overwrite)")
    return out


def _draw(series, png_path):
    # The child's entry point: looks plot_flight up in this module, where tests replace it.
    plot_flight(series, png_path)


def write_run(tables, manifest, out_dir, overwrite=False, *, pictures=None):
    """Write a run directory atomically: a temporary sibling directory, then a rename.

    Parameters
    ----------
    tables : dict of str -> DataFrame
        Written as ``<name>.parquet``.
    manifest : dict
        Written as ``manifest.json``.
    out_dir : str or Path
        Must not exist or be empty, unless ``overwrite``.
    overwrite : bool
        Replace an existing run directory.
    pictures : concurrent.futures.Executor, optional
        Draws ``flight.png`` while the tables are written
        (:func:`testbed.commands.flight_picture.picture_worker`); default: in this process.

    Returns
    -------
    Path
    """
    out = _check_out_dir(out_dir, overwrite)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    picture = None
    try:
        series = picture_series(tables, manifest["inputs"]["scenario"]["name"])
        if pictures is not None:
            picture = pictures.submit(_draw, series, tmp / "flight.png")
        for name, df in tables.items():
            df.to_parquet(tmp / f"{name}.parquet", index=False)
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
        if picture is None:
            plot_flight(series, tmp / "flight.png")
        else:
            picture.result()
        if out.is_dir():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            os.replace(out, old / "run")
            os.replace(tmp, out)
            shutil.rmtree(old)
        else:
            os.replace(tmp, out)
    except BaseException:
        if picture is not None:
            wait([picture])          # the child must not write into a removed directory
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out


# --- the command -------------------------------------------------------------------------

def _summary(spec, p, out, walls):
    err = nav_errors(p.nav_master, p.truth_master)
    return {
        "out_dir": str(out),
        "scenario": spec.name,
        "duration_s": float(p.truth_master.t[-1] - p.truth_master.t[0]),
        "jsbsim_steps": len(p.truth_master) - 1,
        "master_rate_hz": float(spec.rate_hz),
        "slave_rate_hz": float(spec.rate_hz) * p.factor,
        "load_factor_range_g": [float(np.min(p.load_factor_g)), float(np.max(p.load_factor_g))],
        "theta_flex_rms_arcmin": (np.sqrt(np.mean(p.flex.theta**2, axis=0)) / ARCMIN).tolist(),
        "master_ins_end_error": {
            "position_m": err["position_m"][-1].tolist(),
            "velocity_mps": err["velocity_mps"][-1].tolist(),
            "phi_arcsec": (err["phi_rad"][-1] / ARCSEC).tolist(),
        },
        "wall_time_s": walls,
        "files": list(RUN_FILES),
    }


def run_fly(spec, out_dir, *, overwrite=False, progress=None):
    """Fly a scenario and write its run directory (docs/cli.md).

    Parameters
    ----------
    spec : aircraft_scenarios.ScenarioSpec
    out_dir : str or Path
        Run directory to create (must not exist or be empty unless ``overwrite``).
    overwrite : bool
        Replace an existing directory.
    progress : callable, optional
        Passed to :func:`testbed.flight.simulate.fly_truth`.

    Returns
    -------
    dict
        Summary: sizes, rates, flexure RMS, master INS end errors, wall times [s].
    """
    from testbed.flight.simulate import fly_truth

    _check_out_dir(out_dir, overwrite)
    check_master_vibration(spec)          # before flying, not after
    w0 = time.perf_counter()
    with picture_worker() as pictures:    # imports matplotlib while JSBSim flies
        flight = fly_truth(spec, progress=progress)
        w1 = time.perf_counter()
        p = synthesize_run(spec, flight)
        w2 = time.perf_counter()
        out = write_run(run_tables(p), _manifest(spec, p, flight.attrs), out_dir, overwrite,
                        pictures=pictures)
        w3 = time.perf_counter()
    walls = {"flight": w1 - w0, "synthesis": w2 - w1, "write": w3 - w2, "total": w3 - w0}
    return _summary(spec, p, out, walls)



def fly_scenario(scenario, overrides, out_dir, *, overwrite=False):
    """``sins-testbed fly``: load ``scenario`` (file or built-in name), apply ``overrides``
    (``KEY=VALUE`` strings), fly it and write its run directory; returns the summary."""
    from aircraft_scenarios import apply_overrides, load_scenario

    return run_fly(apply_overrides(load_scenario(scenario), list(overrides)), out_dir,
                   overwrite=overwrite)
