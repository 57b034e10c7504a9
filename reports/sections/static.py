"""Report sections of the ``static`` and ``observability`` run kinds (course notes 7.2).

Every number and every sentence is computed from the stored runs; sections
for configurations a campaign does not contain are left out.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from reports import figures
from reports.document import Figure, Section, Table
from reports.tables import fmt, formatted, rms, stats_table
from sinsalign.units import ARCMIN, ARCSEC, DEG
from testbed.campaigns.storage import PHI_AXES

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


def _with_labels(ok):
    ok = ok.copy()
    ok["configuration"] = [label(r) for _, r in ok.iterrows()]
    return ok


def _select(ok, method, grade="navigation", two_position=False, sway=False, passes=1):
    sel = ok[(ok["method"] == method) & (ok["grade"] == grade)
             & (ok["two_position"] == two_position) & (ok["sway"] == sway)
             & (ok["passes"] == passes)]
    return sel if len(sel) else None


def _times(a, b):
    """'3.2 times' / '0.41 times' for the ratio a / b."""
    return f"{a / b:.2g} times"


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
        ("convergence tolerance E, N, U", ", ".join(f"{v:g}" for v in json.loads(
            first["conv_tol_arcmin"])) + " arcmin"),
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


# --- final errors -------------------------------------------------------------------

def _error_columns(prefix, what):
    return {f"{prefix}_{a}_arcmin": f"{what} φ{a} [{UNIT[a]}]" for a in PHI_AXES}


def _scale(prefix):
    return {f"{prefix}_{a}_arcmin": TO_UNIT[a] for a in PHI_AXES}


def _errors_section(ok):
    items = [Table("Final attitude error against the truth (at the last sample)",
                   stats_table(ok, "configuration", _error_columns("phi", "error"),
                               _scale("phi")))]
    single = ok[~ok["two_position"]]
    if len(single):
        items.append(Table(
            "Deviation of the final error from the physical limit "
            "(φE = -∇N/g, φN = ∇E/g, φU = tanL ∇E/g - εE/(Ω cosL), true effective biases)",
            stats_table(single, "configuration", _error_columns("dev", "error - limit"),
                        _scale("dev"))))
    heading = {}
    for grade, sub in ok[~ok["two_position"] & ~ok["sway"] & (ok["passes"] == 1)].groupby(
            "grade", sort=False):
        heading[grade] = {"title": f"{grade} grade",
                          "ylabel": "heading error φU [arcmin]" if grade == "navigation"
                          else "heading error φU [deg]",
                          "groups": {METHOD_NAMES[m]: g["phi_U_arcmin"].to_numpy()
                                     * (1.0 if grade == "navigation" else ARCMIN / DEG)
                                     for m, g in sub.groupby("method", sort=False)}}
    if heading:
        items.append(Figure("Final heading error by method",
                            figures.boxes("Final heading error by method (static base)",
                                          list(heading.values())),
                            "Boxes: quartiles, whiskers: 5th and 95th percentiles, dots: seeds."))
    return Section("Final errors", [], items)


# --- Kalman convergence -------------------------------------------------------------

def _stack(data, runs, column):
    """(t, Y) of a history column over the runs (first forward pass)."""
    hist = [data.table(r, "history") for r in runs["run_id"]]
    hist = [h[h["pass"] == 0] for h in hist]
    return hist[0]["t_s"].to_numpy(), np.vstack([h[column].to_numpy() for h in hist])


def _kf_figures(data, ref, two_pos):
    tol = json.loads(ref["conv_tol_arcmin"].iloc[0])
    panels_err, panels_dev = [], []
    for i, a in enumerate(PHI_AXES):
        t, Y = _stack(data, ref, f"phi_{a}_arcmin")
        _, S = _stack(data, ref, f"sigma_{a}_arcmin")
        k = TO_UNIT[a]
        limit = ref[f"limit_{a}_arcmin"].to_numpy()[:, None]
        panels_err.append({"ylabel": f"φ{a} [{UNIT[a]}]", "curves": [("error", Y * k)],
                           "sigma": S.mean(axis=0) * k})
        panels_dev.append({"ylabel": f"φ{a} - limit [{UNIT[a]}]",
                           "curves": [("error - physical limit", (Y - limit) * k)],
                           "band": tol[i] * k})
    out = [
        Figure("Kalman attitude error vs time",
               figures.envelopes(f"Kalman filter, {label(ref.iloc[0])}: attitude error",
                                 t, panels_err),
               "Thin lines: seeds; band: mean ± 3σ across seeds; dashed: the filter's own ± 3σ "
               "(mean over seeds), which keeps the unobservable bias part."),
        Figure("Kalman convergence onto the physical limit",
               figures.envelopes(f"Kalman filter, {label(ref.iloc[0])}: error - physical limit",
                                 t, panels_dev),
               "Per seed, the error minus that seed's physical limit (from its drawn biases); "
               "grey: the convergence tolerance."),
    ]
    if two_pos is not None:
        panels = []
        for a in PHI_AXES:
            curves = []
            for name, runs in (("static", ref), ("two-position", two_pos)):
                t2, Y = _stack(data, runs, f"phi_{a}_arcmin")
                curves.append((name, Y * TO_UNIT[a]))
            if len(t2) == len(t):
                panels.append({"ylabel": f"φ{a} [{UNIT[a]}]", "curves": curves})
        if panels:
            out.append(Figure("Static vs two-position Kalman alignment",
                              figures.envelopes("Kalman filter: static vs two-position "
                                                "(180 deg turn mid-record)", t, panels),
                              "The turn makes the horizontal biases and the east gyro bias "
                              "observable; the error leaves the static floor after it."))
    return out


def _convergence_section(data, ok):
    kf = ok[ok["method"] == "kf"]
    if not len(kf):
        return None
    cols = {f"t_conv_{a}_s": f"t_conv φ{a} [s]" for a in PHI_AXES}
    table = stats_table(kf, "configuration", cols)
    converged = {(name, shown): f"{int(g[c].notna().sum())}/{len(g)}"
                 for name, g in kf.groupby("configuration", sort=False)
                 for c, shown in cols.items()}
    table["converged"] = [converged[(r.configuration, r.quantity)] for r in table.itertuples()]
    items = [Table("Kalman convergence time: the error stays within the tolerance of its "
                   "target (the physical limit; for two-position the final value) for the rest "
                   "of the first forward pass", table)]
    ref = _select(ok, "kf")
    if ref is not None:
        items += _kf_figures(data, ref, _select(ok, "kf", two_position=True))
    return Section("Kalman filter convergence", [], items)


# --- conclusions --------------------------------------------------------------------

def _limit_sentence(ref):
    tol = np.array(json.loads(ref["conv_tol_arcmin"].iloc[0]))
    dev = ref[[f"dev_{a}_arcmin" for a in PHI_AXES]].to_numpy()
    inside = np.all(np.abs(dev) <= tol, axis=1)
    worst = np.nanmax(np.abs(dev), axis=0)
    nees = ref["nees_dev"].to_numpy()
    return (f"{label(ref.iloc[0])}: the Kalman filter ends within {tol[0] * TO_UNIT['E']:.3g} arcsec "
            f"(level) and {tol[2]:.3g} arcmin (heading) of the physical limit on "
            f"{int(inside.sum())} of {len(ref)} seeds; the largest deviations are "
            f"{max(worst[0], worst[1]) * TO_UNIT['E']:.3g} arcsec (level) and {worst[2]:.3g} arcmin "
            f"(heading). Its mean normalised squared deviation from the limit is "
            f"{np.nanmean(nees):.3g} (3 for an honest filter).")


def _method_sentences(ok):
    out = []
    for grade in ok["grade"].unique():
        kf, pi, co = (_select(ok, m, grade) for m in ("kf", "pi", "coarse"))
        if kf is None:
            continue
        rms_kf, dev_kf = rms(kf["phi_U_arcmin"]), rms(kf["dev_U_arcmin"])
        parts = []
        for name, other in (("parameter identification", pi), ("coarse alignment", co)):
            if other is not None:
                rms_o, dev = rms(other["phi_U_arcmin"]), rms(other["dev_U_arcmin"])
                parts.append(f"{name}'s heading error is {_times(rms_o, rms_kf)} the Kalman "
                             f"filter's ({rms_o:.3g} arcmin RMS) and its deviation from the limit "
                             f"{_times(dev, dev_kf)} ({dev:.3g} arcmin RMS)")
        if parts:
            out.append(f"{grade} grade, {len(kf)} seeds: the Kalman filter's heading error is "
                       f"{rms_kf:.3g} arcmin RMS, of which the physical limit is "
                       f"{rms(kf['limit_U_arcmin']):.3g} arcmin RMS and the deviation from it "
                       f"{dev_kf:.3g} arcmin RMS; " + "; ".join(parts) + ".")
    return out


def _variant_sentences(ok):
    out = []
    base = _select(ok, "kf")
    if base is None:
        return out
    rms0 = rms(base["phi_U_arcmin"])
    variants = [("a two-position alignment", dict(two_position=True)),
                ("forward-backward reprocessing (3 passes)", dict(passes=3)),
                ("3 passes on the two-position record", dict(two_position=True, passes=3)),
                ("base sway", dict(sway=True))]
    for text, kw in variants:
        sel = _select(ok, "kf", **kw)
        if sel is not None:
            rms_v = rms(sel["phi_U_arcmin"])
            out.append(f"With {text} the Kalman filter's RMS heading error is {rms_v:.3g} arcmin, "
                       f"{_times(rms_v, rms0)} the single-pass static {rms0:.3g} arcmin.")
    conv = base["t_conv_U_s"]
    if conv.notna().any():
        out.append(f"The heading converged within its tolerance on {int(conv.notna().sum())} of "
                   f"{len(conv)} seeds, after {np.nanmedian(conv):.3g} s (median).")
    else:
        out.append(f"The heading did not settle within its tolerance on any of {len(conv)} "
                   "seeds in the record length.")
    return out


def static_sections(data):
    """Report sections of a ``static`` campaign."""
    ok = data.ok
    if not len(ok):
        return []
    ok = _with_labels(ok)
    conclusions = []
    ref = _select(ok, "kf")
    if ref is not None and ref["nees_dev"].notna().any():
        conclusions.append(_limit_sentence(ref))
    conclusions += _method_sentences(ok) + _variant_sentences(ok)
    sections = [Section("Static alignment: conclusions", conclusions), _setup_section(data, ok),
                _errors_section(ok)]
    conv = _convergence_section(data, ok)
    return sections + ([conv] if conv else [])


# --- observability ------------------------------------------------------------------

def observability_sections(data):
    """Report sections of an ``observability`` campaign."""
    ok = data.ok
    if not len(ok):
        return []
    cases = {r["case"]: r for _, r in ok.iterrows()}
    states = {c: data.table(r["run_id"], "states") for c, r in cases.items()}
    names = list(next(iter(states.values()))["state"])
    paragraphs = []
    for case, row in cases.items():
        st = states[case]
        hidden = list(st.loc[~st["observable"], "state"])
        paragraphs.append(f"{case}: rank {row['rank']} of {row['n_states']}"
                          + (f"; unobservable: {', '.join(hidden)}." if hidden
                             else "; every state observable."))
        dirs = data.result(row["run_id"])["info"]["directions"]
        paragraphs += [f"  {case} unobservable direction: {d}" for d in dirs]
    if {"static", "two-position"} <= set(cases):
        a, b = (cases[c]["eta_phi_U"] for c in ("static", "two-position"))
        paragraphs.append(f"The heading's covariance degree σ0/σend is {a:.3g} static and "
                          f"{b:.3g} two-position ({_times(b, a)}).")
    table = pd.DataFrame({"state": names})
    for case, st in states.items():
        table[f"SVD degree, {case}"] = st["sv_degree"].to_numpy()
        table[f"σ0/σend, {case}"] = st["eta_cov"].to_numpy()
    rank = pd.DataFrame([(c, r["rank"], r["n_states"], r["duration_s"], r["filter_period_s"])
                         for c, r in cases.items()],
                        columns=["case", "rank", "states", "duration [s]", "filter period [s]"])
    items = [Table("Rank of the total observability matrix (velocity measurement)",
                   formatted(rank)),
             Table("Degrees of observability per state", formatted(table)),
             Figure("SVD degree of observability",
                    figures.grouped_bars("SVD degree of observability (normalised singular value)",
                                         names, {c: s["sv_degree"] for c, s in states.items()},
                                         "normalised singular value [-]"),
                    "Missing bars: singular value zero (unobservable)."),
             Figure("Covariance degree of observability",
                    figures.grouped_bars("Covariance degree of observability σ0/σend", names,
                                         {c: s["eta_cov"] for c, s in states.items()},
                                         "σ0 / σend [-]"),
                    "1 means the measurements taught the filter nothing about the state.")]
    curves = []
    for case, row in cases.items():
        sig = data.table(row["run_id"], "sigma")
        curves.append((case, sig["t_s"].to_numpy(), sig["sigma_phi_U_arcmin"].to_numpy()))
    items.append(Figure("Heading sigma, static vs two-position",
                        figures.histories("Covariance run: heading 1σ",
                                          [{"ylabel": "σ φU [arcmin]", "curves": curves,
                                            "log": True}]),
                        "Kalman covariance recursion of the observability model."))
    return [Section("Observability", paragraphs, items)]
