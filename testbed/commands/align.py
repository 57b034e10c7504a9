"""`sins-testbed align`: static-base alignment of any IMU file, written as a run directory.

Every method starts from a coarse attitude: the inertial-frame (i0) coarse
alignment, which stays accurate on a swaying base. ``pi`` and ``kf`` refine it.
The reported attitude is the one at the last sample of the record (of the stationary
segment with ``segment="auto"``), with a sigma against the truth
(:mod:`testbed.commands.align_methods`). The run directory gets ``summary.json``, the
method's history, ``align.png`` (:mod:`testbed.commands.align_picture`) and, with
``report=True``, ``align_report.html`` / ``.pdf`` comparing every method
(:mod:`testbed.commands.align_report`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sinsalign import earth
from sinsalign.static import coarse
from sinsalign.earth import GRAVITY_MODELS
from sinsalign.static.noise import increment_noise
from sinsalign.static.segment import find_stationary
from sinsalign.errors import InputError
from sinsalign.io import read_imu, read_nav, write_json, write_table
from sinsalign.sensors import get_grade
from sinsalign.strapdown import NavSolution, strapdown

from testbed.commands import align_methods as am
from testbed.manifest import write_manifest

METHODS = ("coarse", "pi", "kf")
SEGMENTS = ("auto",)
#: Rate of the attitude trajectory written for coarse and pi [Hz].
HISTORY_RATE_HZ = 10.0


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


def _check_options(method, gravity, segment, filter_period_s, base_motion_mps, report):
    if method not in METHODS:
        raise InputError(f"unknown method {method!r}; use one of {', '.join(METHODS)}")
    if gravity not in GRAVITY_MODELS:
        raise InputError(f"unknown gravity model {gravity!r}; use one of "
                         f"{', '.join(GRAVITY_MODELS)}")
    if segment is not None and segment not in SEGMENTS:
        raise InputError(f"unknown segment {segment!r}; use {', '.join(SEGMENTS)}")
    for name, value in (("--filter-period-s", filter_period_s),
                        ("--base-motion-mps", base_motion_mps)):
        if value is not None and method != "kf" and not report:
            raise InputError(f"{name} applies to --method kf (or --report) only")
    if base_motion_mps is not None and not (np.isfinite(base_motion_mps) and base_motion_mps >= 0):
        raise InputError(f"--base-motion-mps must be >= 0, got {base_motion_mps}")


def _run_one(ctx, method, base_motion_mps, filter_period_s):
    start = coarse.inertial_frame(ctx.imu, *ctx.site, gravity=ctx.gravity)
    if method == "coarse":
        return am.run_coarse(ctx, increment_noise(ctx.imu))
    if method == "pi":
        return am.run_pi(ctx, start)
    return am.run_kf(ctx, start, base_motion_mps, filter_period_s)


def run_align(imu_path, lat_deg, method, out_dir, lon_deg=0.0, h_m=0.0, grade="navigation",
              filter_period_s=None, base_motion_mps=None, gravity="j2", segment=None,
              report=False, truth_path=None):
    """Align the IMU record in ``imu_path``; write ``summary.json``, histories, a picture.

    ``base_motion_mps`` is the base's velocity jitter the Kalman filter allows for
    (by default estimated from the record,
    :func:`sinsalign.static.noise.base_motion_velocity`). ``gravity`` is the
    normal-gravity model the record was made with, ``"j2"`` or ``"somigliana"``
    (:func:`sinsalign.earth.gravity_n`): the wrong one tilts the level by about 0.4
    arcsec. ``segment="auto"`` aligns on the longest stationary part of the record
    (:func:`sinsalign.static.segment.find_stationary`). ``report`` runs every method
    (coarse, pi, kf, kf on each half) and writes the comparison. ``truth_path`` (a
    trajectory file of the same record) puts the error against the truth in the picture.

    Returns
    -------
    dict
        The summary (also written to ``out_dir/summary.json``).
    """
    _check_options(method, gravity, segment, filter_period_s, base_motion_mps, report)
    _check_site(lat_deg, lon_deg, h_m)
    imu_grade = get_grade(grade)
    imu = read_imu(imu_path)
    truth = read_nav(truth_path) if truth_path is not None else None
    dt = float(np.median(imu.dt))
    if filter_period_s is not None and not filter_period_s >= dt * (1 - 1e-9):
        raise InputError(f"--filter-period-s {filter_period_s} is shorter than the IMU "
                         f"interval {dt:.6g} s")
    site = (np.radians(lat_deg), np.radians(lon_deg), float(h_m))
    summary = {"method": method, "grade": grade, "lat_deg": lat_deg, "lon_deg": lon_deg,
               "h_m": h_m, "gravity": gravity}
    if segment == "auto":
        coarse.check_site(*site)
        g = float(np.linalg.norm(earth.gravity_n(*site, gravity)))
        seg = find_stationary(imu, imu_grade, g)
        summary["segment"] = {"mode": "auto", **seg.to_dict(),
                              "record_start_s": float(imu.t0), "record_end_s": float(imu.t[-1])}
        imu = imu.slice_time(seg.t_start_s, seg.t_end_s)
    summary.update({"t_start_s": float(imu.t0), "t_end_s": float(imu.t[-1]),
                    "n_samples": len(imu)})
    # The analytic method checks that the record is static (mean rate and specific force
    # near the Earth rate and g); i0 alone would accept a rotating record.
    coarse.analytic(imu, *site, gravity=gravity)
    ctx = am.Context(imu, site, imu_grade, gravity)
    if report:
        estimates = am.run_all(ctx, base_motion_mps, filter_period_s)
        chosen = next(e for e in estimates if e.name == method)
    else:
        estimates, chosen = None, _run_one(ctx, method, base_motion_mps, filter_period_s)
    summary.update(chosen.summary())

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    from testbed.commands.align_picture import plot_align

    if method == "kf":
        write_table(chosen.history, out / "kf_history.parquet")
    else:
        write_table(chosen.history, out / f"{method}_history.parquet")
        write_table(_mechanised_history(imu, chosen.C_bn0, site, gravity),
                    out / "attitude.parquet")
    plot_align(chosen, out / "align.png", truth=truth,
               title=f"align --method {method}: {Path(imu_path).name}, grade {grade}")
    if report:
        from testbed.commands.align_report import agreement, write_align_report

        summary["methods"] = {e.name: e.summary() for e in estimates}
        summary["agreement"] = agreement(estimates)
        summary["report"] = [str(p) for p in write_align_report(estimates, summary, out)]
    write_manifest(out, command="align", inputs={
        "imu": str(imu_path), "lat_deg": lat_deg, "lon_deg": lon_deg, "h_m": h_m,
        "method": method, "grade": grade, "gravity": gravity, "filter_period_s": filter_period_s,
        "base_motion_mps": base_motion_mps, "segment": segment, "report": report,
        "truth": None if truth_path is None else str(truth_path)})
    write_json(summary, out / "summary.json")
    return summary
