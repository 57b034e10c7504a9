"""PSINS's compact text ``.imu`` file (format: docs/formats.md).

Lines beginning with ``%`` are comments. The first three numeric lines are the header:

1. ``pitch0 roll0 yaw0 [deg]  VE0 VN0 VU0 [m/s]`` (PSINS says "maybe inaccurate");
2. ``lat0 lon0 [deg]  h0 [m]  t0 [s]  interval [ms]  g [m/s^2]``;
3. the scale factors: gyro x, y, z [arcsec per count], accelerometer x, y, z [ug*s per
   count, where ug is 1e-6 of the g of line 2].

Every further line is one sample: six integer counts (angle and velocity increments, body
x-right, y-forward, z-up) and, optionally, a seventh column, the stamp's jitter increment
[us]: the sample k (k = 1, 2, ...) ends at ``t0 + k interval + 1e-6 * sum of the column up to
k``. PSINS's Euler angles, ENU frame and RFU body are the project's (docs/conventions.md).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sinsalign.errors import InputError
from sinsalign.formats.record import Imported, build_imu
from sinsalign.units import ARCSEC

#: The axes PSINS mounts its IMU with (x right, y forward, z up).
AXES = "RFU"


def _numeric_lines(path):
    """(1-based line numbers, split fields) of the non-comment, non-blank lines."""
    try:
        text = Path(path).read_text(errors="strict")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"PSINS .imu file {path} is unreadable: {exc}") from None
    lines = text.splitlines()
    numbers, fields = [], []
    for i, line in enumerate(lines, start=1):
        s = line.strip()
        if s and not s.startswith("%"):
            numbers.append(i)
            fields.append(s.split())
    return lines[:1], np.asarray(numbers), fields


def _floats(fields, line, path, count):
    try:
        values = [float(x) for x in fields]
    except ValueError:
        raise InputError(f"{path} line {line}: a non-numeric value") from None
    if len(values) < count:
        raise InputError(f"{path} line {line}: {len(values)} values, {count} expected")
    return np.asarray(values[:count])


def read_psins_imu(path, options):
    """Read a PSINS ``.imu`` file into an :class:`Imported` (IMU only).

    Parameters
    ----------
    path : str or Path
    options : sinsalign.formats.record.ImportOptions

    Returns
    -------
    Imported
    """
    first, numbers, fields = _numeric_lines(path)
    if len(numbers) < 5:
        raise InputError(f"PSINS .imu file {path}: {len(numbers)} numeric lines; the three "
                         f"header lines and at least two samples are needed")
    att_v = _floats(fields[0], numbers[0], path, 6)
    site = _floats(fields[1], numbers[1], path, 6)
    scales = _floats(fields[2], numbers[2], path, 6)
    lat_deg, lon_deg, h_m, t0_s, interval_ms, g_mps2 = site
    if not (interval_ms > 0 and g_mps2 > 0 and np.all(scales > 0)):
        raise InputError(f"{path} lines {numbers[1]}-{numbers[2]}: the interval, g and the "
                         f"scale factors must be > 0")
    body, rows = fields[3:], numbers[3:]
    widths = np.fromiter((len(f) for f in body), dtype=int, count=len(body))
    ncol = widths[0]
    if ncol not in (6, 7) or np.any(widths != ncol):
        k = 0 if ncol not in (6, 7) else int(np.flatnonzero(widths != ncol)[0])
        raise InputError(f"{path} line {rows[k]}: {widths[k]} columns; every sample line needs "
                         f"{ncol if ncol in (6, 7) else '6 (or 7 with the jitter column)'}")
    try:
        counts = np.array([x for f in body for x in f], dtype=float).reshape(-1, ncol)
    except ValueError:
        bad = next(i for i, f in enumerate(body) if not all(_is_number(x) for x in f))
        raise InputError(f"{path} line {rows[bad]}: a non-numeric value") from None
    frac = np.flatnonzero(np.any(counts != np.round(counts), axis=1))
    if frac.size:
        raise InputError(f"{path} line {rows[frac[0]]}: a count that is not a whole number "
                         f"({frac.size} lines): not a PSINS count file")
    dt = interval_ms * 1e-3
    k = np.arange(1, len(counts) + 1)
    t = t0_s + k * dt
    if ncol == 7:
        t = t + np.cumsum(counts[:, 6]) * 1e-6
    q = np.concatenate([scales[:3] * ARCSEC, scales[3:] * 1e-6 * g_mps2])
    imu, actions = build_imu(t, counts[:, :3] * q[:3], counts[:, 3:6] * q[3:], rows,
                             f"{path} line", options, rates=False, default_axes=AXES,
                             nominal_dt_s=dt, grid_start_s=t0_s, quantum_file=q)
    pitch, roll, yaw = att_v[:3]
    info = {
        "format": "psins-imu",
        "psins_header_line": bool(first and "PSINS" in first[0]),
        "initial": {"pitch_deg": pitch, "roll_deg": roll, "yaw_deg": yaw,
                    "heading_deg": float((-yaw) % 360.0), "ve_mps": att_v[3],
                    "vn_mps": att_v[4], "vu_mps": att_v[5], "lat_deg": lat_deg,
                    "lon_deg": lon_deg, "h_m": h_m, "t0_s": t0_s,
                    "note": "from the file's header, which PSINS calls maybe inaccurate"},
        "site": {"lat_deg": lat_deg, "lon_deg": lon_deg, "h_m": h_m},
        "conversions": {
            "gyro": "count * scale [arcsec] * pi / 648000 -> dtheta [rad]",
            "accel": f"count * scale [ug*s] * 1e-6 * g -> dv [m/s], g = {g_mps2:g} m/s^2 "
                     f"(the header's)",
            "time": "t0 + k * interval" + (" + 1e-6 * cumulative jitter column [us]"
                                           if ncol == 7 else ""),
            "scales": scales.tolist(), "interval_ms": interval_ms, "g_mps2": g_mps2,
            "jitter_column": bool(ncol == 7)},
        "units": {"gyro": "counts of arcsec scale", "accel": "counts of ug*s scale",
                  "time": "s (header), ms (interval), us (jitter column)"},
        "hygiene": actions,
    }
    return Imported(imu, None, info)


def _is_number(text):
    try:
        float(text)
    except ValueError:
        return False
    return True
