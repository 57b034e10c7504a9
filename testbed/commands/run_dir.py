"""The run directory of ``fly``: its tables, manifest, picture and summary, written atomically.

:func:`run_tables` turns the synthesis (:class:`testbed.synth.run.FlyProducts`) into the
tables ``truth_master``, ``truth_slave`` (trajectory format at every JSBSim step, plus extra
columns), ``imu_master`` (JSBSim rate), ``imu_slave`` (the slave rate), ``nav_master`` and,
with ``[master] bus_rate_hz``, ``nav_master_bus`` (the bus navigation, receive stamps);
:func:`write_run` writes them with ``manifest.json`` (:func:`run_manifest`) and the picture
``flight.png`` (:mod:`testbed.commands.flight_picture`) into a temporary sibling directory
renamed at the end. Formats: docs/conventions.md.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from concurrent.futures import wait
from pathlib import Path

import numpy as np

from sinsalign.strapdown import NavSolution
from sinsalign.units import ARCMIN, ARCSEC
from sinsalign.vibration import BAND_HZ
from testbed.commands import flight_picture
from testbed.commands.fly import BUS_NAV_FILE, RUN_FILES, check_out_dir
from testbed.manifest import provenance
from testbed.synth.imu import STREAMS, imu_to_frame
from testbed.synth.master_ins import BARO, nav_errors
from testbed.synth.run import MASTER_SAMPLES_PER_CYCLE, OMEGA_COLUMNS
from testbed.truth.flexure import SPAN_FACTOR
from testbed.truth.vibration import BROADBAND_TONES

__all__ = ["run_tables", "run_manifest", "write_run", "run_summary"]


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
    tables = {"truth_master": master, "truth_slave": slave,
              "imu_master": imu_to_frame(p.imu_master), "imu_slave": imu_to_frame(p.imu_slave),
              "nav_master": p.nav_master.to_frame()}
    if p.nav_bus is not None:
        tables[BUS_NAV_FILE.removesuffix(".parquet")] = p.nav_bus.to_frame()
    return tables


# --- manifest ----------------------------------------------------------------------------

def run_manifest(spec, p, flight_attrs):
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
        "master_ins": {"gravity": "j2", "vertical_channel": BARO.to_dict(),
                       "initial_errors": p.ins_errors.to_dict()},
        "jsbsim": jsb,
        "master_bus": _bus_manifest(spec, p),
        "files": _files(p),
        **provenance(),
    }


def _bus_manifest(spec, p):
    """What the bus navigation is: None without one."""
    if p.nav_bus is None:
        return None
    return {"file": BUS_NAV_FILE, "bus_rate_hz": float(spec.master.bus_rate_hz),
            "latency_s": float(spec.master.latency_s),
            "stamps": "receive time: valid latency_s earlier"}


def _files(p):
    """The files of the run directory (the bus navigation before the manifest)."""
    files = list(RUN_FILES)
    if p.nav_bus is not None:
        files.insert(files.index("manifest.json"), BUS_NAV_FILE)
    return files


# --- writing -----------------------------------------------------------------------------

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
        Draws ``flight.png`` while the tables are written (``fly``'s child process,
        :mod:`testbed.commands.fly`); default: in this process.

    Returns
    -------
    Path
    """
    out = check_out_dir(out_dir, overwrite)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    picture = None
    try:
        series = flight_picture.picture_series(tables, manifest["inputs"]["scenario"]["name"])
        if pictures is not None:
            picture = pictures.submit(flight_picture.plot_flight, series, tmp / "flight.png")
        for name, df in tables.items():
            df.to_parquet(tmp / f"{name}.parquet", index=False)
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
        if picture is None:
            flight_picture.plot_flight(series, tmp / "flight.png")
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


# --- the summary -----------------------------------------------------------------------

def run_summary(spec, p, out, walls):
    """The summary ``fly`` prints (:func:`testbed.commands.fly.run_fly`)."""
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
        "files": _files(p),
    }
