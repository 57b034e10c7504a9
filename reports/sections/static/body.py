"""Body and appendix sections of the ``static`` run kind (course notes 7.2).

What the findings page (:mod:`reports.sections.static.findings`) does not already say --
the setup and the Kalman filter's error histories -- and, in the appendix, the
per-configuration statistics with the whole index. Every number and every sentence is
computed from the stored runs; sections for configurations a campaign does not contain are
left out.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from reports import figures
from reports.document import Figure, Section, Table
from reports.sections.static.common import (TO_UNIT, UNIT, label, require_metrics, select,
                                            with_labels)
from reports.tables import fmt, stats_table
from testbed.campaigns.storage import PHI_AXES

#: Most points per seed a history figure draws (vector figures stay small).
MAX_POINTS = 600


# --- setup --------------------------------------------------------------------------

def _setup_section(data, ok):
    spec = data.spec
    first = ok.iloc[0]
    site = pd.DataFrame([
        ("latitude, longitude", f"{first['lat_deg']:g} deg, {first['lon_deg']:g} deg"),
        ("height", f"{first['h_m']:g} m"),
        ("pitch, roll, yaw", ", ".join(f"{v:g}" for v in json.loads(first["attitude_deg"]))
         + " deg (yaw counter-clockwise from north)"),
        ("record length", ", ".join(f"{v:g} s" for v in sorted(ok["duration_s"].unique()))),
        ("IMU rate", ", ".join(f"{v:g} Hz" for v in sorted(ok["rate_hz"].unique()))),
        ("Monte-Carlo seeds per configuration", str(spec["seeds"])),
        ("campaign seed", str(spec["seed"])),
        ("Kalman filter period", ", ".join(f"{v:g} s" for v in sorted(
            ok.loc[ok["method"] == "kf", "filter_period_s"].fillna(0.1).unique()))),
    ], columns=["item", "value"])
    items = [Table("Site and record", site)]
    grades = {}
    for grade, sub in ok.groupby("grade"):
        grades[grade] = data.result(sub["run_id"].iloc[0])["info"]["grade"]
    rows = [
        ("gyro bias (1σ)", "deg/h", "gyro_bias_dph"),
        ("gyro bias instability", "deg/h", "gyro_bias_instability_dph"),
        ("angle random walk", "deg/√h", "arw_deg_rth"),
        ("gyro scale factor", "ppm", "gyro_scale_ppm"),
        ("accelerometer bias (1σ)", "µg", "accel_bias_ug"),
        ("accelerometer bias instability", "µg", "accel_bias_instability_ug"),
        ("velocity random walk", "µg/√Hz", "vrw_ug_rthz"),
        ("accelerometer scale factor", "ppm", "accel_scale_ppm"),
    ]
    grade_table = pd.DataFrame([[name, unit] + [fmt(g[key]) for g in grades.values()]
                                for name, unit, key in rows],
                               columns=["error", "unit", *grades])
    items.append(Table("IMU grade statistics (each seed draws one instrument)", grade_table))
    paragraphs = [f"{len(ok)} successful runs of {ok['configuration'].nunique()} configurations. "
                  "Every method starts from the inertial-frame (i0) coarse alignment; seed i of "
                  "every configuration uses the same random stream, so comparisons between "
                  "methods are paired."]
    info = data.result(ok["run_id"].iloc[0])["info"]
    if ok["sway"].any():
        amp, per = info["sway"]["amplitude_deg"], info["sway"]["period_s"]
        paragraphs.append("Sway: pitch, roll, yaw amplitudes " + ", ".join(f"{a:g}" for a in amp)
                          + " deg with periods " + ", ".join(f"{p:g}" for p in per) + " s.")
    if ok["two_position"].any():
        turn = data.result(ok.loc[ok["two_position"], "run_id"].iloc[0])["info"]["turn_s"]
        paragraphs.append(f"Two-position: a 180 deg heading turn lasting {turn:g} s in the "
                          "middle of the record.")
    return Section("Setup", paragraphs, items)


# --- Kalman error histories ---------------------------------------------------------

def _stack(data, runs, column):
    """(t, Y) of a history column over the runs (first forward pass), thinned to at most
    :data:`MAX_POINTS` samples per seed."""
    hist = [data.table(r, "history") for r in runs["run_id"]]
    hist = [h[h["pass"] == 0] for h in hist]
    step = max(1, -(-len(hist[0]) // MAX_POINTS))
    return (hist[0]["t_s"].to_numpy()[::step],
            np.vstack([h[column].to_numpy()[::step] for h in hist]))


def _kf_figures(data, ref, two_pos):
    panels_err, panels_dev = [], []
    for a in PHI_AXES:
        t, Y = _stack(data, ref, f"phi_{a}_arcmin")
        _, S = _stack(data, ref, f"sigma_{a}_arcmin")
        k = TO_UNIT[a]
        limit = ref[f"limit_{a}_arcmin"].to_numpy()[:, None]
        panels_err.append({"ylabel": f"φ{a} [{UNIT[a]}]", "curves": [("error", Y * k)],
                           "sigma": S.mean(axis=0) * k})
        panels_dev.append({"ylabel": f"φ{a} - limit [{UNIT[a]}]",
                           "curves": [("error - physical limit", (Y - limit) * k)]})
    name = label(ref.iloc[0])
    out = [
        Figure(f"Kalman attitude error vs time ({name})", figures.envelopes(t, panels_err),
               "Light band: the range of the seeds; darker band: mean ± 3σ across seeds; "
               "line: the mean; dashed: the filter's own ± 3σ (mean over seeds), which keeps "
               "the unobservable bias part."),
        Figure(f"Kalman error minus the physical limit vs time ({name})",
               figures.envelopes(t, panels_dev),
               "Per seed, the error minus that seed's physical limit (from its drawn biases); "
               "bands as in the figure before."),
    ]
    if two_pos is not None:
        panels = []
        for a in PHI_AXES:
            curves = []
            for case, runs in (("static", ref), ("two-position", two_pos)):
                t2, Y = _stack(data, runs, f"phi_{a}_arcmin")
                curves.append((case, Y * TO_UNIT[a]))
            if len(t2) == len(t):
                panels.append({"ylabel": f"φ{a} [{UNIT[a]}]", "curves": curves})
        if panels:
            out.append(Figure("Static vs two-position Kalman alignment (180 deg turn "
                              "mid-record)", figures.envelopes(t, panels),
                              "The turn makes the horizontal biases and the east gyro bias "
                              "observable; the error leaves the static floor after it."))
    return out


def _histories_section(data, ok):
    ref = select(ok, "kf")
    if ref is None:
        return None
    return Section("Kalman filter error histories", [],
                   _kf_figures(data, ref, select(ok, "kf", two_position=True)))


# --- appendix -----------------------------------------------------------------------

def _columns(prefix, what):
    return {f"{prefix}_{a}_arcmin": f"{what} φ{a} [{UNIT[a]}]" for a in PHI_AXES}


def _scale(prefix):
    return {f"{prefix}_{a}_arcmin": TO_UNIT[a] for a in PHI_AXES}


def _appendix(data, ok):
    items = [Table("Final attitude error against the truth (at the last sample)",
                   stats_table(ok, "configuration", _columns("phi", "error"), _scale("phi")),
                   "The whole index (every run, every metric) is saved beside the report.",
                   data=data.index)]
    single = ok[~ok["two_position"]]
    if len(single):
        items.append(Table(
            "Deviation of the final error from the physical limit "
            "(φE = -∇N/g, φN = ∇E/g, φU = tanL ∇E/g - εE/(Ω cosL), true effective biases)",
            stats_table(single, "configuration", _columns("dev", "error - limit"),
                        _scale("dev"))))
    kf = ok[ok["method"] == "kf"]
    if len(kf):
        cols = {f"t_{tag}_{a}_s": f"t within {text} φ{a} [s]"
                for tag, text in (("1arcmin", "1′"), ("1mrad", "1 mrad"), ("2limit", "2× limit"))
                for a in PHI_AXES}
        table = stats_table(kf, "configuration", cols)
        reached = {(name, shown): f"{int(g[c].notna().sum())}/{len(g)}"
                   for name, g in kf.groupby("configuration", sort=False)
                   for c, shown in cols.items()}
        table["within the record"] = [reached[(r.configuration, r.quantity)]
                                      for r in table.itertuples()]
        items.append(Table("Kalman filter: time to reach and stay within a fixed accuracy "
                           "(first forward pass; statistics over the seeds within the record)",
                           table))
    return Section("Appendix: static alignment per configuration", [], items, kind="appendix")


def static_sections(data):
    """Body and appendix sections of a ``static`` campaign (its findings:
    :func:`reports.sections.static.findings.static_findings`)."""
    ok = require_metrics(data)
    if not len(ok):
        return []
    ok = with_labels(ok)
    hist = _histories_section(data, ok)
    return [_setup_section(data, ok)] + ([hist] if hist else []) + [_appendix(data, ok)]
