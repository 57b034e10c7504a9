"""Consistency of a transfer alignment: does the slave follow the master as the filter assumes?

A filter fed data that its model cannot explain (angle increments in degrees under the
``_rad`` columns, swapped axes, a lever arm of the wrong sign, a time offset) still
returns a mu and a small sigma: a confident wrong answer. Two checks guard every run:

* the innovation test (:func:`innovation_test`): the normalised innovation squared summed
  over a sliding window is chi-square with ``rows x steps`` degrees of freedom for an
  honest filter. A window mean far above that band, sustained -- over most of the record
  or after convergence (the second half) -- means the data do not follow the model. Only
  "too large" is an alarm: a conservative filter (master errors modelled larger than
  they are) has a small NIS and is still right.
* the data checks (:func:`sinsalign.transfer.data_checks.diagnose`, on the IMU records):
  they name the likely cause of a failed innovation test, and are an alarm on their own
  for what no honest data show -- units, a time offset, swapped axes, and a lever arm the
  slave's specific force does not fit when the scheme uses the lever arm. A conservative
  filter can hide those from its innovations (position matching with a 1 m master
  position sigma takes a 10 m lever-arm error at a NIS ratio of 1), and a scheme blind to
  them (specific-force matching ignores the slave gyros) keeps nonsense in its attitude.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

from sinsalign.transfer.data_checks import diagnose
from sinsalign.transfer.schemes import SIZE, parse_scheme

#: Length of the innovation test's sliding window [s] (at least 3 filter steps).
NIS_WINDOW_S = 5.0
#: Per-window false-alarm probability of the chi-square bound of an honest filter.
NIS_ALPHA = 1e-3
#: Factor on that bound: a filter whose innovations spread up to ~3x the modelled sigma
#: (a noise model off, flexure ignored: window NIS 2-10) is mis-tuned, not fed wrong data;
#: data that do not follow the master are 1e2-1e10 off.
NIS_MODEL_MARGIN = 10.0
#: Components whose reference uses the lever arm.
LEVER_ARM_COMPONENTS = frozenset({"position", "velocity", "acceleration"})
#: Data-check causes that fail a run whatever its innovations.
ALARMS = frozenset({"units", "time-offset", "axes"})

UNKNOWN = "the slave does not follow the master (unknown cause)"


@dataclass(frozen=True)
class Consistency:
    """Outcome of :func:`check_consistency`.

    Attributes
    ----------
    consistent : bool
    reason : str or None
        One-line likely cause when inconsistent.
    cause : str or None
        Its kind (:class:`sinsalign.transfer.data_checks.Finding` causes, or ``"unknown"``).
    nis_window_s : float
        Sliding-window length used [s].
    nis_bound : float
        Bound on the window-mean NIS per degree of freedom.
    nis_window_median, nis_window_max : float
        Median and largest window-mean NIS per degree of freedom (1 for an honest filter).
    nis_converged : float
        Mean NIS per degree of freedom over the second half of the record.
    """

    consistent: bool
    reason: str | None
    cause: str | None
    nis_window_s: float
    nis_bound: float
    nis_window_median: float
    nis_window_max: float
    nis_converged: float

    def summary(self):
        """The summary keys: ``consistent``, ``consistency_reason`` (when inconsistent) and
        the NIS window statistics ``nis_window_s``, ``nis_window_ratio_median`` / ``_max``,
        ``nis_converged_ratio`` and ``nis_ratio_bound`` (per degree of freedom)."""
        out = {"consistent": self.consistent}
        if not self.consistent:
            out["consistency_reason"] = self.reason
        out.update(nis_window_s=round(self.nis_window_s, 9),
                   nis_window_ratio_median=_finite(self.nis_window_median),
                   nis_window_ratio_max=_finite(self.nis_window_max),
                   nis_converged_ratio=_finite(self.nis_converged),
                   nis_ratio_bound=self.nis_bound)
        return out


def _finite(v):
    return float(v) if np.isfinite(v) else None


def innovation_test(nis, rows, filter_period_s, window_s=NIS_WINDOW_S):
    """Sliding-window NIS against its chi-square bound.

    Parameters
    ----------
    nis : ndarray, shape (m,)
        NIS of every filter step.
    rows : int
        Measurement rows per step (the scheme's, :data:`sinsalign.transfer.schemes.SIZE`).
    filter_period_s : float
        [s]
    window_s : float
        Window length [s]; at least 3 steps, at most the record.

    Returns
    -------
    passed : bool
        False when the window-mean NIS per degree of freedom exceeds the bound over more
        than half of the windows, or over the second half of the record.
    stats : dict
        ``nis_window_s``, ``nis_bound``, ``nis_window_median``, ``nis_window_max``,
        ``nis_converged`` (per degree of freedom; a NaN or inf NIS, a diverged filter,
        makes its windows inf).
    """
    nis = np.asarray(nis, dtype=float)
    m = len(nis)
    w = int(min(m, max(3, round(window_s / filter_period_s))))
    finite = np.isfinite(nis)
    cum = np.concatenate([[0.0], np.cumsum(np.where(finite, nis, 0.0))])
    n_bad = np.concatenate([[0], np.cumsum(~finite)])
    dof = w * rows
    ratio = np.where(n_bad[w:] > n_bad[:-w], np.inf, (cum[w:] - cum[:-w]) / dof)
    bound = NIS_MODEL_MARGIN * chi2.ppf(1.0 - NIS_ALPHA, dof) / dof
    half = nis[m // 2:]
    converged = float(np.mean(half)) / rows if np.all(np.isfinite(half)) else np.inf
    median = float(np.median(ratio))
    stats = dict(nis_window_s=w * filter_period_s, nis_bound=float(bound),
                 nis_window_median=median, nis_window_max=float(np.max(ratio)),
                 nis_converged=converged)
    return bool(median <= bound and converged <= bound), stats


def check_consistency(nis, scheme, filter_period_s, slave_imu, master_imu, lever_arm_m):
    """The innovation test and the data checks of one transfer run.

    Parameters
    ----------
    nis : ndarray, shape (m,)
        NIS of every filter step.
    scheme : str
        The matching scheme (its components' rows per step, :data:`SIZE`).
    filter_period_s : float
        [s]
    slave_imu, master_imu : ImuRecord
        The increments the filter was given (common stamps).
    lever_arm_m : ndarray, shape (3,)
        Master to slave [m], master-body axes.

    Returns
    -------
    Consistency
        Inconsistent when the innovation test fails (reason: the data checks' finding, or
        :data:`UNKNOWN`), when the data checks find a cause in :data:`ALARMS`, or a
        lever-arm misfit with a scheme of :data:`LEVER_ARM_COMPONENTS`.
    """
    components = parse_scheme(scheme)
    passed, stats = innovation_test(nis, sum(SIZE[c] for c in components), filter_period_s)
    finding = diagnose(slave_imu, master_imu, lever_arm_m)
    alarm = finding is not None and (
        finding.cause in ALARMS
        or (finding.cause == "lever-arm" and LEVER_ARM_COMPONENTS.intersection(components)))
    if passed and not alarm:
        return Consistency(True, None, None, **stats)
    if finding is None:
        return Consistency(False, UNKNOWN, "unknown", **stats)
    return Consistency(False, finding.text, finding.cause, **stats)
