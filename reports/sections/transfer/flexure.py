"""The flexure study: μ error against the floor that dynamic flexure sets, per handling."""

from __future__ import annotations

import numpy as np
import pandas as pd

from reports.document import Section, Table
from reports.sections.transfer.common import run_info, value_text, varying, within3
from reports.tables import formatted, rms
from sinsalign.gauss_markov import BETA_PER_TAU
from testbed.campaigns.storage import MU_AXES

__all__ = ["flexure_floor", "flexure_sentences", "flexure_section"]


def flexure_floor(sigma_arcmin, tau_s, duration_s):
    """Error floor of μ under dynamic flexure [arcmin].

    The std of the flexure angle's mean over the record, ``σ sqrt(min(1, 4 / (β T)))`` with
    ``β = BETA_PER_TAU / τ`` (:mod:`sinsalign.gauss_markov`): over a record a few τ long only
    μ plus the mean flexure is observable.

    Parameters
    ----------
    sigma_arcmin : array_like, shape (3,)
        Std of the dynamic flexure angle per axis [arcmin].
    tau_s : array_like, shape (3,)
        Its correlation time per axis [s].
    duration_s : float
        Record length T [s].

    Returns
    -------
    ndarray, shape (3,)
        The floor per axis [arcmin].
    """
    beta = BETA_PER_TAU / np.asarray(tau_s, dtype=float)
    return np.asarray(sigma_arcmin, dtype=float) * np.sqrt(np.minimum(1.0, 4.0 / (beta *
                                                                                  duration_s)))


def flexure_sentences(ok):
    """Per flexure level and handling: RMS |μ error|, ±3σ coverage and NEES."""
    if "flexure" not in varying(ok):
        return []
    out = []
    for (level, handling), g in ok.groupby(["flexure", "flexure_handling"], sort=False):
        out.append(f"{level} flexure, {value_text('flexure_handling', handling)}: RMS |μ error| "
                   f"{rms(g['mu_err_norm_arcmin']):.3g} arcmin, {100 * within3(g):.3g} % of "
                   f"axis errors inside ± 3σ, mean NEES {g['nees_mu'].mean():.3g}.")
    return out


def flexure_section(data, ok):
    """Flexure: floor, error and sigma per configuration; None unless the flexure varies."""
    if "flexure" not in varying(ok):
        return None
    rows = []
    for name, g in ok.groupby("configuration", sort=False):
        f = run_info(data, g)["flexure"]
        floor = flexure_floor(f["sigma_arcmin"], f["tau_s"], g["duration_s"].iloc[0])
        row = {"configuration": name}
        for i, a in enumerate(MU_AXES):
            row[f"floor\nμ{a}"] = floor[i]
            row[f"RMS err\nμ{a}"] = rms(g[f"mu_err_{a}_arcmin"])
            row[f"mean σ\nμ{a}"] = g[f"sigma_mu_{a}_arcmin"].mean()
        row["|err| ≤ 3σ\n[%]"] = 100 * within3(g)
        rows.append(row)
    table = Table("Flexure floor, error and filter sigma [arcmin]", formatted(pd.DataFrame(rows)),
                  "Floor: std of the dynamic flexure angle's mean over the record, "
                  f"σ·sqrt(min(1, 4/(βT))), β = {BETA_PER_TAU:g}/τ: over a record a few τ long "
                  "only μ plus the mean flexure is observable, so no filter gets below it.")
    return Section("Flexure", flexure_sentences(ok), [table])
