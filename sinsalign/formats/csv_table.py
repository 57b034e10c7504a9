"""A generic CSV table of IMU samples with declared columns and units (docs/formats.md).

The user names the time column and its unit (s, ms, us), the three gyro and the three
accelerometer columns (in the file's x, y, z order) and their units: rates (deg/s, rad/s;
g, m/s^2) or increments (deg, rad; m/s). A rate at a row is taken as the mean over the
interval that ends at its stamp and is integrated over the nominal interval. "g" is
G0 = 9.80665 m/s^2. The file's axes default to the project's RFU; ``--axes`` maps others.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from sinsalign.errors import InputError
from sinsalign.formats.record import Imported, build_imu
from sinsalign.units import DEG, G0

#: Unit -> (factor to SI, is a rate).
GYRO_UNITS = {"deg/s": (DEG, True), "rad/s": (1.0, True), "deg": (DEG, False),
              "rad": (1.0, False)}
ACCEL_UNITS = {"g": (G0, True), "m/s^2": (1.0, True), "m/s": (1.0, False)}
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6}
AXES = "RFU"


def _unit(table, unit, option):
    if unit not in table:
        raise InputError(f"{option} {unit!r}: use one of {', '.join(table)}")
    return table[unit]


def _columns(text, option):
    names = [c.strip() for c in str(text).split(",")]
    if len(names) != 3 or not all(names):
        raise InputError(f"{option} {text!r}: name three columns X,Y,Z")
    return names


def _numeric(df, name, path):
    """A column as floats; an InputError naming the file line of the first bad value."""
    values = pd.to_numeric(df[name], errors="coerce").to_numpy(dtype=float)
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise InputError(f"{path} line {bad[0] + 2}: column {name} holds {df[name].iloc[bad[0]]!r}"
                         f", not a finite number ({bad.size} rows in all)")
    return values


def read_csv_record(path, options, time_col=None, time_unit=None, gyro_cols=None,
                    gyro_unit=None, accel_cols=None, accel_unit=None):
    """Read a CSV of IMU samples into an :class:`Imported` (IMU only).

    Parameters
    ----------
    path : str or Path
        A CSV file with a header line; data lines are file lines 2, 3, ...
    options : sinsalign.formats.record.ImportOptions
    time_col : str
        The time column (end of each sample's interval).
    time_unit : {"s", "ms", "us"}, optional
        Default s.
    gyro_cols, accel_cols : str
        Three column names ``X,Y,Z`` each.
    gyro_unit : {"deg/s", "rad/s", "deg", "rad"}
    accel_unit : {"g", "m/s^2", "m/s"}
    """
    for value, option in ((time_col, "--time-col"), (gyro_cols, "--gyro-cols"),
                          (gyro_unit, "--gyro-unit"), (accel_cols, "--accel-cols"),
                          (accel_unit, "--accel-unit")):
        if value is None:
            raise InputError(f"--format csv needs {option}")
    t_scale = _unit(TIME_UNITS, time_unit or "s", "--time-unit")
    g_scale, g_rate = _unit(GYRO_UNITS, gyro_unit, "--gyro-unit")
    a_scale, a_rate = _unit(ACCEL_UNITS, accel_unit, "--accel-unit")
    g_names, a_names = _columns(gyro_cols, "--gyro-cols"), _columns(accel_cols, "--accel-cols")
    try:
        df = pd.read_csv(path, skipinitialspace=True)
    except Exception as exc:  # pandas raises many types for a file that is not a table
        raise InputError(f"CSV file {path} is unreadable: {exc}") from None
    missing = [c for c in [time_col, *g_names, *a_names] if c not in df.columns]
    if missing:
        raise InputError(f"CSV file {path} lacks column(s) {', '.join(missing)} (it has "
                         f"{', '.join(map(str, df.columns))})")
    t = _numeric(df, time_col, path) * t_scale
    gyro = np.column_stack([_numeric(df, c, path) for c in g_names]) * g_scale
    accel = np.column_stack([_numeric(df, c, path) for c in a_names]) * a_scale
    rows = np.arange(2, len(df) + 2)
    imu, actions = build_imu(t, gyro, accel, rows, f"{path} line", options,
                             rates=(g_rate, a_rate), default_axes=AXES)
    info = {"format": "csv", "site": None,
            "columns": {"time": time_col, "gyro": g_names, "accel": a_names},
            "units": {"time": time_unit or "s", "gyro": gyro_unit, "accel": accel_unit},
            "conversions": {
                "time": f"* {t_scale:g} -> s",
                "gyro": f"* {g_scale:.12g} -> " + ("rad/s, times the nominal interval"
                                                   if g_rate else "rad"),
                "accel": f"* {a_scale:.12g} -> " + ("m/s^2, times the nominal interval"
                                                    if a_rate else "m/s")},
            "hygiene": actions}
    return Imported(imu, None, info)
