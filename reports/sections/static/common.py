"""Names, units and row selection shared by the static study's sections."""

from __future__ import annotations

from sinsalign.errors import InputError
from sinsalign.units import ARCMIN, ARCSEC

METHOD_NAMES = {"coarse": "coarse (i0)", "pi": "PI", "kf": "Kalman"}
#: Level errors are shown in arcsec, heading in arcmin (their sizes differ ~100 x).
UNIT = {"E": "arcsec", "N": "arcsec", "U": "arcmin"}
#: Factor from arcmin (the stored unit) to the shown unit.
TO_UNIT = {"E": ARCMIN / ARCSEC, "N": ARCMIN / ARCSEC, "U": 1.0}


def label(row):
    """Readable name of a static configuration."""
    parts = [METHOD_NAMES[row["method"]], row["grade"]]
    if row["two_position"]:
        parts.append("two-position")
    if row["sway"]:
        parts.append("sway")
    if row["passes"] > 1:
        parts.append(f"{row['passes']} passes")
    return ", ".join(parts)


def with_labels(ok):
    """``ok`` with a ``configuration`` column (:func:`label`)."""
    ok = ok.copy()
    ok["configuration"] = [label(r) for _, r in ok.iterrows()]
    return ok


def select(ok, method, grade="navigation", two_position=False, sway=False, passes=1):
    """The runs of one configuration in seed order, or None when the campaign has none."""
    sel = ok[(ok["method"] == method) & (ok["grade"] == grade)
             & (ok["two_position"] == two_position) & (ok["sway"] == sway)
             & (ok["passes"] == passes)]
    return sel.sort_values("seed_index") if len(sel) else None


def require_metrics(data):
    """The successful runs of a ``static`` campaign, or a one-line error when they were made
    by code older than the time-to-accuracy metrics (a resumed campaign reruns those)."""
    ok = data.ok
    if len(ok) and "t_1arcmin_U_s" not in ok.columns:
        raise InputError(f"{data.path}: its static runs predate the time-to-accuracy metrics "
                         "(t_1arcmin_*); rerun the campaign to refresh them")
    return ok
