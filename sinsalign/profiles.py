"""Kinematic truth profiles for static-base studies: fixed or swaying attitude.

Public names
------------
static_base, swaying_base
    A base fixed to the Earth, still or swaying (optionally with a heading change).

Notes
-----
A profile is a :class:`~sinsalign.strapdown.NavSolution` sampled at the IMU
rate; :func:`~sinsalign.strapdown.increments_from_trajectory` turns it into
error-free increments.
"""

from __future__ import annotations

import numpy as np

from sinsalign.rotations import euler_to_dcm
from sinsalign.strapdown import NavSolution


def _check(duration_s, rate_hz, lat):
    if not np.isfinite(duration_s) or duration_s <= 0:
        raise ValueError(f"duration_s must be positive, got {duration_s}")
    if not np.isfinite(rate_hz) or rate_hz <= 0:
        raise ValueError(f"rate_hz must be positive, got {rate_hz}")
    if not abs(lat) < np.pi / 2:
        raise ValueError(f"latitude must be inside (-90, 90) deg, got {np.degrees(lat)}")


def swaying_base(lat, lon, h, attitude, duration_s, rate_hz=100.0,
                 sway_amplitude=(0.0, 0.0, 0.0), sway_period_s=(7.0, 5.0, 11.0),
                 sway_phase=(0.0, 0.0, 0.0), t0=0.0, heading_change=None):
    """A base fixed on the Earth whose attitude sways sinusoidally.

    Parameters
    ----------
    lat, lon, h : float
        Position [rad, rad, m].
    attitude : array_like, shape (3,)
        Mean pitch, roll, yaw [rad].
    duration_s, rate_hz : float
        Length [s] and sampling rate [Hz]; the profile has
        ``round(duration_s * rate_hz) + 1`` samples starting at ``t0``.
    sway_amplitude : array_like, shape (3,)
        Sway amplitude of pitch, roll, yaw [rad].
    sway_period_s : array_like, shape (3,)
        Sway periods [s].
    sway_phase : array_like, shape (3,)
        Sway phases [rad].
    heading_change : tuple (t_start_s, t_end_s, dyaw_rad), optional
        A smooth (cosine-shaped) yaw change of ``dyaw_rad`` between the two
        times, e.g. the turn of a two-position alignment.

    Returns
    -------
    NavSolution
    """
    _check(duration_s, rate_hz, lat)
    n = int(round(duration_s * rate_hz)) + 1
    t = t0 + np.arange(n) / rate_hz
    amp = np.asarray(sway_amplitude, dtype=float)
    w = 2.0 * np.pi / np.asarray(sway_period_s, dtype=float)
    angles = (np.asarray(attitude, dtype=float)
              + amp * np.sin(np.outer(t - t0, w) + np.asarray(sway_phase, dtype=float)))
    if heading_change is not None:
        t1, t2, dyaw = heading_change
        s = np.clip((t - t0 - t1) / (t2 - t1), 0.0, 1.0)
        angles[:, 2] += dyaw * 0.5 * (1.0 - np.cos(np.pi * s))
    C_bn = euler_to_dcm(angles[:, 0], angles[:, 1], angles[:, 2])
    ones = np.ones(n)
    return NavSolution(t, lat * ones, lon * ones, h * ones, np.zeros((n, 3)), C_bn)


def static_base(lat, lon, h, attitude, duration_s, rate_hz=100.0, t0=0.0):
    """A base fixed on the Earth with constant attitude (see :func:`swaying_base`)."""
    return swaying_base(lat, lon, h, attitude, duration_s, rate_hz, t0=t0)
