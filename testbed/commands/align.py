"""`sins-testbed align`: static-base alignment of any IMU file, written as a run directory.

Every method starts from a coarse attitude: the inertial-frame (i0) coarse
alignment, which stays accurate on a swaying base. ``pi`` and ``kf`` refine it.
The reported attitude is the one at the last sample of the record.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy.ndimage import uniform_filter1d

from sinsalign.static import coarse, pi as pi_align
from sinsalign.earth import GRAVITY_MODELS
from sinsalign.errormodel import STATIC_STATE_NAMES
from sinsalign.static.kf import fine_align
from sinsalign.static.priors import AlignmentPriors
from sinsalign.errors import InputError
from sinsalign.io import read_imu, write_json, write_table
from sinsalign.units import ARCMIN, DPH, UG
from sinsalign.rotations import dcm_to_euler
from sinsalign.sensors import get_grade
from sinsalign.strapdown import NavSolution, strapdown

from testbed.manifest import write_manifest

METHODS = ("coarse", "pi", "kf")
#: Rate of the attitude history written for coarse and pi [Hz].
HISTORY_RATE_HZ = 10.0
#: Window of the moving average that separates base vibration from the velocity error [s].
JITTER_WINDOW_S = 0.2


def _attitude_dict(C_bn):
    pitch, roll, yaw = (float(np.degrees(a)) for a in dcm_to_euler(C_bn))
    return {"pitch_deg": pitch, "roll_deg": roll, "yaw_deg": yaw,
            "heading_deg": float((-yaw) % 360.0)}


def _check_site(lat_deg, lon_deg, h_m):
    for name, value in (("--lat-deg", lat_deg), ("--lon-deg", lon_deg), ("--h-m", h_m)):
        if not np.isfinite(value):
            raise InputError(f"{name} must be a finite number, got {value}")
    if abs(lat_deg) > 90.0:
        raise InputError(f"--lat-deg {lat_deg} is beyond +-90 deg")
    if not -500.0 <= h_m <= 20000.0:
        raise InputError(f"--h-m {h_m} is outside the plausible range -500 ... 20000 m")


def _mechanised_history(imu, C_bn0, site, gravity="j2"):
    """The attitude propagated from an aligned start, decimated, as a trajectory table."""
    lat, lon, h = site
    init = NavSolution(imu.t0, lat, lon, h, np.zeros(3), C_bn0)
    nav = strapdown(imu.t, imu.dtheta, imu.dv, init, gravity=gravity)
    step = max(1, int(round(1.0 / (HISTORY_RATE_HZ * np.median(imu.dt)))))
    idx = np.unique(np.r_[np.arange(0, len(nav), step), len(nav) - 1])
    return NavSolution(nav.t[idx], nav.lat[idx], nav.lon[idx], nav.h[idx],
                       nav.v_n[idx], nav.C_bn[idx]).to_frame()


def base_motion_velocity(imu, C_bn0, site, grade, gravity="j2"):
    """Velocity jitter of the base (engine vibration, people, wind) [m/s], from the record.

    The mechanised velocity minus its 0.2 s moving average holds the base's vibration
    plus the velocity random walk's own share, ``vrw^2 w / 12``; the latter is removed.
    The Kalman filter adds the result to its velocity-measurement noise.
    """
    lat, lon, h = site
    nav = strapdown(imu.t, imu.dtheta, imu.dv, NavSolution(imu.t0, lat, lon, h, np.zeros(3), C_bn0),
                    gravity=gravity)
    n = max(3, int(round(JITTER_WINDOW_S / np.median(imu.dt))))
    residual = nav.v_n - uniform_filter1d(nav.v_n, n, axis=0, mode="nearest")
    jitter2 = float(np.mean(residual**2))
    own2 = grade.vrw_mps_rts**2 * JITTER_WINDOW_S / 12.0
    return float(np.sqrt(max(0.0, jitter2 - own2)))


def _kf_history(res):
    df = pd.DataFrame({"t_s": res.t, "pass": res.pass_index})
    pitch, roll, yaw = dcm_to_euler(res.C_bn_history)
    df["pitch_deg"], df["roll_deg"], df["yaw_deg"] = np.degrees([pitch, roll, yaw])
    for i, name in enumerate(STATIC_STATE_NAMES):
        df[name] = res.x[:, i]
        df[f"sigma_{name}"] = res.sigma[:, i]
    df["nis"] = res.nis
    return df


def run_align(imu_path, lat_deg, method, out_dir, lon_deg=0.0, h_m=0.0, grade="navigation",
              filter_period_s=None, base_motion_mps=None, gravity="j2"):
    """Align the IMU record in ``imu_path``; write ``summary.json``, a history and a manifest.

    ``base_motion_mps`` is the base's velocity jitter the Kalman filter allows for
    (``kf`` only); by default it is estimated from the record
    (:func:`base_motion_velocity`). ``gravity`` is the normal-gravity model the record
    was made with, ``"j2"`` or ``"somigliana"`` (:func:`sinsalign.earth.gravity_n`):
    the wrong one tilts the level by about 0.4 arcsec.

    Returns
    -------
    dict
        The summary (also written to ``out_dir/summary.json``).
    """
    if method not in METHODS:
        raise InputError(f"unknown method {method!r}; use one of {', '.join(METHODS)}")
    _check_site(lat_deg, lon_deg, h_m)
    if gravity not in GRAVITY_MODELS:
        raise InputError(f"unknown gravity model {gravity!r}; use one of "
                         f"{', '.join(GRAVITY_MODELS)}")
    imu_grade = get_grade(grade)
    for name, value in (("--filter-period-s", filter_period_s),
                        ("--base-motion-mps", base_motion_mps)):
        if value is not None and method != "kf":
            raise InputError(f"{name} applies to --method kf only")
    if base_motion_mps is not None and not (np.isfinite(base_motion_mps) and base_motion_mps >= 0):
        raise InputError(f"--base-motion-mps must be >= 0, got {base_motion_mps}")
    imu = read_imu(imu_path)
    dt = float(np.median(imu.dt))
    if filter_period_s is not None and not filter_period_s >= dt * (1 - 1e-9):
        raise InputError(f"--filter-period-s {filter_period_s} is shorter than the IMU "
                         f"interval {dt:.6g} s")
    site = (np.radians(lat_deg), np.radians(lon_deg), float(h_m))
    args = (imu, *site)

    # The analytic method checks that the record is static (mean rate and specific force
    # near the Earth rate and g); i0 alone would accept a rotating record.
    analytic = coarse.analytic(*args, gravity=gravity)
    start = coarse.inertial_frame(*args, gravity=gravity)
    summary = {"method": method, "grade": grade, "lat_deg": lat_deg, "lon_deg": lon_deg,
               "h_m": h_m, "gravity": gravity, "t_start_s": float(imu.t0), "t_end_s": float(imu.t[-1]),
               "n_samples": len(imu)}
    if method == "coarse":
        summary.update(_attitude_dict(start.C_bn))
        summary["coarse_methods"] = {
            "inertial_frame": _attitude_dict(start.C_bn),
            "analytic": _attitude_dict(analytic.C_bn),
            "double_vector": _attitude_dict(coarse.double_vector(*args, gravity=gravity).C_bn),
        }
        history = _mechanised_history(imu, start.C_bn0, site, gravity)
    elif method == "pi":
        res = pi_align.align(imu, *site, start.C_bn0, gravity=gravity)
        summary.update(_attitude_dict(res.C_bn))
        summary["sigma_phi_arcmin"] = (np.sqrt(np.diag(res.cov_phi)) / ARCMIN).tolist()
        history = _mechanised_history(imu, res.C_bn0, site, gravity)
    else:
        if base_motion_mps is None:
            base_motion_mps = base_motion_velocity(imu, start.C_bn0, site, imu_grade, gravity)
        priors = AlignmentPriors.from_grade(imu_grade, sway_velocity_mps=base_motion_mps)
        res = fine_align(imu, *site, start.C_bn0, priors,
                         filter_period_s=filter_period_s or 0.1, gravity=gravity)
        summary.update(_attitude_dict(res.C_bn))
        summary["sigma_phi_arcmin"] = res.sigma_phi_arcmin.tolist()
        summary["gyro_bias_dph"] = (res.gyro_bias / DPH).tolist()
        summary["accel_bias_ug"] = (res.accel_bias / UG).tolist()
        summary["filter_period_s"] = filter_period_s or 0.1
        summary["base_motion_mps"] = base_motion_mps
        summary["mean_nis"] = float(np.mean(res.nis))
        history = _kf_history(res)

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    name = "kf_history.parquet" if method == "kf" else "attitude.parquet"
    write_table(history, out / name)
    write_manifest(out, command="align", inputs={
        "imu": str(imu_path), "lat_deg": lat_deg, "lon_deg": lon_deg, "h_m": h_m,
        "method": method, "grade": grade, "gravity": gravity, "filter_period_s": filter_period_s,
        "base_motion_mps": base_motion_mps})
    write_json(summary, out / "summary.json")
    return summary
