"""Real-record hygiene: stamps, saturation and quantisation of a recorded IMU.

Each reader hands its samples here with the 1-based row of the source file each came from,
so every refusal names the row (docs/formats.md, "Hygiene"):

- stamps that go back: refused (a clock reset or two files joined);
- a repeated stamp: the row dropped and counted when its values repeat the previous row's
  (a logger that wrote a sample twice), refused when they differ (two samples, one stamp);
- a gap (an interval longer than :data:`GAP_FACTOR` nominal intervals): refused; the increments
  of the lost samples are gone and would read as a velocity jump;
- jitter (stamps off the nominal grid ``t0 + k dt``) within ``jitter_tolerance`` intervals: the
  nominal grid is kept (the sensor's own clock paced the increments) and the jitter recorded;
  beyond the tolerance: refused;
- saturated samples (at or beyond :data:`SATURATION_FRACTION` of a declared range, or flagged
  by the logger): refused, the increments there are wrong;
- count quantisation: the quantum per axis recorded, with its white-noise equivalent; a
  quantised channel holding one value over the whole record is refused (its signal is below
  one count and lost).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sinsalign.errors import InputError

#: An interval longer than this many nominal intervals is a gap (at least one sample lost).
GAP_FACTOR = 1.5
#: Default tolerance of stamp jitter, in nominal intervals.
JITTER_TOLERANCE = 0.25
#: A sample at or beyond this fraction of the declared range counts as saturated.
SATURATION_FRACTION = 0.999


@dataclass
class Stamps:
    """The cleaned time base of a record.

    Attributes
    ----------
    keep : ndarray of int, shape (m,)
        Indices of the kept samples into the reader's arrays.
    t_s : ndarray, shape (m,)
        Nominal-grid stamps of the kept samples [s] (end of each interval).
    dt_s : float
        Nominal interval [s].
    actions : dict
        What was done (for the manifest): counts, jitter, the interval and where it came from.
    """

    keep: np.ndarray
    t_s: np.ndarray
    dt_s: float
    actions: dict = field(default_factory=dict)


def clean_stamps(t_s, values, rows, where, nominal_dt_s=None, grid_start_s=None,
                 jitter_tolerance=JITTER_TOLERANCE):
    """Check and regularise the stamps of a record (rules: module docstring).

    Parameters
    ----------
    t_s : array_like, shape (n,)
        Stamps as recorded [s].
    values : array_like, shape (n, k)
        The samples (to tell a duplicated row from two samples with one stamp).
    rows : array_like of int, shape (n,)
        1-based row of each sample in the source file.
    where : str
        How a row is named in messages, e.g. ``"rec.imu line"``.
    nominal_dt_s : float, optional
        The declared interval [s]; default: the least-squares slope of the stamps.
    grid_start_s : float, optional
        Start of the nominal grid (stamp of row 0 minus one interval) [s]; default: fitted.
    jitter_tolerance : float
        Largest accepted distance of a stamp from the nominal grid [nominal intervals].

    Returns
    -------
    Stamps
    """
    t = np.asarray(t_s, dtype=float)
    values = np.asarray(values, dtype=float).reshape(len(t), -1)
    rows = np.asarray(rows)
    if len(t) < 2:
        raise InputError(f"{where}s: {len(t)} samples; at least 2 are needed")
    if not jitter_tolerance > 0:
        raise InputError(f"--jitter-tolerance must be > 0, got {jitter_tolerance}")
    d = np.diff(t)
    back = np.flatnonzero(d < 0)
    if back.size:
        k = back[0] + 1
        raise InputError(f"{where} {rows[k]}: the stamp goes back ({t[k - 1]:.9g} s then "
                         f"{t[k]:.9g} s): a clock reset or joined files; import one part with "
                         f"--start-s/--end-s")
    same = np.flatnonzero(d == 0) + 1
    differ = same[np.any(values[same] != values[same - 1], axis=1)]
    if differ.size:
        k = differ[0]
        raise InputError(f"{where} {rows[k]}: repeats the stamp {t[k]:.9g} s of the row before "
                         f"with other values ({differ.size} such rows): the stamps are too "
                         f"coarse or two sensors are interleaved")
    keep = np.setdiff1d(np.arange(len(t)), same)
    t = t[keep]
    d = np.diff(t)
    dt = float(nominal_dt_s) if nominal_dt_s is not None else float(np.median(d))
    if not dt > 0:
        raise InputError(f"{where}s: the sampling interval {dt:.6g} s is not positive")
    gaps = np.flatnonzero(d > GAP_FACTOR * dt)
    if gaps.size:
        k = gaps[0] + 1
        raise InputError(f"{where} {rows[keep[k]]}: a gap of {d[k - 1]:.6g} s after "
                         f"{t[k - 1]:.9g} s (about {round(d[k - 1] / dt) - 1} samples lost, "
                         f"{gaps.size} gaps in all); import a part without it with "
                         f"--start-s/--end-s")
    k = np.arange(1, len(t) + 1, dtype=float)
    if nominal_dt_s is None:
        dt, start = np.polyfit(k, t, 1)
        source = "fitted to the stamps"
    else:
        start = float(np.median(t - dt * k)) if grid_start_s is None else float(grid_start_s)
        source = "declared"
    grid = start + dt * k
    jitter = t - grid
    worst = int(np.argmax(np.abs(jitter)))
    if abs(jitter[worst]) > jitter_tolerance * dt:
        raise InputError(f"{where} {rows[keep[worst]]}: the stamp is {jitter[worst]:.6g} s off "
                         f"the nominal grid (interval {dt:.6g} s, tolerance "
                         f"{jitter_tolerance:g} intervals): an irregular clock; raise "
                         f"--jitter-tolerance to keep the nominal grid anyway")
    actions = {"repeated_stamps_dropped": int(same.size),
               "repeated_stamp_rows": [int(r) for r in rows[same[:10]]],
               "interval_s": float(dt), "interval_source": source,
               "stamps": "nominal grid t0 + k * interval (the jitter below removed)",
               "jitter_rms_s": float(np.sqrt(np.mean(jitter**2))),
               "jitter_max_s": float(abs(jitter[worst])),
               "jitter_tolerance_intervals": float(jitter_tolerance)}
    return Stamps(keep, grid, float(dt), actions)


def check_saturation(rate, rows, where, what, range_value=None, flagged=None, unit_scale=1.0,
                     unit=""):
    """Refuse saturated samples.

    Parameters
    ----------
    rate : ndarray, shape (n, 3)
        The samples as rates (increment / interval) in SI units.
    rows : ndarray of int, shape (n,)
        1-based source rows.
    where, what : str
        Row naming (as :func:`clean_stamps`) and the sensor ("gyro", "accelerometer").
    range_value : float, optional
        Declared full-scale range in ``unit`` (``unit_scale`` converts it to SI).
    flagged : ndarray of bool, shape (n,), optional
        The logger's own clipping flags.

    Returns
    -------
    dict
        The check made (for the manifest).
    """
    bad = np.zeros(len(rate), dtype=bool)
    if range_value is not None:
        if not range_value > 0:
            raise InputError(f"the {what} range must be > 0, got {range_value}")
        bad |= np.any(np.abs(rate) >= SATURATION_FRACTION * range_value * unit_scale, axis=1)
    if flagged is not None:
        bad |= np.asarray(flagged, dtype=bool)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        peak = float(np.max(np.abs(rate[k])) / unit_scale)
        limit = f"the declared range {range_value:g} {unit}" if range_value is not None \
            else "the logger's clipping flag"
        raise InputError(f"{where} {rows[k]}: {what} saturated (|{peak:.6g}| {unit} against "
                         f"{limit}; {int(bad.sum())} samples in all): the increments there are "
                         f"wrong; import a part without them with --start-s/--end-s")
    return {"range": range_value, "unit": unit, "clipping_flags": flagged is not None,
            "saturated_samples": 0}


def quantisation(increments, rows, where, what, quantum=None, dt_s=None):
    """The quantum of each axis, recorded; a quantised axis stuck at one value is refused.

    Parameters
    ----------
    increments : ndarray, shape (n, 3)
        Increments [rad or m/s].
    quantum : array_like, shape (3,), optional
        The declared quantum (a scale factor per count); default: detected, i.e. the smallest
        step between distinct values when every value is a whole multiple of it (to 1e-6 of
        the step), otherwise none (an unquantised float record).
    dt_s : float
        Nominal interval [s], for the white-noise equivalent ``q / sqrt(12 dt)``.

    Returns
    -------
    dict
        Per axis: ``quantum`` (per sample, SI; null when not quantised), ``noise_rts`` (its
        white-noise equivalent [SI/sqrt(s)]) and ``std_over_quantum`` (the record's sample
        standard deviation in quanta: below about 1 the record's noise is mostly quantisation).
    """
    x = np.asarray(increments, dtype=float)
    q = np.full(3, np.nan) if quantum is None else np.broadcast_to(
        np.asarray(quantum, dtype=float), (3,)).copy()
    if quantum is None:
        for i in range(3):
            levels = np.unique(x[:, i])
            if len(levels) < 2:
                continue
            step = float(np.min(np.diff(levels)))
            counts = x[:, i] / step
            if step > 0 and np.all(np.abs(counts - np.round(counts)) < 1e-6):
                q[i] = step
    for i in range(3):
        if np.isfinite(q[i]) and np.all(x[:, i] == x[0, i]) and len(x) > 10:
            raise InputError(f"{where} {rows[0]}: {what} axis {'xyz'[i]} holds "
                             f"{x[0, i] / q[i]:.6g} counts at every row: its signal is below "
                             f"one count (quantum {q[i]:.6g}) and lost")
    std = x.std(axis=0)
    return {"quantum": [None if not np.isfinite(v) else float(v) for v in q],
            "noise_rts": [None if not np.isfinite(v) else float(v / np.sqrt(12.0 * dt_s))
                          for v in q],
            "std_over_quantum": [None if not np.isfinite(v) else float(s / v)
                                 for s, v in zip(std, q)]}
