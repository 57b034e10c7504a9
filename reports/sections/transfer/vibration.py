"""The vibration study: how much strong vibration (against none) grows each scheme's error."""

from __future__ import annotations

import numpy as np

from reports.sections.transfer.common import reference_slice, varying
from reports.tables import rms

__all__ = ["VIBRATION_RATIO", "vibration_ratios", "vibration_hurts", "vibration_sentences"]

#: A claim of vibration sensitivity needs the strong/none error ratio above this.
VIBRATION_RATIO = 1.5


def vibration_ratios(ok, schemes):
    """RMS final |μ error| with strong vibration over that with none, per scheme [-].

    Other factors at their reference values; NaN for every scheme unless the campaign holds
    both 'none' and 'strong' vibration.
    """
    out = dict.fromkeys(schemes, np.nan)
    if "vibration" in varying(ok) and {"none", "strong"} <= set(ok["vibration"]):
        vib = reference_slice(ok, ["scheme", "vibration"])
        for s in out:
            e = {v: rms(vib.loc[(vib["scheme"] == s) & (vib["vibration"] == v),
                                "mu_err_norm_arcmin"]) for v in ("none", "strong")}
            out[s] = e["strong"] / e["none"]
    return out


def vibration_hurts(st, s):
    """The claim test 'hurt by vibration': (passed, numbers) from the scheme statistics."""
    ref = st.get("velocity", {}).get("vib", np.nan)
    ok = st[s]["vib"] > VIBRATION_RATIO and st[s]["vib"] > ref
    return ok, (f"RMS |error| strong / no vibration {st[s]['vib']:.3g} (velocity matching: "
                f"{ref:.3g}; needs > {VIBRATION_RATIO:g} and above velocity's)")


def vibration_sentences(ok, st, best):
    """Which schemes' errors grow most and least from no to strong vibration."""
    if "vibration" not in varying(ok) or not np.isfinite(st[best]["vib"]):
        return []
    order = sorted(st, key=lambda s: -st[s]["vib"])
    half = (len(order) + 1) // 2
    ratios = lambda names: ", ".join(f"{s} ({st[s]['vib']:.3g} times)"  # noqa: E731
                                     for s in names)
    return ["Strong against no vibration, the RMS |μ error| grows most for "
            + ratios(order[:min(half, 3)]) + " and least for "
            + ratios(order[max(half, len(order) - 3):]) + "."]
