"""Observability of static-base and two-position alignment (course notes 7.2 (6)).

The analyses build ``F``, ``Q``, ``H``, ``R`` and ``P0`` of the real static
filter (:func:`sinsalign.errormodel.static_F` and an
:class:`~sinsalign.static.priors.AlignmentPriors`, discretised at the filter's
period as :func:`~sinsalign.static.kf.fine_align` does), so the degrees they
report describe the filter whose results are printed beside them.

Public names
------------
static_base_analysis, two_position_analysis
    Rank, SVD and covariance degrees of observability of one case.
AlignmentObservability
    Their result.

Notes
-----
The machinery (TOM, scaled SVD, covariance run) is :mod:`sinsalign.observability`;
the scale of each state is its prior 1-sigma. On a static base the velocity
measurement leaves three directions unobservable: a constant ``phi`` balanced by
the n-frame biases ``nabla^n = [g phi_N, -g phi_E, 0]``, ``eps^n = -omega_ie^n x phi``.
A heading change between two positions makes them observable.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from sinsalign import kalman
from sinsalign.errormodel import STATIC_STATE_NAMES, static_F
from sinsalign.observability import (RANK_RTOL, Segment, SvdObservability, covariance_run,
                                     svd_observability, total_observability_matrix)
from sinsalign.profiles import swaying_base
from sinsalign.rotations import euler_to_dcm
from sinsalign.static.priors import FILTER_PERIOD_S, MEASUREMENT_H, AlignmentPriors


@dataclass(frozen=True)
class AlignmentObservability:
    """Result of :func:`static_base_analysis` / :func:`two_position_analysis`.

    Attributes
    ----------
    case : str
    svd : SvdObservability
    table : pandas.DataFrame
        Index: state names. Columns ``sv_degree`` (normalised singular value),
        ``observable`` (sv_degree > rtol), ``sigma0`` and ``sigma_end`` (SI),
        ``eta_cov`` (sigma0 / sigma_end).
    directions : list of str
        The unobservable directions (:meth:`SvdObservability.directions`).
    sigma : ndarray, shape (k + 1, 12)
        The covariance run's sigma history (SI), one row per filter period.
    """

    case: str
    svd: SvdObservability
    table: pd.DataFrame
    directions: list
    sigma: np.ndarray

    def to_text(self):
        """A printable report: rank, per-state table and unobservable directions."""
        n = len(self.table)
        lines = [f"{self.case}: rank {self.svd.rank}/{n} (velocity measurement)",
                 self.table.to_string(float_format=lambda v: f"{v:.3e}")]
        if self.directions:
            lines.append("unobservable directions (SI units):")
            lines += [f"  {d}" for d in self.directions]
        return "\n".join(lines)


def _analyse(case, lat, positions, C_bn_steps, priors, filter_period_s, rtol):
    """PWCS rank on ``positions`` [(C_bn, duration_s)]; covariance run of the filter with
    the attitude ``C_bn_steps`` (k, 3, 3) at the start of each filter step."""
    scale = priors.sigma0()
    segments = [Segment(static_F(lat, C), MEASUREMENT_H, T) for C, T in positions]
    svd = svd_observability(total_observability_matrix(segments), scale, rtol)
    Phi, Qd = kalman.discretize(static_F(lat, C_bn_steps), priors.GQG(), filter_period_s)
    sigma, _ = covariance_run(Phi, Qd, MEASUREMENT_H, priors.R(), priors.P0())
    table = pd.DataFrame({
        "sv_degree": svd.degree,
        "observable": svd.degree > rtol,
        "sigma0": sigma[0],
        "sigma_end": sigma[-1],
        "eta_cov": sigma[0] / sigma[-1],
    }, index=pd.Index(STATIC_STATE_NAMES, name="state"))
    return AlignmentObservability(case, svd, table, svd.directions(STATIC_STATE_NAMES, scale), sigma)


def _check_inputs(attitude, priors, filter_period_s):
    attitude = np.asarray(attitude, dtype=float)
    if attitude.shape != (3,) or not np.all(np.isfinite(attitude)):
        raise ValueError(f"attitude must be finite (pitch, roll, yaw), got {attitude}")
    if not isinstance(priors, AlignmentPriors):
        raise ValueError("priors must be an AlignmentPriors")
    if not (np.isfinite(filter_period_s) and filter_period_s > 0):
        raise ValueError(f"filter_period_s must be positive, got {filter_period_s}")
    return attitude


def static_base_analysis(lat, attitude, priors, duration_s=600.0,
                         filter_period_s=FILTER_PERIOD_S, rtol=RANK_RTOL):
    """Observability of the 12-state static-base alignment with velocity measurement.

    Parameters
    ----------
    lat : float
        Latitude [rad], inside (-90, 90) deg.
    attitude : array_like, shape (3,)
        Pitch, roll, yaw [rad].
    priors : AlignmentPriors
        The filter's sensor model (e.g. ``AlignmentPriors.from_grade(grade)``).
    duration_s : float
        Length of the covariance run [s].
    filter_period_s : float
        The filter's period [s]: one covariance step.
    rtol : float
        Relative rank tolerance.

    Returns
    -------
    AlignmentObservability

    Raises
    ------
    ValueError
        A latitude outside (-90, 90) deg, a bad attitude, priors or period.
    """
    attitude = _check_inputs(attitude, priors, filter_period_s)
    profile = swaying_base(lat, 0.0, 0.0, attitude, duration_s, 1.0 / filter_period_s)
    C = profile.C_bn[0]
    return _analyse("static base", lat, [(C, duration_s)], profile.C_bn[:-1], priors,
                    filter_period_s, rtol)


def two_position_analysis(lat, attitude, priors, heading_change=np.pi, position_s=300.0,
                          turn_s=20.0, filter_period_s=FILTER_PERIOD_S, rtol=RANK_RTOL):
    """Observability of two-position alignment: a yaw turn between two static positions.

    The PWCS has two segments (the turn counted as instantaneous at its
    middle); the covariance run follows the smooth turn of
    :func:`~sinsalign.profiles.swaying_base` step by step.

    Parameters
    ----------
    lat : float
        Latitude [rad].
    attitude : array_like, shape (3,)
        Pitch, roll, yaw [rad] of the first position.
    priors : AlignmentPriors
        The filter's sensor model.
    heading_change : float
        Yaw change [rad] (positive counter-clockwise), e.g. pi/2 or pi.
    position_s, turn_s : float
        Time spent in each position and in the turn [s].
    filter_period_s : float
        The filter's period [s].
    rtol : float
        Relative rank tolerance.

    Returns
    -------
    AlignmentObservability

    Raises
    ------
    ValueError
        As :func:`static_base_analysis`, or a non-finite heading change or
        non-positive times.
    """
    pitch, roll, yaw = _check_inputs(attitude, priors, filter_period_s)
    if not np.isfinite(heading_change):
        raise ValueError(f"heading_change must be finite, got {heading_change}")
    if not (np.isfinite(position_s) and position_s > 0 and np.isfinite(turn_s) and turn_s > 0):
        raise ValueError("position_s and turn_s must be positive")
    profile = swaying_base(lat, 0.0, 0.0, (pitch, roll, yaw), 2 * position_s + turn_s,
                           1.0 / filter_period_s,
                           heading_change=(position_s, position_s + turn_s, heading_change))
    positions = [(euler_to_dcm(pitch, roll, yaw), position_s + turn_s / 2),
                 (euler_to_dcm(pitch, roll, yaw + heading_change), position_s + turn_s / 2)]
    case = f"two-position ({np.degrees(heading_change):.0f} deg)"
    return _analyse(case, lat, positions, profile.C_bn[:-1], priors, filter_period_s, rtol)
