"""What every reader shares: the options, the axis map and the assembly of a cleaned IMU record.

A reader turns its file into samples in SI units on the file's own axes, each with its
1-based source row; :func:`build_imu` cuts the requested window, applies the hygiene rules
(:mod:`sinsalign.formats.hygiene`), integrates rates over the nominal interval, maps the
axes onto the project's body axes (RFU, docs/conventions.md) and returns the
:class:`sinsalign.io.ImuRecord` with a record of what it did.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sinsalign.errors import InputError
from sinsalign.formats import hygiene
from sinsalign.io import ImuRecord
from sinsalign.strapdown import NavSolution
from sinsalign.units import DEG, G0

#: Unit vector of each axis letter in the project's body axes (x right, y forward, z up).
_LETTERS = {"R": (1, 0, 0), "L": (-1, 0, 0), "F": (0, 1, 0), "B": (0, -1, 0),
            "U": (0, 0, 1), "D": (0, 0, -1)}


@dataclass
class ImportOptions:
    """Options every reader takes (the ``import`` command's common options).

    Attributes
    ----------
    axes : str, optional
        Where the file's x, y, z axes point, e.g. ``"FRD"`` (x forward, y right, z down);
        default: the format's convention.
    start_s, end_s : float, optional
        Keep the samples stamped within [start_s, end_s] (the file's clock) [s].
    jitter_tolerance : float
        Accepted stamp jitter [nominal intervals].
    gyro_range_dps, accel_range_g : float, optional
        The sensors' full-scale ranges [deg/s], [g]: samples at the limit are refused.
    """

    axes: str | None = None
    start_s: float | None = None
    end_s: float | None = None
    jitter_tolerance: float = hygiene.JITTER_TOLERANCE
    gyro_range_dps: float | None = None
    accel_range_g: float | None = None


@dataclass
class Imported:
    """A converted record: the IMU increments, an optional navigation solution, and ``info``
    (format, conversions, units, axis map, hygiene actions) for the manifest."""

    imu: ImuRecord
    nav: NavSolution | None = None
    info: dict = field(default_factory=dict)


def axis_matrix(axes):
    """The matrix M (3, 3) with ``v_body = M v_file`` for an axis string such as ``"FRD"``.

    Each letter says where the file's x, y, z axis points: F/B forward/back, R/L right/left,
    U/D up/down. A left-handed set means a sign error somewhere and is refused.
    """
    text = str(axes).strip().upper()
    if len(text) != 3 or any(c not in _LETTERS for c in text):
        raise InputError(f"--axes {axes!r}: give three letters of F/B, R/L, U/D for the file's "
                         f"x, y, z axes, e.g. FRD or RFU")
    M = np.array([_LETTERS[c] for c in text], dtype=float).T
    if abs(np.linalg.det(M) - 1.0) > 1e-9:
        raise InputError(f"--axes {axes!r} is not a right-handed set of three different axes")
    return M


def window(t_s, options, where):
    """Indices of the samples within the options' [start_s, end_s]."""
    t = np.asarray(t_s, dtype=float)
    keep = np.ones(len(t), dtype=bool)
    if options.start_s is not None:
        keep &= t >= options.start_s
    if options.end_s is not None:
        keep &= t <= options.end_s
    idx = np.flatnonzero(keep)
    if len(idx) < 2:
        raise InputError(f"{where}s: {len(idx)} samples within --start-s/--end-s "
                         f"({t[0]:.9g} ... {t[-1]:.9g} s recorded)")
    return idx


def build_imu(t_s, gyro, accel, rows, where, options, *, rates, default_axes,
              nominal_dt_s=None, grid_start_s=None, quantum_file=None, clipped=None):
    """Clean, integrate and map a recorded IMU onto the project's IMU record.

    Parameters
    ----------
    t_s : ndarray, shape (n,)
        Stamps as recorded (end of each interval) [s].
    gyro, accel : ndarray, shape (n, 3)
        File axes, SI: rates [rad/s], [m/s^2] when ``rates``, else increments [rad], [m/s].
    rows : ndarray of int, shape (n,)
        1-based source row of each sample.
    where : str
        How a row is named in messages (``"FILE line"``).
    options : ImportOptions
    rates : bool or (bool, bool)
        Whether the samples (gyro, accelerometer) are rates (integrated over the nominal
        interval) or increments.
    default_axes : str
        The format's axis convention (when ``options.axes`` is not given).
    nominal_dt_s, grid_start_s : float, optional
        Declared interval and grid start (see :func:`hygiene.clean_stamps`).
    quantum_file : ndarray, shape (6,), optional
        Declared quantum per increment (gyro x, y, z [rad], accel x, y, z [m/s]), file axes.
    clipped : ndarray of bool, shape (n,), optional
        The logger's clipping (saturation) flag of each sample.

    Returns
    -------
    (ImuRecord, dict)
        The record and the hygiene and conversion actions.
    """
    rows = np.asarray(rows)
    M = axis_matrix(options.axes or default_axes)
    # Before the window: a NaN stamp would fall out of any window unseen.
    for name, a in (("stamp", t_s), ("gyro", gyro), ("accelerometer", accel)):
        bad = np.flatnonzero(~np.isfinite(a).reshape(len(rows), -1).all(axis=1))
        if bad.size:
            raise InputError(f"{where} {rows[bad[0]]}: a non-numeric or non-finite {name} "
                             f"value ({bad.size} rows in all)")
    idx = window(t_s, options, where)
    t, gyro, accel, rows = (np.asarray(a)[idx] for a in (t_s, gyro, accel, rows))
    if clipped is not None:
        clipped = np.asarray(clipped, dtype=bool)[idx]
    stamps = hygiene.clean_stamps(t, np.column_stack([gyro, accel]), rows, where,
                                  nominal_dt_s=nominal_dt_s, grid_start_s=grid_start_s,
                                  jitter_tolerance=options.jitter_tolerance)
    k = stamps.keep
    gyro, accel, rows = gyro[k], accel[k], rows[k]
    dt = stamps.dt_s
    gyro_rates, accel_rates = (rates, rates) if np.ndim(rates) == 0 else rates
    dtheta = (gyro * (dt if gyro_rates else 1.0)) @ M.T
    dv = (accel * (dt if accel_rates else 1.0)) @ M.T
    actions = {"stamps": stamps.actions}
    if clipped is not None:
        actions["clipping"] = hygiene.check_saturation(
            dtheta / dt, rows, where, "IMU", flagged=clipped[k], unit_scale=DEG, unit="deg/s")
    actions["gyro_saturation"] = hygiene.check_saturation(
        dtheta / dt, rows, where, "gyro", options.gyro_range_dps, unit_scale=DEG, unit="deg/s")
    actions["accel_saturation"] = hygiene.check_saturation(
        dv / dt, rows, where, "accelerometer", options.accel_range_g, unit_scale=G0, unit="g")
    q_gyro = q_accel = None
    if quantum_file is not None:
        q = np.asarray(quantum_file, dtype=float)
        q_gyro, q_accel = np.abs(M) @ q[:3], np.abs(M) @ q[3:]
    actions["gyro_quantisation"] = hygiene.quantisation(dtheta, rows, where, "gyro",
                                                        q_gyro, dt)
    actions["accel_quantisation"] = hygiene.quantisation(dv, rows, where, "accelerometer",
                                                         q_accel, dt)
    actions["axes"] = {"file": (options.axes or default_axes).upper(),
                       "body_from_file": M.astype(int).tolist()}
    actions["samples"] = {"read": int(len(np.asarray(t_s))), "in_window": int(len(idx)),
                          "kept": int(len(k))}
    return ImuRecord(stamps.t_s, dtheta, dv), actions
