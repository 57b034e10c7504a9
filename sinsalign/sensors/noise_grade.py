"""From fitted Allan noise terms to the project's units and to an :class:`ImuGrade`.

Public names
------------
UNITS
    Per sensor and term: the reported key (unit in its name) and the factor from SI.
noise_table
    The fitted coefficients of six curves in the reported units.
grade_from_noise
    An ImuGrade whose noise fields come from the fits, the rest from a preset.

Notes
-----
A grade has one value per field for the three axes: the largest identified axis's value
(a filter tuned to the noisiest axis is not optimistic on the others). The filters model
the bias instability as a first-order Gauss-Markov bias: the grade takes the one whose
Allan deviation peaks at the flat part's level ``0.664 B`` at the cluster time where the
fitted curve is lowest, i.e. ``sigma = 0.664 B / 0.617`` and ``T = tau_min / 1.89``
(:func:`sinsalign.sensors.noise_fit.gm_allan_peak`). Quantisation ``Q`` (Allan variance
``3 Q^2 / tau^2``) is a quantiser step ``sqrt(12) Q``. Turn-on biases, scale factors and
non-orthogonality do not show in the Allan deviation of one static record: they come
from the preset, and so does every term the record cannot identify.
"""

from __future__ import annotations

import numpy as np

from sinsalign.sensors.noise_fit import TERMS, fit_noise, gm_allan_peak
from sinsalign.units import DEG, DPH, UG

_RTH = 60.0   # sqrt(1 h / 1 s)

#: sensor -> term -> (reported key, factor from SI). Gyro SI: rad, rad/s; accel: m/s, m/s^2.
UNITS = {
    "gyro": {"quantisation": ("quant_rad", 1.0),
             "white": ("arw_deg_rth", _RTH / DEG),
             "flicker": ("bias_instability_dph", 1.0 / DPH),
             "random_walk": ("rrw_dph_rth", _RTH / DPH)},
    "accel": {"quantisation": ("quant_mps", 1.0),
              "white": ("vrw_mps_rth", _RTH),
              "flicker": ("bias_instability_ug", 1.0 / UG),
              "random_walk": ("accel_rw_ug_rts", 1.0 / UG)},
}

#: sensor -> term -> (ImuGrade field, factor from SI) for the terms copied as they are.
_GRADE_FIELDS = {
    "gyro": {"white": ("arw_deg_rth", _RTH / DEG), "random_walk": ("rrw_dph_rth", _RTH / DPH),
             "quantisation": ("gyro_quant_rad", np.sqrt(12.0))},
    "accel": {"white": ("vrw_ug_rthz", 1.0 / UG), "random_walk": ("accel_rw_ug_rts", 1.0 / UG),
              "quantisation": ("accel_quant_mps", np.sqrt(12.0))},
}
#: sensor -> (instability field, its factor from SI, correlation-time field).
_INSTABILITY_FIELDS = {"gyro": ("gyro_bias_instability_dph", 1.0 / DPH, "gyro_bias_corr_s"),
                       "accel": ("accel_bias_instability_ug", 1.0 / UG, "accel_bias_corr_s")}


def _sensor(series):
    return series.split("_")[0]


def fit_curves(curves):
    """:func:`fit_noise` of each curve (series name -> AllanCurve) -> series name -> NoiseFit."""
    return {name: fit_noise(curve) for name, curve in curves.items()}


def noise_table(fits):
    """The coefficients in the reported units.

    Parameters
    ----------
    fits : dict
        Series name (``gyro_x`` ... ``accel_z``) -> NoiseFit.

    Returns
    -------
    dict
        Series name -> reported key (:data:`UNITS`) -> ``{"value", "lo", "hi", "tau_s",
        "note"}``; value None where not identifiable (then hi is the 95 % upper bound).
    """
    table = {}
    for name, fit in fits.items():
        units = UNITS[_sensor(name)]
        row = {}
        for term in TERMS:
            key, factor = units[term]
            c = fit.coefficients[term].scaled(factor)
            row[key] = {"value": c.value, "lo": c.lo, "hi": c.hi, "tau_s": c.tau_s,
                        "note": c.note}
        table[name] = row
    return table


def grade_from_noise(fits, curves, base, name):
    """The grade of the fitted noise, the rest of the fields from ``base``.

    Parameters
    ----------
    fits : dict
        Series name -> NoiseFit (all six series).
    curves : dict
        Series name -> AllanCurve they were fitted to.
    base : ImuGrade
        Where the fields the fits do not give come from.
    name : str
        The new grade's name.

    Returns
    -------
    grade : ImuGrade
    sources : dict
        Field name -> one line saying where its value came from.
    """
    changes, sources = {}, {}
    tau_ratio, peak_ratio = gm_allan_peak()
    flicker_level = float(np.sqrt(TERMS["flicker"](np.ones(1))[0]))      # 0.664
    duration = max(c.duration_s for c in curves.values())
    for sensor in ("gyro", "accel"):
        axes = [s for s in fits if _sensor(s) == sensor]

        def identified(term):
            return [(fits[s].coefficients[term].value, s) for s in axes
                    if fits[s].coefficients[term].identified]

        for term, (field, factor) in _GRADE_FIELDS[sensor].items():
            found = identified(term)
            if found:
                value, axis = max(found)
                changes[field] = value * factor
                sources[field] = f"fitted: largest of the {sensor} axes ({axis})"
            else:
                sources[field] = (f"from {base.name}: not identifiable in a record of "
                                  f"{duration:.6g} s")
        field, factor, corr_field = _INSTABILITY_FIELDS[sensor]
        found = identified("flicker")
        if found:
            b, axis = max(found)
            _, tau_min = fits[axis].floor(curves[axis])
            changes[field] = float(flicker_level * b / peak_ratio * factor)
            changes[corr_field] = tau_min / tau_ratio
            note = (f"fitted ({axis}): the Gauss-Markov bias whose Allan deviation peaks at "
                    f"the flat part, {flicker_level:.3f} B, at {tau_min:.4g} s")
            sources[field] = sources[corr_field] = note
        else:
            sources[field] = sources[corr_field] = (
                f"from {base.name}: not identifiable in a record of {duration:.6g} s")
    for field in ("gyro_bias_dph", "gyro_scale_ppm", "gyro_misalign_arcsec", "accel_bias_ug",
                  "accel_scale_ppm", "accel_misalign_arcsec"):
        sources[field] = f"from {base.name}: not in the Allan deviation of a static record"
    return base.scaled(name=name, **changes), sources
