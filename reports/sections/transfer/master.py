"""The master-error study: does the filter's σ of μ cover its error on long records?

For each model of the master INS's error (:class:`~testbed.campaigns.kinds.TransferParams`
``master_error``: ``own`` Gauss-Markov states of the run's own master statistics, ``white``
the former white-noise model) and each check time, the share of μ axis errors inside ±3σ and
the mean NEES ``e^T P_mu^-1 e`` over the seeds against its chi-square 95 % band (3 degrees
of freedom per seed): above the band the filter claims more than it knows, below it it
claims less.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.stats import chi2

from reports.document import Section, Table
from reports.sections.transfer.common import history, varying
from testbed.campaigns.storage import MU_AXES

__all__ = ["CHECK_TIMES_S", "coverage_at", "master_error_section"]

#: Times since the record's start at which coverage and NEES are checked [s].
CHECK_TIMES_S = (60.0, 300.0, 600.0)


def nees_band(n_runs):
    """Chi-square 95 % band of the mean NEES of ``n_runs`` 3-axis estimates."""
    dof = 3 * n_runs
    lo, hi = chi2.ppf([0.025, 0.975], dof) / n_runs
    return float(lo), float(hi)


def coverage_at(data, runs, t_s):
    """Per axis the share of errors inside ±3σ, the mean NEES and the runs used, at ``t_s``.

    Each run's history row nearest ``t_s`` (runs shorter than ``t_s`` are left out).

    Returns
    -------
    inside : ndarray, shape (3,)
    nees : float
    n : int
    """
    rows = []
    for run_id in runs["run_id"]:
        h = history(data, run_id)
        if h["t_s"].iloc[-1] < t_s - 1e-6:
            continue
        rows.append(h.iloc[int(np.argmin(np.abs(h["t_s"].to_numpy() - t_s)))])
    if not rows:
        return np.full(3, np.nan), np.nan, 0
    rows = pd.DataFrame(rows)
    err = rows[[f"mu_err_{a}_arcmin" for a in MU_AXES]].to_numpy()
    sig = rows[[f"sigma_mu_{a}_arcmin" for a in MU_AXES]].to_numpy()
    return np.mean(np.abs(err) <= 3.0 * sig, axis=0), float(rows["nees_mu"].mean()), len(rows)


def _verdict(nees, band):
    lo, hi = band
    if nees > hi:
        return "above the band: over-confident"
    if nees < lo:
        return "below the band: conservative"
    return "inside the band"


def master_error_section(data, ok):
    """Coverage and NEES per master-error model and check time; None unless the model varies
    or the histories lack the NEES."""
    factors = varying(ok)
    if "master_error" not in factors or not set(factors) <= {"master_grade", "master_error"}:
        return None
    if "nees_mu" not in history(data, ok["run_id"].iloc[0]):
        return None
    rows, paragraphs = [], []
    for (grade, model), g in ok.groupby(["master_grade", "master_error"], sort=False):
        for t_s in CHECK_TIMES_S:
            inside, nees, n = coverage_at(data, g, t_s)
            if n == 0:
                continue
            band = nees_band(n)
            rows.append({"master": grade, "master error model": model, "t [s]": f"{t_s:g}",
                         "seeds": n,
                         **{f"inside 3σ {a} [%]": f"{100 * v:.0f}"
                            for a, v in zip(MU_AXES, inside)},
                         "mean NEES": f"{nees:.3g}",
                         "χ² 95 % band": f"{band[0]:.2f} – {band[1]:.2f}",
                         "verdict": _verdict(nees, band)})
            last = (t_s, inside, nees, band, n)   # the latest time checked
        t_s, inside, nees, band, n = last
        paragraphs.append(
            f"{grade.capitalize()}-grade master, master-error model '{model}', {n} seeds, at "
            f"{t_s:g} s: "
            f"{', '.join(f'{100 * v:.0f} %' for v in inside)} of the μ errors (x, y, z) inside "
            f"±3σ; mean NEES {nees:.3g} against the χ² 95 % band {band[0]:.2f} – {band[1]:.2f} "
            f"({_verdict(nees, band)}).")
    return Section("The master INS's own errors on long records", paragraphs,
                   [Table("μ coverage and NEES per master-error model and time",
                          pd.DataFrame(rows),
                          "NEES with the filter's full 3 x 3 covariance of μ; the band is that "
                          "of the mean over the seeds.")])
