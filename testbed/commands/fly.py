"""The ``fly`` pipeline: JSBSim flight -> master & slave truth -> IMUs -> master INS -> run dir.

:func:`run_fly` flies a scenario (:func:`testbed.flight.fly_truth`), builds

* the master-IMU truth at ``sensors.master_offset_m`` from the CG (rigid body), vibrated by
  the engine-driven airframe vibration ``sensors.engine_vibration``
  (:func:`testbed.flexure.airframe_vibration`, :func:`testbed.slave.vibrated_truth`);
* the slave truth at the lever arm ``sensors.lever_arm_m`` with the mounting misalignment
  ``sensors.mu_arcmin``, wing flexure and vibration (:mod:`testbed.flexure`), on the
  vibrating master, sampled ``factor`` times faster than JSBSim when the vibration needs it
  (at least :data:`SAMPLES_PER_CYCLE` samples per cycle of the highest wing or airframe
  vibration frequency);
* both IMUs' increments (:mod:`testbed.imu_synth`) and the master INS
  (:mod:`testbed.master_ins`),

and writes the DESIGN.md run directory atomically (a temporary sibling directory renamed at
the end): ``truth_master.parquet``, ``truth_slave.parquet`` (trajectory format at every JSBSim
step, plus extra columns), ``imu_master.parquet`` (JSBSim rate), ``imu_slave.parquet`` (the
slave rate), ``nav_master.parquet``, ``manifest.json`` and the picture ``flight.png``.

The master stays at the JSBSim rate (its truth is the JSBSim record's, every step): the
airframe vibration must have at least :data:`MASTER_SAMPLES_PER_CYCLE` master samples per
cycle (:func:`check_master_vibration`), which keeps the master increments' departure from
the exact integrals of the analytic vibration under 1 ug and 0.001 deg/h rms (see the
constant). The error-free master IMU still integrates back to its truth at rounding level
at any rate (the increments are the strapdown's exact inverse).

With ``sensors.imu_errors = false`` both IMUs are error-free and the master INS starts from
the exact truth.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from sinsalign import earth
from sinsalign.units import ARCMIN, ARCSEC
from sinsalign.rotations import euler_to_dcm
from sinsalign.strapdown import NAV_COLUMNS, NavSolution

from sinsalign.vibration import BAND_HZ
from testbed.truth.flexure import (BROADBAND_TONES, SPAN_FACTOR, AirframeVibration,
    FlexureMotion, airframe_vibration, flexure_motion)
from testbed.synth.imu import STREAMS, SyntheticImu, imu_to_frame, sensor_rngs, synthesize_imu
from testbed.manifest import provenance
from testbed.synth.master_ins import (InitialErrors, InitialErrorSigmas, draw_initial_errors,
    nav_errors, run_master_ins)
from testbed.truth.slave import (fine_times, offset_truth, omega_ib_from_attitude, slave_truth,
    vibrated_truth)

__all__ = ["SAMPLES_PER_CYCLE", "MASTER_SAMPLES_PER_CYCLE", "RUN_FILES", "FlyProducts",
           "run_fly", "synthesize_run", "run_tables", "write_run", "plot_flight",
           "slave_rate_factor", "check_master_vibration",
           "cg_truth_from_frame", "synthetic_flight"]

#: Minimum slave samples per cycle of the highest vibration frequency.
SAMPLES_PER_CYCLE = 10
#: Minimum master (JSBSim-rate) samples per cycle of the highest airframe vibration
#: frequency (half the Nyquist frequency). Measured against the exact integrals of the
#: analytic vibration (a 20 times finer record), the c172p idle modes (25.7 Hz, 0.1 m/s^2,
#: 2") give master increments off by 0.12 ug / 1e-4 deg/h rms and 5e-4 ug / 1e-5 deg/h in
#: the mean at 200 Hz (7.8 samples per cycle), 0.8 ug / 7e-4 deg/h rms at 100 Hz (3.9).
MASTER_SAMPLES_PER_CYCLE = 4
#: Files of a fly run directory.
RUN_FILES = ("truth_master.parquet", "truth_slave.parquet", "imu_master.parquet",
             "imu_slave.parquet", "nav_master.parquet", "manifest.json", "flight.png")
_OMEGA_COLUMNS = ("omega_ib_x_radps", "omega_ib_y_radps", "omega_ib_z_radps")


@dataclass
class FlyProducts:
    """Everything a fly run computes (in memory).

    Attributes
    ----------
    truth_master : NavSolution
        Master-IMU truth at the JSBSim steps, shape (n,).
    omega_im_m : ndarray, shape (n, 3)
        Master inertial body rates [rad/s].
    load_factor_g : ndarray, shape (n,)
        Load factor of the flight [g].
    truth_slave : NavSolution
        Slave truth at the slave rate, shape ((n - 1) factor + 1,).
    flex : FlexureMotion
        Flexure at the slave rate.
    factor : int
        Slave samples per JSBSim step.
    imu_master, imu_slave : SyntheticImu
    nav_master : NavSolution
        Master INS, shape (n,) (the start, then every master IMU time).
    ins_errors : InitialErrors
        Initial errors of the master INS.
    airframe : AirframeVibration or None
        Airframe (engine) vibration of the master at the slave rate; None when there is
        none (then the master truth is the rigid body's, bit for bit).
    """

    truth_master: NavSolution
    omega_im_m: np.ndarray
    load_factor_g: np.ndarray
    truth_slave: NavSolution
    flex: FlexureMotion
    factor: int
    imu_master: SyntheticImu
    imu_slave: SyntheticImu
    nav_master: NavSolution
    ins_errors: InitialErrors
    airframe: AirframeVibration | None = None


# --- inputs ------------------------------------------------------------------------------

def cg_truth_from_frame(df):
    """CG truth, inertial body rates and load factor from a :func:`fly_truth` table.

    Parameters
    ----------
    df : pandas.DataFrame
        Needs the trajectory columns (DESIGN.md) and ``load_factor_g``.

    Returns
    -------
    nav : NavSolution
    omega_ib_b : ndarray, shape (n, 3)
        Body rates at the samples, from the attitude history
        (:func:`omega_ib_from_attitude`), not the table's ``omega_ib`` columns:
        JSBSim turns its attitude over each step with the rate logged at the step's
        start (see :mod:`testbed.flight`), so the logged rate is half a step ahead of
        the attitude. The lever-arm velocity and acceleration of every offset point
        must follow the attitude (with the logged rates, acceleration matching under
        wing rock was off by 2 arcmin on error-free data).
    load_factor_g : ndarray, shape (n,)
    """
    need = list(NAV_COLUMNS) + ["load_factor_g"]
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise ValueError(f"flight table: missing column(s) {', '.join(missing)}")
    if len(df) < 3:
        raise ValueError("flight table: need at least 3 rows")
    nav = NavSolution.from_frame(df)
    return nav, omega_ib_from_attitude(nav), df["load_factor_g"].to_numpy(dtype=float)


def slave_rate_factor(spec):
    """Slave samples per JSBSim step: >= SAMPLES_PER_CYCLE per cycle of the top vibration.

    The slave sees its wing vibration and the airframe vibration it inherits.
    """
    s = spec.sensors
    f_max = max(s.vibration.to_si().max_freq_hz, s.engine_vibration.to_si().max_freq_hz)
    return max(1, math.ceil(SAMPLES_PER_CYCLE * f_max / spec.rate_hz - 1e-9))


def check_master_vibration(spec):
    """Reject airframe vibration the JSBSim-rate master cannot carry.

    Raises
    ------
    ValueError
        Naming the field, when a mode (or the broadband band's top) has fewer than
        :data:`MASTER_SAMPLES_PER_CYCLE` samples per cycle at ``rate_hz``.
    """
    ev = spec.sensors.engine_vibration
    f_ok = spec.rate_hz / MASTER_SAMPLES_PER_CYCLE
    why = (f"is above rate_hz / {MASTER_SAMPLES_PER_CYCLE} = {f_ok:g} Hz (the master IMU "
           f"samples at the JSBSim rate {spec.rate_hz:g} Hz; raise rate_hz)")
    for i, m in enumerate(ev.modes):
        if m.freq_hz > f_ok and (m.accel_amplitude_mps2 > 0 or m.angular_amplitude_arcsec > 0):
            raise ValueError(f"sensors.engine_vibration.modes.{i}.freq_hz: {m.freq_hz:g} Hz "
                             f"{why}")
    top = BAND_HZ[1]
    for name in ("broadband_accel_rms_mps2", "broadband_gyro_rms_dps"):
        if getattr(ev, name) > 0 and top > f_ok:
            raise ValueError(f"sensors.engine_vibration.{name}: the broadband band's top, "
                             f"{top:g} Hz, {why}")


def _master_truth(spec, rigid, omega, factor, rng):
    """Master truth and rates at the JSBSim steps, and its airframe vibration at the slave
    rate (None without: then the rigid truth itself)."""
    ev = spec.sensors.engine_vibration.to_si()
    if ev.is_empty:
        return rigid, omega, None
    check_master_vibration(spec)
    vib = airframe_vibration(fine_times(rigid.t, factor), ev, rng)
    return (*vibrated_truth(rigid, omega, vib.every(factor)), vib)


def synthetic_flight(duration_s=120.0, rate_hz=200.0, lat_deg=45.0, lon_deg=10.0, h_m=3000.0,
                     speed_mps=200.0, turn_rate_dps=1.5, bank_deg=15.0, rock_deg=10.0,
                     rock_hz=0.2, heave_m=5.0, heave_hz=0.05):
    """An analytic CG truth in :func:`fly_truth`'s format, for tests and work without JSBSim.

    A constant-rate turn in the tangent plane of the start (position and velocity exact
    derivatives of each other), bank plus wing rocking ``rock_deg sin(2 pi rock_hz t)``,
    a vertical heave, a small pitch oscillation. Body rates are estimated from the attitude
    samples (:func:`omega_ib_from_attitude`); the load factor is ``1 / cos(roll)``.

    Returns
    -------
    pandas.DataFrame
        Trajectory columns, ``omega_ib_{x,y,z}_radps``, ``load_factor_g``.
    """
    t = np.arange(int(round(duration_s * rate_hz)) + 1) / rate_hz
    lat0, lon0 = np.radians(lat_deg), np.radians(lon_deg)
    w = np.radians(turn_rate_dps)
    psi = w * t
    v_h = speed_mps * np.column_stack([-np.sin(psi), np.cos(psi)])
    if w == 0.0:
        p_h = np.outer(t, v_h[0])
    else:
        p_h = speed_mps / w * np.column_stack([np.cos(psi) - 1.0, np.sin(psi)])
    wh = 2.0 * np.pi * heave_hz
    p = np.column_stack([p_h, heave_m * np.sin(wh * t)])
    v = np.column_stack([v_h, heave_m * wh * np.cos(wh * t)])
    C_ne0 = earth.C_ne(lat0, lon0)
    r_e = earth.geodetic_to_ecef(lat0, lon0, h_m) + p @ C_ne0.T
    lat, lon, h = earth.ecef_to_geodetic(r_e)
    v_n = np.einsum("kji,kj->ki", earth.C_ne(lat, lon), v @ C_ne0.T)
    roll = np.radians(bank_deg + rock_deg * np.sin(2.0 * np.pi * rock_hz * t))
    pitch = np.radians(2.0 + 0.5 * np.sin(2.0 * np.pi * 0.1 * t))
    nav = NavSolution(t, lat, lon, h, v_n, euler_to_dcm(pitch, roll, psi))
    df = nav.to_frame()
    omega = omega_ib_from_attitude(nav)
    for i, c in enumerate(_OMEGA_COLUMNS):
        df[c] = omega[:, i]
    df["load_factor_g"] = 1.0 / np.cos(roll)
    return df


# --- synthesis ---------------------------------------------------------------------------

def synthesize_run(spec, flight, factor=None):
    """Truths, IMUs and master INS of a scenario, from its CG flight table.

    Parameters
    ----------
    spec : aircraft_scenarios.ScenarioSpec
    flight : pandas.DataFrame
        :func:`testbed.flight.fly_truth` output (or :func:`synthetic_flight`).
    factor : int, optional
        Slave samples per JSBSim step; default :func:`slave_rate_factor`.

    Returns
    -------
    FlyProducts
    """
    s = spec.sensors
    rngs = sensor_rngs(s.seed)
    nav_cg, omega, n_g = cg_truth_from_frame(flight)
    factor = slave_rate_factor(spec) if factor is None else factor
    rigid = offset_truth(nav_cg, omega, s.master_offset_m)
    truth_m, omega_m, vib = _master_truth(spec, rigid, omega, factor, rngs["engine_vibration"])
    t_f = fine_times(rigid.t, factor)
    flex = flexure_motion(t_f, truth_m.t, n_g, s.lever_arm_m, s.flexure, s.vibration.to_si(),
                          rngs["flexure"], rngs["vibration"])
    truth_s = slave_truth(rigid, omega, s.lever_arm_m, np.asarray(s.mu_arcmin) * ARCMIN,
                          flex, factor, airframe=vib)
    imu_m = synthesize_imu(truth_m, s.master_grade, rngs["master_imu"], s.imu_errors)
    imu_s = synthesize_imu(truth_s, s.slave_grade, rngs["slave_imu"], s.imu_errors)
    sigmas = InitialErrorSigmas() if s.imu_errors else InitialErrorSigmas((0, 0, 0), (0, 0, 0),
                                                                          (0, 0, 0))
    ins_errors = draw_initial_errors(rngs["master_ins"], sigmas)
    nav_m = run_master_ins(imu_m.t, imu_m.dtheta, imu_m.dv, truth_m.at(0), ins_errors)
    return FlyProducts(truth_m, omega_m, n_g, truth_s, flex, int(factor), imu_m, imu_s, nav_m,
                       ins_errors, vib)


def run_tables(p):
    """The run directory's tables (name -> DataFrame) of a :class:`FlyProducts`."""
    master = p.truth_master.to_frame()
    for i, c in enumerate(_OMEGA_COLUMNS):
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
        raise ValueError(f"out_dir: {out} exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not overwrite:
        raise ValueError(f"out_dir: {out} exists and is not empty (use overwrite)")
    return out


def write_run(tables, manifest, out_dir, overwrite=False):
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

    Returns
    -------
    Path
    """
    out = _check_out_dir(out_dir, overwrite)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    try:
        for name, df in tables.items():
            df.to_parquet(tmp / f"{name}.parquet", index=False)
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
        plot_flight(tmp, tmp / "flight.png")
        if out.is_dir():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
            os.replace(out, old / "run")
            os.replace(tmp, out)
            shutil.rmtree(old)
        else:
            os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out


def plot_flight(run_dir, png_path=None):
    """A picture of a fly run: track, height, attitude, load factor, flexure, master INS.

    Parameters
    ----------
    run_dir : str or Path
        A fly run directory (reads the truth and nav tables and the manifest).
    png_path : str or Path, optional
        Default ``run_dir / "flight.png"``.

    Returns
    -------
    Path
        The PNG written.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    run_dir = Path(run_dir)
    png_path = Path(png_path) if png_path is not None else run_dir / "flight.png"
    tm = pd.read_parquet(run_dir / "truth_master.parquet")
    ts = pd.read_parquet(run_dir / "truth_slave.parquet")
    nav = pd.read_parquet(run_dir / "nav_master.parquet")
    name = json.loads((run_dir / "manifest.json").read_text())["inputs"]["scenario"]["name"]
    step = max(1, len(tm) // 4000)
    t = tm["t_s"].to_numpy()[::step]
    truth = NavSolution.from_frame(tm.iloc[::step])
    err = nav_errors(NavSolution.from_frame(nav.iloc[::step]), truth)
    R_M, R_N = earth.radii(truth.lat[0])
    east = (truth.lon - truth.lon[0]) * (R_N + truth.h[0]) * np.cos(truth.lat[0]) / 1e3
    north = (truth.lat - truth.lat[0]) * (R_M + truth.h[0]) / 1e3

    fig = Figure(figsize=(13, 12))
    FigureCanvasAgg(fig)
    ax = fig.subplots(4, 2)
    ax[0, 0].plot(east, north)
    ax[0, 0].plot(east[:1], north[:1], "o", label="start")
    ax[0, 0].set(xlabel="east [km]", ylabel="north [km]", title="ground track (master IMU)")
    # Equal scales by widening the data limits, so a straight track keeps a usable box.
    ax[0, 0].set_aspect("equal", adjustable="datalim")
    ax[0, 0].legend()
    ax[0, 1].plot(t, tm["h_m"].to_numpy()[::step])
    ax[0, 1].set(ylabel="height above ellipsoid [m]", title="height")
    for col in ("pitch_deg", "roll_deg"):
        ax[1, 0].plot(t, tm[col].to_numpy()[::step], label=col.split("_")[0])
    ax[1, 0].set(ylabel="[deg]", title="pitch and roll")
    ax[1, 0].legend()
    heading = np.degrees(np.unwrap(-np.radians(tm["yaw_deg"].to_numpy()[::step])))
    ax[1, 1].plot(t, heading - 360.0 * np.floor(heading[0] / 360.0))
    ax[1, 1].set(ylabel="heading [deg]", title="heading = -yaw (clockwise from North, unwrapped)")
    ax[2, 0].plot(t, tm["load_factor_g"].to_numpy()[::step])
    ax[2, 0].set(ylabel="load factor [g]", title="load factor")
    for axis in "xyz":
        ax[2, 1].plot(t, ts[f"theta_flex_{axis}_rad"].to_numpy()[::step] / ARCMIN, label=axis)
    ax[2, 1].set(ylabel="theta_flex [arcmin]", title="flexure angle slave vs master (without mu)")
    ax[2, 1].legend()
    for i, axis in enumerate("ENU"):
        ax[3, 0].plot(t, err["position_m"][:, i], label=axis)
        ax[3, 1].plot(t, err["phi_rad"][:, i] / ARCSEC, label=f"phi {axis}")
    ax[3, 0].set(ylabel="position error [m]", title="master INS position error")
    ax[3, 1].set(ylabel="misalignment [arcsec]", title="master INS attitude error")
    ax[3, 0].legend()
    ax[3, 1].legend()
    for a in ax.flat[1:]:
        a.set_xlabel("time [s]")
        a.grid(True, alpha=0.3)
    ax[0, 0].grid(True, alpha=0.3)
    fig.suptitle(f"fly: {name}")
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.05, top=0.94, hspace=0.45, wspace=0.22)
    fig.savefig(png_path, dpi=90)
    return png_path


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
    """Fly a scenario and write its run directory (DESIGN.md section 5).

    Parameters
    ----------
    spec : aircraft_scenarios.ScenarioSpec
    out_dir : str or Path
        Run directory to create (must not exist or be empty unless ``overwrite``).
    overwrite : bool
        Replace an existing directory.
    progress : callable, optional
        Passed to :func:`testbed.flight.fly_truth`.

    Returns
    -------
    dict
        Summary: sizes, rates, flexure RMS, master INS end errors, wall times [s].
    """
    from testbed.flight.simulate import fly_truth

    _check_out_dir(out_dir, overwrite)
    check_master_vibration(spec)          # before flying, not after
    w0 = time.perf_counter()
    flight = fly_truth(spec, progress=progress)
    w1 = time.perf_counter()
    p = synthesize_run(spec, flight)
    w2 = time.perf_counter()
    out = write_run(run_tables(p), _manifest(spec, p, flight.attrs), out_dir, overwrite)
    w3 = time.perf_counter()
    walls = {"flight": w1 - w0, "synthesis": w2 - w1, "write": w3 - w2, "total": w3 - w0}
    return _summary(spec, p, out, walls)
