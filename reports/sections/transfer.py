"""Report sections of the ``transfer`` run kind (course notes 7.4).

Which sections appear depends on what the campaign varies (scheme, manoeuvre,
vibration, filter period, flexure, ...); every number and every sentence is
computed from the stored runs, including the verdict on each of the notes'
claims about the matching schemes (:data:`CLAIMS`).
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from reports import figures
from reports.document import Figure, Section, Table
from reports.tables import fmt, formatted, stats_table

#: The factors a transfer campaign may vary, in display order, with their defaults
#: (the reference value when a campaign holds it).
FACTORS = {"scheme": "velocity+attitude", "scenario": "wing-rock", "vibration": "nominal",
           "flexure": "light", "flexure_handling": "noise", "filter_period_s": 0.1,
           "measurement": "average", "slave_grade": "tactical", "wing_rock_hz": None}
#: Preferred schemes when a figure can show only a few.
KEY_SCHEMES = ("velocity+attitude", "velocity", "attitude", "angular-rate", "attitude-matrix",
               "position")
AXES = ("x", "y", "z")
MRAD_ARCMIN = 1e-3 * 180 / np.pi * 60
MAX_CURVES = 4
MAX_ENVELOPE_FIGURES = 6
BETA_PER_TAU = 2.146
#: The settling time: the RMS |mu error| stays below this times its final level.
SETTLE_FACTOR = 1.5
#: Ranks among fewer schemes say nothing about the notes' claims.
MIN_CLAIM_SCHEMES = 3
#: A claim of vibration sensitivity needs the strong/none error ratio above this.
VIBRATION_RATIO = 1.5


def _value_text(factor, value):
    if factor == "filter_period_s":
        return f"T = {value:g} s"
    if factor == "vibration":
        return "no vibration" if value == "none" else f"{value} vibration"
    if factor == "flexure":
        return "rigid wing" if value == "rigid" else f"{value} flexure"
    if factor == "flexure_handling":
        return f"flexure as {value}" if value != "none" else "flexure ignored"
    if factor == "measurement":
        return f"{value}d" if value == "average" else "sampled"
    if factor == "wing_rock_hz":
        return f"rock {value:g} Hz"
    return str(value)


def varying(ok):
    """The factors of :data:`FACTORS` that take more than one value in ``ok``."""
    return [f for f in FACTORS if f in ok and ok[f].astype(str).nunique() > 1]


def reference(ok, factor):
    """The reference value of a factor: its default when present, else its first value."""
    values = list(pd.unique(ok[factor]))
    return FACTORS[factor] if FACTORS[factor] in values else values[0]


def label_runs(ok, factors):
    """A readable configuration label per row from the given factors."""
    if not factors:
        return pd.Series(["all runs"] * len(ok), index=ok.index)
    return ok[factors].apply(lambda r: ", ".join(_value_text(f, r[f]) for f in factors), axis=1)


def _slice(ok, keep):
    """Rows where every varying factor not in ``keep`` is at its reference value."""
    sel = ok
    for f in varying(ok):
        if f not in keep:
            sel = sel[sel[f] == reference(ok, f)]
    return sel


def _inf_nan(x):
    """Convergence times with 'never' (NaN) as +inf, so medians count them."""
    x = np.asarray(x, dtype=float)
    return np.where(np.isnan(x), np.inf, x)


def _rms(x):
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    return float(np.sqrt(np.mean(x**2))) if len(x) else np.nan


def _t_text(t):
    return "never (median)" if np.isinf(t) else f"{t:.3g} s"


def _within3(g):
    """Share of axis errors within +-3 filter sigma."""
    n = np.concatenate([g[f"nerr_{a}"].to_numpy(dtype=float) for a in AXES])
    return float(np.mean(np.abs(n) <= 3.0))


def summary(data, ok, group="configuration"):
    """One row per configuration: RMS errors, mean sigmas, coverage, times, NIS."""
    rows = []
    for name, g in ok.groupby(group, sort=False):
        row = {group: name, "seeds": len(g)}
        for a in AXES:
            row[f"err_{a}"] = _rms(g[f"mu_err_{a}_arcmin"])
        for a in AXES:
            row[f"sigma_{a}"] = g[f"sigma_mu_{a}_arcmin"].mean()
        row["err_norm"] = _rms(g["mu_err_norm_arcmin"])
        row["within3"] = 100 * _within3(g)
        row["nees"] = g["nees_mu"].mean()
        row["t_settle"] = settling_time(data, g)
        row["t_1mrad"] = np.median(_inf_nan(g["t_1mrad_err_s"]))
        row["reached"] = f"{int(g['t_1mrad_err_s'].notna().sum())}/{len(g)}"
        row["nis"] = g["nis_mean"].mean()
        rows.append(row)
    return pd.DataFrame(rows)


#: Displayed headers of the two summary tables (newlines keep the PDF columns narrow).
ERROR_HEADERS = {"configuration": "configuration", "seeds": "seeds",
                 **{f"err_{a}": f"RMS err μ{a}\n[arcmin]" for a in AXES},
                 **{f"sigma_{a}": f"mean σ μ{a}\n[arcmin]" for a in AXES}}
HONESTY_HEADERS = {"configuration": "configuration", "err_norm": "RMS |err|\n[arcmin]",
                   "within3": "|err| ≤ 3σ\n[%]", "nees": "mean NEES μ\n(3: honest)",
                   "t_settle": "settling\ntime [s]", "t_1mrad": "median t to\n1 mrad [s]", "reached": "reached\n1 mrad",
                   "nis": "mean NIS"}


def _summary_tables(frame):
    shown = formatted(frame)
    shown["t_1mrad"] = [("never" if np.isinf(v) else fmt(v)) for v in frame["t_1mrad"]]
    return [Table("Final mounting-misalignment error and filter sigma per configuration",
                  shown[list(ERROR_HEADERS)].rename(columns=ERROR_HEADERS),
                  "RMS over seeds of the final error per axis; mean over seeds of the final "
                  "filter sigma."),
            Table("Error size, filter honesty and convergence per configuration",
                  shown[list(HONESTY_HEADERS)].rename(columns=HONESTY_HEADERS),
                  "|err| ≤ 3σ: share of axis errors inside the filter's ± 3σ; NEES: (err/σ)² "
                  "summed over the axes, mean over seeds; settling time: after which the RMS "
                  f"|err| stays below {SETTLE_FACTOR:g} times its final level; time to 1 mrad: "
                  "after which every axis's "
                  "error stays within 1 mrad to the end of the record (median over seeds, "
                  "never: the median seed does not get there); NIS: normalised innovation "
                  "squared, mean over the record and the seeds.")]


# --- setup --------------------------------------------------------------------------

def _info(data, ok):
    return data.result(ok["run_id"].iloc[0])["info"]


def _list_text(values, unit=""):
    return ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values) + unit


def _scenario_rows(data, ok):
    rows = []
    for name, g in ok.groupby("scenario", sort=False):
        info = _info(data, g)
        sc = info["scenario"]
        rock = (f", rock {info['wing_rock']['amplitude_deg']:g} deg at "
                f"{info['wing_rock']['frequency_hz']:g} Hz" if sc["manoeuvre"] == "wing-rock"
                else "")
        rows.append((f"scenario {name}", f"{sc['aircraft']}, {sc['manoeuvre']}{rock}, "
                     f"{sc['speed_mps']:g} m/s, {sc['alt_m']:g} m; {sc['description']}"))
    return rows


def _setup_table(data, ok):
    first, info = ok.iloc[0], _info(data, ok)
    uniq = lambda c: _list_text(sorted(pd.unique(ok[c])))  # noqa: E731
    rows = _scenario_rows(data, ok) + [
        ("record length", uniq("duration_s") + " s"),
        ("IMU rates", f"master {info['scenario']['rate_hz']:g} Hz, slave "
                      f"{info['slave_rate_hz']:g} Hz"),
        ("master / slave IMU grade", f"{uniq('master_grade')} / {uniq('slave_grade')}"),
        ("lever arm master → slave (x right, y forward, z up)",
         _list_text(json.loads(first["lever_arm_m"]), " m")),
        ("true mounting misalignment μ [x, y, z]", _list_text(json.loads(first["mu_arcmin"]),
                                                               " arcmin")),
        ("prior σ of μ", uniq("sigma_mu0_arcmin") + " arcmin"),
        ("matching schemes", uniq("scheme")),
        ("filter period", uniq("filter_period_s") + " s"),
        ("measurement window", uniq("measurement")),
        ("flexure handling in the filter", uniq("flexure_handling")),
        ("filter states", f"{info['n_states']} ({info['model']} model, slave sensor errors "
                          f"{info['sensor_errors']})"),
        ("Monte-Carlo seeds per configuration", str(data.spec["seeds"])),
        ("campaign seed", str(data.spec["seed"])),
    ]
    return Table("Setup", pd.DataFrame(rows, columns=["item", "value"]))


def _preset_tables(data, ok):
    flex, vib = [], []
    for level, g in ok.groupby("flexure", sort=False):
        f = _info(data, g)["flexure"]
        rms = [g[f"theta_flex_rms_{a}_arcmin"].mean() for a in AXES]
        flex.append((level, _list_text(f["sigma_arcmin"]), _list_text(f["tau_s"]),
                     _list_text([b * 1e3 for b in f["bending_rad_per_g"]]), _list_text(
                         [float(f"{r:.3g}") for r in rms])))
    for level, g in ok.groupby("vibration", sort=False):
        v = _info(data, g)["vibration"]
        modes = "; ".join(f"{m['freq_hz']:g} Hz: {m['accel_amplitude_mps2']:g} m/s², "
                          f"{m['angular_amplitude_arcsec']:g} arcsec" for m in v["modes"])
        vib.append((level, modes or "none", f"{v['broadband_accel_rms_mps2']:g}",
                    f"{v['broadband_gyro_rms_dps']:g}"))
    return [Table("Flexure levels (per master-body axis x, y, z)", pd.DataFrame(flex, columns=[
                "level", "dynamic σ [arcmin]", "τ [s]", "bending [mrad/g]",
                "flown θ RMS [arcmin] (mean over runs)"])),
            Table("Vibration levels", pd.DataFrame(vib, columns=[
                "level", "modes (linear, angular amplitude)", "broadband accel RMS [m/s²]",
                "broadband gyro RMS [deg/s]"]))]


def _flight_figures(data, ok):
    out = []
    for name, g in ok.groupby("scenario", sort=False):
        row = g.sort_values("seed_index").iloc[0]
        table = data.table(row["run_id"], "flight")
        out.append(Figure(f"Flight: {name}", figures.flight(
            f"{name}: {_info(data, g)['scenario']['description']}", table),
            f"JSBSim flight of the master IMU; flexure angle of the run {row['run_id']} "
            f"({_value_text('flexure', row['flexure'])}, {_value_text('vibration', row['vibration'])}"
            "), including the angular vibration."))
    return out


def _setup_section(data, ok):
    return Section("Setup", [f"{len(ok)} successful runs of {ok['configuration'].nunique()} "
                             "configurations. Seed i of every configuration draws the same "
                             "instruments and noise (paired comparisons); every run of a "
                             "scenario flies the same JSBSim flight."],
                   [_setup_table(data, ok), *_preset_tables(data, ok),
                    *_flight_figures(data, ok)])


# --- error histories ------------------------------------------------------------------

def _history(data, run_id):
    """A run's history table, read once per report."""
    cache = data.__dict__.setdefault("_histories", {})
    if run_id not in cache:
        cache[run_id] = data.table(run_id, "history")
    return cache[run_id]


def common_time(data, runs):
    """A time grid inside every run's history, as fine as the finest one."""
    hist = [_history(data, r)["t_s"].to_numpy() for r in runs["run_id"]]
    t0, t1 = max(h[0] for h in hist), min(h[-1] for h in hist)
    step = min(np.median(np.diff(h)) for h in hist)
    return np.arange(t0, t1 + 1e-9, step)


def _stack(data, runs, column, t):
    """A history column of every run, interpolated onto t: shape (n_runs, len(t))."""
    return np.vstack([np.interp(t, h["t_s"], h[column]) for h in
                      (_history(data, r) for r in runs["run_id"])])


def settling_time(data, runs, factor=SETTLE_FACTOR):
    """When the RMS over seeds of |mu error| settles [s]: the first time after which it
    stays below ``factor`` times its mean over the last tenth of the record."""
    t = common_time(data, runs)
    rms = np.sqrt(sum(_stack(data, runs, f"mu_err_{a}_arcmin", t) ** 2
                      for a in AXES).mean(axis=0))
    final = rms[t >= t[0] + 0.9 * (t[-1] - t[0])].mean()
    above = np.flatnonzero(rms > factor * final)
    return float(t[0] if not len(above) else t[min(above[-1] + 1, len(t) - 1)])


def _primary(ok):
    """The factor whose values become curves: flexure handling or scheme, if varying."""
    vary = varying(ok)
    for f in ("flexure_handling", "scheme"):
        if f in vary:
            return f
    return vary[0] if vary else None


def _curve_values(ok, factor):
    values = list(pd.unique(ok[factor]))
    if factor == "scheme":
        values = sorted(values, key=lambda s: KEY_SCHEMES.index(s) if s in KEY_SCHEMES else 99)
    return values[:MAX_CURVES]


def _envelope_figure(data, runs, primary, title):
    panels = []
    values = _curve_values(runs, primary) if primary else [None]
    t = common_time(data, runs)
    for a in AXES:
        curves = []
        for v in values:
            sel = runs if v is None else runs[runs[primary] == v]
            Y = _stack(data, sel, f"mu_err_{a}_arcmin", t)
            S = _stack(data, sel, f"sigma_mu_{a}_arcmin", t)
            curves.append(("all" if v is None else _value_text(primary, v), Y, S))
        panels.append({"ylabel": f"μ{a} error [arcmin]", "curves": curves})
    return Figure(f"Mounting-misalignment error vs time: {title}",
                  figures.envelopes(f"μ error: {title}", t, panels),
                  "Thin lines: seeds; shaded: mean ± 3σ of the error across seeds; dashed: the "
                  "filter's own ± 3σ (mean over seeds). The y axis is scaled to the part "
                  "after the first 5 % of the record.")


def _groups(ok, primary):
    """(title, runs) per combination of the other varying factors; with too many
    combinations, the reference slice split by one two-valued factor at most."""
    others = [f for f in varying(ok) if f != primary]
    sel = ok
    if others and ok.groupby(others).ngroups > MAX_ENVELOPE_FIGURES:
        keep = [f for f in others if ok[f].nunique() <= 2][:1]
        sel, others = _slice(ok, [primary, *keep]), keep
    if not others:
        return [("reference conditions" if sel is not ok else "all runs", sel)]
    out = []
    for key, runs in sel.groupby(others, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        out.append((", ".join(_value_text(f, v) for f, v in zip(others, key)), runs))
    return out


def _history_section(data, ok):
    primary = _primary(ok)
    items = [_envelope_figure(data, runs, primary, title) for title, runs in _groups(ok, primary)]
    items.append(_norm_figure(data, ok, primary))
    return Section("Error histories", [], items)


def _norm_figure(data, ok, primary):
    """RMS |mu error| and mean sigma norm vs time, every primary value, per secondary."""
    others = [f for f in varying(ok) if f != primary]
    second = min(others, key=lambda f: ok[f].nunique()) if others else None
    base = _slice(ok, [primary, second])
    panels = []
    for sv, runs in (base.groupby(second, sort=False) if second else [(None, base)]):
        curves = []
        for v in (pd.unique(runs[primary]) if primary else [None]):
            sel = runs if v is None else runs[runs[primary] == v]
            t = common_time(data, sel)
            E2 = sum(_stack(data, sel, f"mu_err_{a}_arcmin", t) ** 2 for a in AXES)
            S2 = sum(_stack(data, sel, f"sigma_mu_{a}_arcmin", t) ** 2 for a in AXES)
            curves.append(("all" if v is None else _value_text(primary, v), t,
                           np.sqrt(E2.mean(axis=0)), np.sqrt(S2).mean(axis=0)))
        panels.append({"title": _value_text(second, sv) if second else "all runs",
                       "ylabel": "|μ error| [arcmin]", "curves": curves,
                       "lines": {"1 mrad": MRAD_ARCMIN, "1 arcmin": 1.0}})
    return Figure("Convergence of every configuration", figures.log_norms(
        "Mounting misalignment: RMS over seeds of |μ error| (solid) and mean filter |σ| (dashed)",
        panels), "Log scale; grey lines: 1 mrad and 1 arcmin. Other factors at their "
                 "reference values.")


# --- tables ---------------------------------------------------------------------------

def _results_section(data, ok):
    items = _summary_tables(summary(data, ok))
    cols = {"mu_err_norm_arcmin": "|μ error| [arcmin]", "t_1mrad_err_s": "t to 1 mrad [s]"}
    items.append(Table("Final |μ error| and time to 1 mrad (error-based) across seeds; seeds "
                       "that never get there are left out of the time statistics (n counts "
                       "the rest)", stats_table(ok, "configuration", cols)))
    return Section("Final errors and convergence times", [], items + _pivots(ok))


def _pivots(ok):
    """Configuration x secondary-factor tables of RMS error and median time."""
    vary = varying(ok)
    if len(vary) < 2:
        return []
    col = "scenario" if "scenario" in vary else min(vary[1:], key=lambda f: ok[f].nunique())
    rows = [f for f in vary if f != col]
    ok = ok.assign(row=label_runs(ok, rows))
    out = []
    for title, fn in (("RMS final |μ error| [arcmin]", lambda g: _rms(g["mu_err_norm_arcmin"])),
                      ("median time to 1 mrad, error [s] (inf: never)",
                       lambda g: np.median(_inf_nan(g["t_1mrad_err_s"]))),
                      ("mean final σ of μz (heading axis) [arcmin]",
                       lambda g: g["sigma_mu_z_arcmin"].mean())):
        table = ok.groupby(["row", col], sort=False).apply(fn, include_groups=False).unstack(col)
        table = table.reindex(index=pd.unique(ok["row"]), columns=pd.unique(ok[col]))
        table.columns = [_value_text(col, c) for c in table.columns]
        out.append(Table(f"{title}: {' x '.join(rows)} against {col}",
                         formatted(table.reset_index().rename(columns={"row": "configuration"}))))
    return out


# --- conclusions ----------------------------------------------------------------------

def _scheme_stats(data, ok):
    """Per scheme (reference slice): RMS |error|, settling time, error ratio strong/none."""
    base = _slice(ok, ["scheme"])
    out = {}
    for s, g in base.groupby("scheme", sort=False):
        out[s] = {"err": _rms(g["mu_err_norm_arcmin"]), "t": settling_time(data, g),
                  "vib": np.nan}
    if "vibration" in varying(ok) and {"none", "strong"} <= set(ok["vibration"]):
        vib = _slice(ok, ["scheme", "vibration"])
        for s in out:
            e = {v: _rms(vib.loc[(vib["scheme"] == s) & (vib["vibration"] == v),
                                 "mu_err_norm_arcmin"]) for v in ("none", "strong")}
            out[s]["vib"] = e["strong"] / e["none"]
    return out


def _rank(stats, key, scheme):
    """Rank of a scheme (1 = smallest; ties share their mean rank) and the number of schemes."""
    ranks = pd.Series({k: v[key] for k, v in stats.items()}).rank(method="average")
    return float(ranks[scheme]), len(ranks)


def _rank_text(st, key, s):
    r, n = _rank(st, key, s)
    value = (f"settling time {st[s]['t']:.3g} s" if key == "t"
             else f"RMS |error| {st[s]['err']:.3g} arcmin")
    return f"{value}, rank {r:g} of {n}"


def _fast(st, s):
    r, n = _rank(st, "t", s)
    return r <= (n + 1) / 2, _rank_text(st, "t", s)


def _slow(st, s):
    r, n = _rank(st, "t", s)
    return r > (n + 1) / 2, _rank_text(st, "t", s)


def _accurate(st, s):
    r, n = _rank(st, "err", s)
    return r <= (n + 1) / 2, _rank_text(st, "err", s)


def _medium(st, s):
    r, n = _rank(st, "err", s)
    return n / 3 < r <= 2 * n / 3, _rank_text(st, "err", s)


def _slowest(st, s):
    return st[s]["t"] == max(v["t"] for v in st.values()), _rank_text(st, "t", s)


def _least_accurate(st, s):
    return st[s]["err"] == max(v["err"] for v in st.values()), _rank_text(st, "err", s)


def _vibration_hurts(st, s):
    ref = st.get("velocity", {}).get("vib", np.nan)
    ok = st[s]["vib"] > VIBRATION_RATIO and st[s]["vib"] > ref
    return ok, (f"RMS |error| strong / no vibration {st[s]['vib']:.3g} (velocity matching: "
                f"{ref:.3g}; needs > {VIBRATION_RATIO:g} and above velocity's)")


def _best_overall(st, s):
    score = {k: _rank(st, "err", k)[0] + _rank(st, "t", k)[0] for k in st}
    best = min(score.values())
    return score[s] == best, (f"error rank + time rank = {score[s]:g} (best {best:g}: "
                              f"{', '.join(k for k, v in score.items() if v == best)})")


#: The notes' claims (7.4.2): scheme, claim, test, rule; tests take the scheme statistics.
CLAIMS = (
    ("angular-rate", "fast", _fast, "time rank in the faster half"),
    ("angular-rate", "hurt by vibration", _vibration_hurts, "error ratio strong/none"),
    ("velocity", "accurate", _accurate, "error rank in the better half"),
    ("velocity", "slow", _slow, "time rank in the slower half"),
    ("position", "slowest", _slowest, "last in time (ties count)"),
    ("position", "least accurate", _least_accurate, "largest error"),
    ("attitude", "fast", _fast, "time rank in the faster half"),
    ("attitude", "medium accuracy", _medium, "error rank in the middle third"),
    ("attitude-matrix", "accurate", _accurate, "error rank in the better half"),
    ("attitude-matrix", "vibration-sensitive", _vibration_hurts, "error ratio strong/none"),
    ("velocity+attitude", "best overall", _best_overall, "smallest error rank + time rank"),
)


def claim_verdicts(data, ok):
    """The notes' claims judged on the campaign's data (schemes it holds only; none
    with fewer than :data:`MIN_CLAIM_SCHEMES` schemes).

    Returns
    -------
    DataFrame
        scheme, claim, rule, numbers, verdict ('supported' / 'not supported').
    """
    if "scheme" not in varying(ok) or ok["scheme"].nunique() < MIN_CLAIM_SCHEMES:
        return pd.DataFrame()
    st = _scheme_stats(data, ok)
    rows = []
    for scheme, claim, test, rule in CLAIMS:
        if scheme not in st or (test is _vibration_hurts and not np.isfinite(st[scheme]["vib"])):
            continue
        passed, numbers = test(st, scheme)
        rows.append((scheme, claim, rule, numbers, "supported" if passed else "not supported"))
    return pd.DataFrame(rows, columns=["scheme", "claim (notes 7.4.2)", "rule", "numbers",
                                       "verdict"])


def _scheme_sentences(data, ok):
    if "scheme" not in varying(ok):
        return []
    st = _scheme_stats(data, ok)
    by_err = sorted(st, key=lambda s: st[s]["err"])
    by_t = sorted(st, key=lambda s: st[s]["t"])
    best, worst = by_err[0], by_err[-1]
    ref = ", ".join(_value_text(f, reference(ok, f)) for f in varying(ok) if f != "scheme")
    out = [f"Reference conditions ({ref or 'all runs'}): {best} is the most accurate scheme "
           f"({st[best]['err']:.3g} arcmin RMS final |μ error|), {by_err[1]} next "
           f"({st[by_err[1]]['err']:.3g} arcmin); {worst} is the least accurate "
           f"({st[worst]['err']:.3g} arcmin, {st[worst]['err'] / st[best]['err']:.3g} times "
           f"{best}'s). Fastest to settle (RMS |μ error| below {SETTLE_FACTOR:g} times its final "
           f"level for good): {by_t[0]} ({st[by_t[0]]['t']:.3g} s), slowest: {by_t[-1]} "
           f"({st[by_t[-1]]['t']:.3g} s)."]
    if "vibration" in varying(ok) and np.isfinite(st[best]["vib"]):
        order = sorted(st, key=lambda s: -st[s]["vib"])
        half = (len(order) + 1) // 2
        ratios = lambda names: ", ".join(f"{s} ({st[s]['vib']:.3g} times)"  # noqa: E731
                                         for s in names)
        out.append("Strong against no vibration, the RMS |μ error| grows most for "
                   + ratios(order[:min(half, 3)]) + " and least for "
                   + ratios(order[max(half, len(order) - 3):]) + ".")
    return out


def _honesty_sentence(ok):
    share = {name: _within3(g) for name, g in ok.groupby("configuration", sort=False)}
    bad = [k for k, v in share.items() if v < 0.9]
    text = (f"Filter honesty: {100 * _within3(ok):.3g} % of all final axis errors lie inside "
            f"the filter's ± 3σ (99.7 % for an honest Gaussian filter).")
    if bad:
        text += (f" {len(bad)} of {len(share)} configurations have less than 90 % inside: "
                 + "; ".join(f"{k} ({100 * share[k]:.3g} %)" for k in bad[:6])
                 + ("; ..." if len(bad) > 6 else "") + ".")
    return text


def _motion_sentences(ok):
    if "scenario" not in varying(ok):
        return []
    base = _slice(ok, ["scenario", "scheme"])
    out = []
    for scheme, g in base.groupby("scheme", sort=False):
        err = {sc: _rms(h["mu_err_norm_arcmin"]) for sc, h in g.groupby("scenario", sort=False)}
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
        sig = {a: g[f"sigma_mu_{a}_arcmin"].mean() for a in AXES}
        worst = max(sig, key=sig.get)
        inside = np.mean(np.abs(g[f"nerr_{worst}"]) <= 3.0)
        parts.append(f"{scheme}: μ{worst} σ {sig[worst]:.3g} arcmin "
                     f"({100 * sig[worst] / prior:.3g} % of the prior), RMS error "
                     f"{_rms(g[f'mu_err_{worst}_arcmin']):.3g} arcmin, "
                     f"{100 * inside:.3g} % of seeds inside ± 3σ")
    return ("Level flight, the least observable μ axis of each scheme (prior σ "
            f"{prior:g} arcmin): " + "; ".join(parts) + ".")


def _period_sentences(ok):
    if "filter_period_s" not in varying(ok):
        return []
    out = []
    base = _slice(ok, ["filter_period_s", "scheme", "measurement"])
    for (scheme, meas), g in base.groupby(["scheme", "measurement"], sort=False):
        err = g.groupby("filter_period_s")["mu_err_norm_arcmin"].apply(_rms)
        out.append(f"{scheme}, {_value_text('measurement', meas)}: RMS |μ error| from "
                   f"{err.min():.3g} arcmin (T = {err.idxmin():g} s) to {err.max():.3g} arcmin "
                   f"(T = {err.idxmax():g} s).")
    return out


def _flexure_sentences(ok):
    if "flexure" not in varying(ok):
        return []
    out = []
    for (level, handling), g in ok.groupby(["flexure", "flexure_handling"], sort=False):
        out.append(f"{level} flexure, {_value_text('flexure_handling', handling)}: RMS |μ error| "
                   f"{_rms(g['mu_err_norm_arcmin']):.3g} arcmin, {100 * _within3(g):.3g} % of "
                   f"axis errors inside ± 3σ, mean NEES {g['nees_mu'].mean():.3g}.")
    return out


def _claims_section(data, ok):
    table = claim_verdicts(data, ok)
    if not len(table):
        return None
    n = int((table["verdict"] == "supported").sum())
    return Section("The notes' claims on matching schemes", [
        f"{n} of {len(table)} claims are supported by this campaign's data. Speed is the "
        f"settling time: the first time after which the RMS over seeds of |μ error| stays below "
        f"{SETTLE_FACTOR:g} times its level over the last tenth of the record; accuracy is the "
        "RMS over seeds of the final |μ error|; both under the reference conditions; ranks "
        "1 = best, ties share their mean rank. Vibration sensitivity compares strong with no "
        "vibration."], [Table("Claims and verdicts", table)])


# --- filter period and flexure sections -----------------------------------------------

def _beat_lines(data, ok):
    """Filter periods that are multiples of half the wing-rock period, as vlines."""
    info = _info(data, ok)
    if info["scenario"]["manoeuvre"] != "wing-rock":
        return []
    f = info["wing_rock"]["frequency_hz"]
    periods = sorted(pd.unique(ok["filter_period_s"]))
    return [(k / (2 * f), f"{k}/(2f), f = {f:g} Hz") for k in (1, 2, 3, 4)
            if periods[0] <= k / (2 * f) <= periods[-1]]


def _period_section(data, ok):
    if "filter_period_s" not in varying(ok):
        return None
    base = _slice(ok, ["filter_period_s", "scheme", "measurement"])
    key = [f for f in ("scheme", "measurement") if f in varying(base)]
    s_curves, t_curves, e_curves = [], [], []
    for name, g in (base.groupby(key, sort=False) if key else [("all", base)]):
        per = g.groupby("filter_period_s")
        name = name if isinstance(name, tuple) else (name,)
        label = ", ".join(_value_text(f, v) for f, v in zip(key, name)) or "all runs"
        x = np.array(list(per.groups))
        s_curves.append((label, x, [settling_time(data, h) for _, h in per]))
        t_curves.append((label, x, per["t_1mrad_err_s"].apply(
            lambda v: np.median(_inf_nan(v))).to_numpy()))
        e_curves.append((label, x, per["mu_err_norm_arcmin"].apply(_rms).to_numpy()))
    vlines = _beat_lines(data, base)
    fig = figures.versus("Convergence time and final error vs filter period", [
        {"ylabel": "settling time [s]", "curves": s_curves, "vlines": vlines},
        {"ylabel": "median time to 1 mrad [s]", "curves": t_curves, "vlines": vlines},
        {"ylabel": "RMS final |μ error| [arcmin]", "curves": e_curves, "vlines": vlines,
         "log": True}], "filter period [s]", xlog=True)
    items = [Figure("Convergence time vs filter period", fig,
                    f"Settling time: after which the RMS |μ error| over seeds stays below "
                    f"{SETTLE_FACTOR:g} times its final level. Time to 1 mrad: median over seeds "
                    "of the time after which every μ axis's error stays within 1 mrad (x along "
                    "the top edge, one row per curve: the median seed never gets there). "
                    "Dotted: periods that are multiples of half the wing-rock period, where the "
                    "sampled attitude repeats its phase.")]
    items += _beat_figure(data, base, vlines)
    return Section("Filter period", _period_sentences(ok), items)


def _beat_figure(data, base, vlines):
    """Error histories at the worst beat period against neighbouring periods."""
    if not vlines:
        return []
    beat = vlines[0][0]
    near = base[np.isclose(base["filter_period_s"], beat)]
    worst = near.groupby(["scheme", "measurement"])["mu_err_norm_arcmin"].apply(_rms).idxmax()
    runs = base[(base["scheme"] == worst[0]) & (base["measurement"] == worst[1])]
    periods = sorted(pd.unique(runs["filter_period_s"]))
    i = int(np.argmin(np.abs(np.array(periods) - beat)))
    chosen = sorted({periods[0], periods[max(i - 1, 0)], periods[i],
                     periods[min(i + 1, len(periods) - 1)]})
    runs = runs[runs["filter_period_s"].isin(chosen)]
    return [_envelope_figure(data, runs, "filter_period_s",
                             f"{worst[0]}, {_value_text('measurement', worst[1])}, periods "
                             f"around the beat period {beat:g} s")]


def flexure_floor(sigma_arcmin, tau_s, duration_s):
    """Error floor of mu under dynamic flexure [arcmin]: the std of the flexure angle's
    mean over the record, ``sigma sqrt(min(1, 4 / (beta T)))``, ``beta = 2.146 / tau``."""
    beta = BETA_PER_TAU / np.asarray(tau_s, dtype=float)
    return np.asarray(sigma_arcmin, dtype=float) * np.sqrt(np.minimum(1.0, 4.0 / (beta *
                                                                                  duration_s)))


def _flexure_section(data, ok):
    if "flexure" not in varying(ok):
        return None
    rows = []
    for name, g in ok.groupby("configuration", sort=False):
        f = _info(data, g)["flexure"]
        floor = flexure_floor(f["sigma_arcmin"], f["tau_s"], g["duration_s"].iloc[0])
        row = {"configuration": name}
        for i, a in enumerate(AXES):
            row[f"floor\nμ{a}"] = floor[i]
            row[f"RMS err\nμ{a}"] = _rms(g[f"mu_err_{a}_arcmin"])
            row[f"mean σ\nμ{a}"] = g[f"sigma_mu_{a}_arcmin"].mean()
        row["|err| ≤ 3σ\n[%]"] = 100 * _within3(g)
        rows.append(row)
    table = Table("Flexure floor, error and filter sigma [arcmin]", formatted(pd.DataFrame(rows)),
                  "Floor: std of the dynamic flexure angle's mean over the record, "
                  "σ·sqrt(min(1, 4/(βT))), β = 2.146/τ: over a record a few τ long only μ plus "
                  "the mean flexure is observable, so no filter gets below it.")
    return Section("Flexure", _flexure_sentences(ok), [table])


def transfer_sections(data):
    """Report sections of a ``transfer`` campaign."""
    ok = data.ok
    if not len(ok):
        return []
    ok = ok.assign(configuration=label_runs(ok, varying(ok)))
    conclusions = (_scheme_sentences(data, ok) + _motion_sentences(ok) + [_honesty_sentence(ok)])
    sections = [Section(f"{data.spec['name']}: conclusions", conclusions)]
    claims = _claims_section(data, ok)
    sections += [s for s in (claims, _setup_section(data, ok), _results_section(data, ok),
                             _period_section(data, ok), _flexure_section(data, ok)) if s]
    return sections + [_history_section(data, ok)]
