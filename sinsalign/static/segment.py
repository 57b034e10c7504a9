"""The longest stationary part of an IMU record (``align --segment auto``).

Public names
------------
Segment
    The segment found, with the thresholds that found it.
find_stationary
    Find it.
WINDOW_S, SWAY_RATE_RAD_S, SWAY_ACCEL_MPS2, MIN_SEGMENT_S
    The window and the allowances of the test.

Notes
-----
The record is cut into windows of ``WINDOW_S``. A window is stationary when its mean
angular rate and the deviation of its mean specific force from gravity are both within
what a body at rest shows with this IMU grade::

    |mean omega_ib|        <= Omega_ie + 3 sqrt(3) s_eps + 5 sqrt(3) arw / sqrt(w)
                              + SWAY_RATE_RAD_S
    | |mean f| - g |       <= 3 sqrt(3) s_nabla + 5 sqrt(3) vrw / sqrt(w)
                              + SWAY_ACCEL_MPS2

(``s_eps``, ``s_nabla`` the grade's bias sigmas under the static inputs, ``arw``, ``vrw``
its white noise, so ``arw / sqrt(w)`` is the sigma of a w-second mean rate; the sqrt(3)
turns a per-axis sigma into one of a 3-vector's norm). The allowances stand for what a
parked vehicle does that is not motion: people boarding, wind, an idling engine; the
static methods handle that much (the inertial-frame coarse method tolerates sway). A
vehicle that drives turns and accelerates far beyond them. The longest run of
stationary windows, less one window at each end (a manoeuvre starting or ending
inside a window may stay under the thresholds there), is the segment. A uniform
straight drive at constant speed would pass the test: an IMU alone cannot tell it
from rest.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from sinsalign import earth
from sinsalign.errors import InputError
from sinsalign.units import DEG

#: Window of the stationarity test [s].
WINDOW_S = 1.0
#: Mean-rate allowance for a parked vehicle's sway [rad/s] (0.02 deg/s, 72 arcsec/s).
SWAY_RATE_RAD_S = 0.02 * DEG
#: Specific-force allowance for a parked vehicle's sway [m/s^2].
SWAY_ACCEL_MPS2 = 0.02
#: Shortest segment worth aligning on [s].
MIN_SEGMENT_S = 30.0


@dataclass(frozen=True)
class Segment:
    """A stationary segment of a record.

    Attributes
    ----------
    t_start_s, t_end_s : float
        The segment keeps the increments whose intervals end in (t_start_s, t_end_s] [s].
    rate_threshold_rad_s, accel_threshold_mps2 : float
        The window test's thresholds.
    stationary_fraction : float
        Share of the record's windows that passed the test.
    """

    t_start_s: float
    t_end_s: float
    rate_threshold_rad_s: float
    accel_threshold_mps2: float
    stationary_fraction: float

    @property
    def duration_s(self):
        return self.t_end_s - self.t_start_s

    def to_dict(self):
        return {**asdict(self), "duration_s": self.duration_s}


def thresholds(grade, g):
    """The window test's (rate [rad/s], specific-force [m/s^2]) thresholds for a grade."""
    sigma_eps, sigma_nabla = grade.bias_sigmas(earth.OMEGA_IE, g)
    r3 = np.sqrt(3.0)
    rate = (earth.OMEGA_IE + 3 * r3 * sigma_eps + 5 * r3 * grade.arw_rad_rts / np.sqrt(WINDOW_S)
            + SWAY_RATE_RAD_S)
    accel = 3 * r3 * sigma_nabla + 5 * r3 * grade.vrw_mps_rts / np.sqrt(WINDOW_S) + SWAY_ACCEL_MPS2
    return float(rate), float(accel)


def _longest_run(ok):
    """(start, stop) of the longest run of True in ok (stop exclusive); (0, 0) if none."""
    edges = np.diff(np.concatenate([[0], ok.astype(int), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    if starts.size == 0:
        return 0, 0
    k = int(np.argmax(stops - starts))
    return int(starts[k]), int(stops[k])


def find_stationary(imu, grade, g):
    """The longest stationary segment of ``imu`` (see the module's Notes).

    Parameters
    ----------
    imu : ImuRecord
    grade : ImuGrade
        The IMU's class: its biases and noise set the thresholds.
    g : float
        Gravity at the site [m/s^2].

    Returns
    -------
    Segment

    Raises
    ------
    InputError
        No stationary segment of at least ``MIN_SEGMENT_S``.
    """
    dt = float(np.median(imu.dt))
    n_w = max(1, int(round(WINDOW_S / dt)))
    k = len(imu) // n_w
    if k < 3:
        raise InputError(f"record of {imu.t[-1] - imu.t0:.1f} s is too short to look for a "
                         f"stationary segment (windows of {WINDOW_S:g} s)")
    edges = np.concatenate([[imu.t0], imu.t[n_w - 1:k * n_w:n_w]])
    span = np.diff(edges)
    rate = np.linalg.norm(imu.dtheta[:k * n_w].reshape(k, n_w, 3).sum(axis=1), axis=1) / span
    force = np.linalg.norm(imu.dv[:k * n_w].reshape(k, n_w, 3).sum(axis=1), axis=1) / span
    rate_thr, accel_thr = thresholds(grade, g)
    ok = (rate <= rate_thr) & (np.abs(force - g) <= accel_thr)
    a, b = _longest_run(ok)
    # Leave out the run's end windows unless they are the record's own ends.
    a, b = a + (a > 0), b - (b < k)
    if b - a < 1 or edges[b] - edges[a] < MIN_SEGMENT_S:
        longest = max(0.0, float(edges[b] - edges[a])) if b > a else 0.0
        raise InputError(f"no stationary segment of at least {MIN_SEGMENT_S:g} s in the record "
                         f"(longest {longest:.1f} s; thresholds {rate_thr / DEG:.3g} deg/s, "
                         f"{accel_thr:.3g} m/s^2 for this grade)")
    return Segment(float(edges[a]), float(edges[b]), rate_thr, accel_thr, float(np.mean(ok)))
