"""Reading and writing the data tables (IMU increments, trajectories) as CSV or Parquet.

The file formats and columns: docs/conventions.md.

Every problem with a file is reported as an :class:`InputError` whose message
is one line naming the file and the problem, so a command line can print it
as it is.
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from sinsalign.errors import InputError
from sinsalign.strapdown import NAV_COLUMNS, NavSolution

IMU_COLUMNS = ("t_s", "dtheta_x_rad", "dtheta_y_rad", "dtheta_z_rad",
               "dv_x_mps", "dv_y_mps", "dv_z_mps")
SUFFIXES = (".csv", ".parquet")


@dataclass
class ImuRecord:
    """IMU increments over (t[k-1], t[k]], b-frame.

    Attributes
    ----------
    t : ndarray, shape (n,)
        End time of each interval [s].
    dtheta : ndarray, shape (n, 3)
        Angle increments [rad].
    dv : ndarray, shape (n, 3)
        Velocity increments [m/s].
    """

    t: np.ndarray
    dtheta: np.ndarray
    dv: np.ndarray

    def __post_init__(self):
        # The one check of an IMU record: every aligner and reader relies on it.
        self.t = np.asarray(self.t, dtype=float)
        self.dtheta = np.asarray(self.dtheta, dtype=float)
        self.dv = np.asarray(self.dv, dtype=float)
        if self.t.ndim != 1 or len(self.t) < 2:
            raise InputError(f"IMU record: t needs shape (n,) with n >= 2, got {self.t.shape}")
        for name in ("dtheta", "dv"):
            shape = getattr(self, name).shape
            if shape != (len(self.t), 3):
                raise InputError(f"IMU record: {name} needs shape ({len(self.t)}, 3), got {shape}")
        for name in ("t", "dtheta", "dv"):
            bad = np.flatnonzero(~np.isfinite(getattr(self, name)).reshape(len(self.t), -1)
                                 .all(axis=1))
            if bad.size:
                raise InputError(f"IMU record: {name} has NaN or infinite values "
                                 f"({bad.size} rows, first at row {bad[0]})")
        check_increasing(self.t, "IMU record: t_s")

    def __len__(self):
        return len(self.t)

    @property
    def dt(self):
        """Interval lengths [s]; the first one is taken equal to the second."""
        d = np.diff(self.t)
        return np.concatenate([d[:1], d])

    @property
    def t0(self):
        """Start time of the first interval [s]."""
        return self.t[0] - self.dt[0]

    def to_frame(self):
        data = {"t_s": self.t}
        for i, axis in enumerate("xyz"):
            data[f"dtheta_{axis}_rad"] = self.dtheta[:, i]
        for i, axis in enumerate("xyz"):
            data[f"dv_{axis}_mps"] = self.dv[:, i]
        return pd.DataFrame(data)

    def slice_time(self, t_start, t_end):
        """The increments whose intervals end in (t_start, t_end]."""
        k = (self.t > t_start) & (self.t <= t_end)
        return ImuRecord(self.t[k], self.dtheta[k], self.dv[k])


def check_increasing(t, what):
    """Raise an InputError naming the first row where ``t`` (n,) does not increase."""
    step = np.flatnonzero(np.diff(t) <= 0)
    if step.size:
        k = step[0] + 1
        raise InputError(f"{what} does not increase at row {k} "
                         f"({float(t[k - 1]):.9g} then {float(t[k]):.9g})")


def read_table(path, what="table"):
    """A CSV or Parquet file as a DataFrame, or an InputError saying why not."""
    path = Path(path)
    if path.suffix.lower() not in SUFFIXES:
        raise InputError(f"{what} file {path}: unsupported type '{path.suffix}' (use .csv or .parquet)")
    if not path.is_file():
        raise InputError(f"{what} file {path} does not exist")
    try:
        if path.suffix.lower() == ".csv":
            df = pd.read_csv(path)
        else:
            df = pd.read_parquet(path)
    except Exception as exc:  # pandas/pyarrow raise many types for a corrupt file
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise InputError(f"{what} file {path} is unreadable: {reason}") from None
    if len(df) == 0:
        raise InputError(f"{what} file {path} has no rows")
    return df


def _numeric(df, columns, path, what):
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise InputError(f"{what} file {path} lacks column(s) {', '.join(missing)}")
    out = {}
    for c in columns:
        try:
            values = pd.to_numeric(df[c], errors="raise").to_numpy(dtype=float)
        except (ValueError, TypeError):
            raise InputError(f"{what} file {path}: column {c} is not numeric") from None
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise InputError(f"{what} file {path}: column {c} has NaN or infinite values "
                             f"({bad.size} rows, first at row {bad[0]})")
        out[c] = values
    check_increasing(out["t_s"], f"{what} file {path}: t_s")
    return out


def read_imu(path, min_rows=2):
    """An IMU file (file formats: docs/conventions.md) as an :class:`ImuRecord` (validated)."""
    df = read_table(path, "IMU")
    a = _numeric(df, IMU_COLUMNS, path, "IMU")
    if len(df) < min_rows:
        raise InputError(f"IMU file {path} has {len(df)} rows; at least {min_rows} are needed")
    dtheta = np.column_stack([a[f"dtheta_{x}_rad"] for x in "xyz"])
    dv = np.column_stack([a[f"dv_{x}_mps"] for x in "xyz"])
    return ImuRecord(a["t_s"], dtheta, dv)


def read_nav(path):
    """A trajectory / navigation-solution file as a :class:`NavSolution` (validated)."""
    df = read_table(path, "trajectory")
    a = _numeric(df, NAV_COLUMNS, path, "trajectory")
    if np.any(np.abs(a["lat_deg"]) > 90.0):
        raise InputError(f"trajectory file {path}: lat_deg outside [-90, 90]")
    return NavSolution.from_frame(pd.DataFrame(a))


def write_table(df, path):
    """Write a DataFrame as CSV or Parquet (by extension), atomically."""
    path = Path(path)
    if path.suffix.lower() not in SUFFIXES:
        raise InputError(f"output file {path}: unsupported type '{path.suffix}' (use .csv or .parquet)")
    with atomic_path(path) as tmp:
        if path.suffix.lower() == ".csv":
            df.to_csv(tmp, index=False, float_format="%.17g")
        else:
            df.to_parquet(tmp, index=False)


@contextlib.contextmanager
def atomic_path(path):
    """A temporary path beside ``path`` that replaces it when the block ends without error.

    Readers never see a half-written file: the file appears whole or not at all; on an
    exception the temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        yield tmp
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def write_json(data, path, indent=2, default=str):
    """Write ``data`` as JSON (one trailing newline), atomically; returns ``path``."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=indent, default=default) + "\n")
    return Path(path)
