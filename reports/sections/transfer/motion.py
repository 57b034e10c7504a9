"""The motion study: which manoeuvre suits each scheme, and what level flight leaves unseen."""

from __future__ import annotations

import numpy as np

from reports.sections.transfer.common import reference_slice, varying
from reports.tables import rms
from testbed.campaigns.storage import MU_AXES

__all__ = ["motion_sentences"]


def motion_sentences(ok):
    """Per scheme, the best and worst scenario; level flight's least observable μ axis."""
    if "scenario" not in varying(ok):
        return []
    base = reference_slice(ok, ["scenario", "scheme"])
    out = []
    for scheme, g in base.groupby("scheme", sort=False):
        err = {sc: rms(h["mu_err_norm_arcmin"]) for sc, h in g.groupby("scenario", sort=False)}
        best, worst = min(err, key=err.get), max(err, key=err.get)
        out.append(f"{scheme}: best on {best} ({err[best]:.3g} arcmin RMS |μ error|), worst on "
                   f"{worst} ({err[worst]:.3g} arcmin).")
    if "level" in set(base["scenario"]):
        out.append(_level_sentence(base[base["scenario"] == "level"]))
    return out


def _level_sentence(level):
    prior = level["sigma_mu0_arcmin"].iloc[0]
    parts = []
    for scheme, g in level.groupby("scheme", sort=False):
        sig = {a: g[f"sigma_mu_{a}_arcmin"].mean() for a in MU_AXES}
        worst = max(sig, key=sig.get)
        inside = np.mean(np.abs(g[f"nerr_{worst}"]) <= 3.0)
        parts.append(f"{scheme}: μ{worst} σ {sig[worst]:.3g} arcmin "
                     f"({100 * sig[worst] / prior:.3g} % of the prior), RMS error "
                     f"{rms(g[f'mu_err_{worst}_arcmin']):.3g} arcmin, "
                     f"{100 * inside:.3g} % of seeds inside ± 3σ")
    return ("Level flight, the least observable μ axis of each scheme (prior σ "
            f"{prior:g} arcmin): " + "; ".join(parts) + ".")
