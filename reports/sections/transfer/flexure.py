"""The flexure study (course notes 7.4.6): μ accuracy against the dynamic flexure's std σ and
correlation time τ, per flexure handling, against the floor the record's mean flexure sets.

A configuration is one flexure (preset, σ scale, τ) and handling; its σ and τ are read from
what the runs flew (their ``info``). Every number carries its 95 % interval
(:mod:`reports.stats`); handlings are compared paired by ``seed_index``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from reports.document import Figure, Section, Table
from reports.figures import COLORS
from reports.sections.transfer.common import history, run_info, value_text, varying
from reports.sections.transfer.master import INSIDE_3SIGMA, coverage_verdict
from reports.sections.transfer.period import (ci_curve, log_x_axis, panel_row, time_panel,
                                              transfer_campaign)
from reports.stats import Estimate, median_ci, paired, proportion_ci, ratio_ci, rms_ci, verdict
from reports.tables import formatted
from sinsalign.convergence import time_within
from sinsalign.gauss_markov import BETA_PER_TAU
from testbed.campaigns.storage import MU_AXES

__all__ = ["FLOOR_MULTIPLE", "HANDLINGS", "flexure_findings", "flexure_floor",
           "flexure_section", "flexure_table"]

#: The time to accuracy of this study: |μ error| reaches and stays within this many floors.
FLOOR_MULTIPLE = 2.0
#: Flexure handlings in display order.
HANDLINGS = ("none", "noise", "states")
#: The grouping of runs into configurations (missing sweep columns: the presets' values).
CONFIG = ("flexure", "flexure_handling", "flexure_sigma_scale", "flexure_tau_s")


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


def _time_to_floor(data, runs, level_arcmin):
    """Per run the time [s] after which |μ error| stays within ``level_arcmin`` (NaN: not
    within the record)."""
    out = []
    for run_id in runs["run_id"]:
        h = history(data, run_id)
        err = np.sqrt(sum(h[f"mu_err_{a}_arcmin"].to_numpy() ** 2 for a in MU_AXES))
        out.append(time_within(h["t_s"].to_numpy(), err <= level_arcmin))
    return np.array(out, dtype=float)


def flexure_table(data, ok):
    """Per configuration: the flown flexure, its floor and the statistics over the seeds.

    Returns
    -------
    DataFrame
        One row per configuration: ``flexure, flexure_handling, sigma_arcmin`` (|σ|, the norm
        of the per-axis std), ``tau_s`` (largest axis), ``floor_arcmin`` (norm of the per-axis
        floors), ``seeds``; Estimates ``err`` (RMS final |μ error|), ``inside3`` (share of
        axis errors inside ±3σ), ``t_floor`` (median time to :data:`FLOOR_MULTIPLE` floors;
        rigid: none), ``t_1mrad``; and ``runs`` (the rows of ``ok``).
    """
    keys = [c for c in CONFIG if c in ok]
    rows = []
    for _, g in ok.groupby(keys, sort=False, dropna=False):
        f = run_info(data, g)["flexure"]
        floor = float(np.linalg.norm(flexure_floor(f["sigma_arcmin"], f["tau_s"],
                                                   g["duration_s"].iloc[0])))
        nerr = np.concatenate([g[f"nerr_{a}"].to_numpy(dtype=float) for a in MU_AXES])
        t_floor = (median_ci(_time_to_floor(data, g, FLOOR_MULTIPLE * floor)) if floor > 0
                   else Estimate(np.nan, np.nan, np.nan, 0))
        rows.append({"flexure": g["flexure"].iloc[0],
                     "flexure_handling": g["flexure_handling"].iloc[0],
                     "sigma_arcmin": float(np.linalg.norm(f["sigma_arcmin"])),
                     "tau_s": float(max(f["tau_s"])), "floor_arcmin": floor, "seeds": len(g),
                     "err": rms_ci(g["mu_err_norm_arcmin"]),
                     "inside3": proportion_ci(np.abs(nerr) <= 3.0), "t_floor": t_floor,
                     "t_1mrad": median_ci(g["t_1mrad_err_s"]), "runs": g})
    return pd.DataFrame(rows)


def _panels(flexed):
    """One panel per correlation time: the figure and [(axis, configurations at that τ)]."""
    taus = sorted(pd.unique(flexed["tau_s"]))
    fig, axes = panel_row(len(taus))
    for ax, tau in zip(axes, taus):
        log_x_axis(ax, sorted(pd.unique(flexed["sigma_arcmin"])),
                   "|σ| of the dynamic flexure [arcmin]", f"τ = {tau:g} s")
    return fig, [(ax, flexed[np.isclose(flexed["tau_s"], tau)]) for ax, tau in zip(axes, taus)]


def _finish(fig, ylabel):
    fig.axes[0].set_ylabel(ylabel)
    fig.axes[0].legend(fontsize=6.5)
    fig.tight_layout()
    return fig


def _handling_curves(ax, g, column, top=None):
    for i, h in enumerate(HANDLINGS):
        c = g[g["flexure_handling"] == h].sort_values("sigma_arcmin")
        if len(c):
            ci_curve(ax, c["sigma_arcmin"], c[column], COLORS[i],
                     value_text("flexure_handling", h), shift=1.03 ** i, top=top)


def _accuracy_figure(flexed, rigid):
    fig, panels = _panels(flexed)
    for ax, g in panels:
        _handling_curves(ax, g, "err")
        floor = g.drop_duplicates("sigma_arcmin").sort_values("sigma_arcmin")
        ax.plot(floor["sigma_arcmin"], floor["floor_arcmin"], "k--", lw=1.0,
                label="floor of the mean flexure")
        if rigid is not None:
            ax.axhspan(rigid.lo, rigid.hi, color="0.85", zorder=0, label="rigid wing (95 % CI)")
        ax.set_yscale("log")
    return Figure("Accuracy against the flexure's σ and τ",
                  _finish(fig, "RMS final |μ error| [arcmin]"),
                  "RMS over the seeds of the final |μ error| with its 95 % interval (chi-square) "
                  "per flexure handling, one panel per correlation time τ. Dashed: the floor, "
                  "the norm of the per-axis std of the flexure's mean over the record, "
                  f"σ·sqrt(min(1, 4/(βT))), β = {BETA_PER_TAU:g}/τ. Grey: the rigid wing.")


def _coverage_figure(flexed):
    fig, panels = _panels(flexed)
    for ax, g in panels:
        _handling_curves(ax, g, "inside3")
        ax.axhline(INSIDE_3SIGMA, color="k", lw=0.8, ls="--", label="Gaussian: 99.7 %")
        ax.set_ylim(0.0, 1.05)
    return Figure("Does the filter's σ cover its error?",
                  _finish(fig, "share of axis errors inside ±3σ"),
                  "Share of the final μ axis errors inside the filter's ±3σ, with its 95 % "
                  "Clopper-Pearson interval (the axes counted as independent draws). An honest "
                  "filter keeps 99.7 % inside.")


def _time_figure(flexed, record_s):
    fig, panels = _panels(flexed)
    for ax, g in panels:
        time_panel(ax, record_s, ax.get_title())
        _handling_curves(ax, g, "t_floor", top=record_s)
    return Figure(f"Time to {FLOOR_MULTIPLE:g} times the floor",
                  _finish(fig, f"median time to {FLOOR_MULTIPLE:g}x the floor [s]"),
                  f"Median over the seeds of the time after which |μ error| stays within "
                  f"{FLOOR_MULTIPLE:g} times the floor, with its distribution-free 95 % "
                  "interval. Grey band: not within the record (open triangles: the median run "
                  "never got there; bars into the band: the interval is open upwards).")


def _share_text(e):
    return (f"{100 * e.value:.3g} % (95 % CI {100 * e.lo:.3g} to {100 * e.hi:.3g} %) -- 99.7 % "
            f"{coverage_verdict(e)}")


def _sweep_sentences(flexed):
    """Per correlation time, at the sweep's largest |σ|: accuracy per handling against the
    floor with the paired verdicts, coverage, and the time to :data:`FLOOR_MULTIPLE` floors."""
    acc, cover, times = [], [], []
    for tau, g in flexed.groupby("tau_s"):
        top = g[np.isclose(g["sigma_arcmin"], g["sigma_arcmin"].max())]
        floor = top["floor_arcmin"].iloc[0]
        by = {r["flexure_handling"]: r for _, r in top.iterrows()}
        order = [h for h in HANDLINGS if h in by]
        name = {h: value_text("flexure_handling", h).replace("flexure ", "") for h in order}
        errs = "; ".join(f"{name[h]} {by[h]['err'].text('′')}" for h in order)
        runs = pd.concat([by[h]["runs"] for h in order])
        pairs = [f"{name[a]} against {name[b]} {est.text()} ({verdict(est, 'below')})"
                 for a, b in (("noise", "none"), ("states", "none"), ("states", "noise"))
                 if a in by and b in by
                 for est in [ratio_ci(*paired(runs, "flexure_handling", a, b,
                                              "mu_err_norm_arcmin"))]]
        acc.append(f"τ = {tau:g} s (floor {floor:.3g}′): RMS final |μ error| {errs}"
                   + (f"; paired ratios, claim 'more accurate': {'; '.join(pairs)}" if pairs
                      else ""))
        cover.append(f"τ = {tau:g} s: " + "; ".join(f"{name[h]} {_share_text(by[h]['inside3'])}"
                                                    for h in order))
        times.append(f"τ = {tau:g} s: " + "; ".join(f"{name[h]} {by[h]['t_floor'].text('s')}"
                                                    for h in order))
    sigma = flexed["sigma_arcmin"].max()
    return [f"Accuracy at the largest flexure swept, |σ| = {sigma:.3g}′: " + ". ".join(acc) + ".",
            "Share of the axis errors inside ±3σ there: " + ". ".join(cover) + ".",
            f"Median time to {FLOOR_MULTIPLE:g} times the floor there: " + ". ".join(times) + "."]


def flexure_findings(campaigns):
    """Findings of the flexure study: a ``Section(kind="findings")``, or None when no campaign
    varies the flexure."""
    data, ok = transfer_campaign(campaigns, "flexure")
    if data is None:
        data, ok = transfer_campaign(campaigns, "flexure_sigma_scale")
    if data is None:
        return None
    table = flexure_table(data, ok)
    record_s = float(ok["duration_s"].max())
    flexed = table[table["floor_arcmin"] > 0]
    rigid_rows = table[table["floor_arcmin"] == 0]
    rigid = rigid_rows["err"].iloc[0] if len(rigid_rows) == 1 else None
    paragraphs = [
        "Question (course notes 7.4.6): how much does the wing's dynamic flexure limit the "
        "accuracy of the mounting misalignment μ, and does modelling it -- as measurement "
        "noise or as filter states -- bring the error down to the floor the record's mean "
        "flexure sets and keep the filter's σ honest?",
        f"Setup: {ok['seed_index'].nunique()} seeds per configuration, {record_s:g} s wing-rock "
        f"records, {', '.join(sorted(set(ok['scheme'])))} matching; flexure |σ| "
        f"{flexed['sigma_arcmin'].min():.3g} to {flexed['sigma_arcmin'].max():.3g}′, τ "
        f"{flexed['tau_s'].min():g} to {flexed['tau_s'].max():g} s. Time to accuracy here: "
        f"|μ error| within {FLOOR_MULTIPLE:g} times the floor."]
    if rigid is not None:
        paragraphs.append(f"Rigid wing (the reference): RMS final |μ error| {rigid.text('′')}.")
    if len(flexed):
        paragraphs += _sweep_sentences(flexed)
    items = [_accuracy_figure(flexed, rigid), _coverage_figure(flexed),
             _time_figure(flexed, record_s)] if len(flexed) else []
    return Section("Findings: flexure", paragraphs, items, kind="findings")


def flexure_section(data, ok):
    """Appendix of the flexure study: the per-configuration table (the whole index beside it);
    None unless the flexure varies."""
    if "flexure" not in varying(ok) and not ("flexure_sigma_scale" in ok and
                                            ok["flexure_sigma_scale"].nunique() > 1):
        return None
    table = flexure_table(data, ok).drop(columns="runs")
    for col, unit in (("err", "′"), ("inside3", ""), ("t_floor", "s"), ("t_1mrad", "s")):
        table[col] = table[col].map(lambda e, u=unit: e.text(u))
    shown = formatted(table.rename(columns={
        "flexure_handling": "handling", "sigma_arcmin": "|σ| [′]", "tau_s": "τ [s]",
        "floor_arcmin": "floor [′]", "err": "RMS final |μ error|",
        "inside3": "share inside ±3σ", "t_floor": f"median time to {FLOOR_MULTIPLE:g} floors",
        "t_1mrad": "median time to 1 mrad"}))
    return Section("Appendix: flexure per configuration", [], [Table(
        "Flexure: floor, accuracy, coverage and times per configuration", shown,
        "Floor: norm of the per-axis std of the flexure angle's mean over the record, "
        f"σ·sqrt(min(1, 4/(βT))), β = {BETA_PER_TAU:g}/τ: over a record a few τ long only μ "
        "plus the mean flexure is observable, so no filter gets below it.", data=ok)],
        kind="appendix")
