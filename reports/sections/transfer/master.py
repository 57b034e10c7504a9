"""The master-error study: does the filter's σ of μ cover its error on long records?

For each master grade, each model of the master INS's error
(:class:`~testbed.campaigns.kinds.TransferParams` ``master_error``: ``own`` Gauss-Markov
states of the run's own master statistics, ``white`` the former white-noise model,
``white-own`` that model told the master's statistics) and each check time (a tenth, half and
all of the record: 60, 300 and 600 s of a 600 s record), two tests of honesty with their 95 %
intervals (:mod:`reports.stats`): the share of μ axis errors inside ±3σ (Clopper-Pearson;
an honest filter keeps 99.7 % inside) and the mean NEES ``e^T P_mu^-1 e`` over the seeds
divided by its expected 3 (chi-square interval; within 1.5x either way counts as honest).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from reports.document import Figure, Section, Table
from reports.figures import COLORS, thin_line
from reports.sections.transfer.common import common_time, history, stack, value_text
from reports.sections.transfer.period import (ci_curve, log_x_axis, panel_row,
                                              transfer_campaign)
from reports.stats import NEAR, Estimate, paired, proportion_ci, ratio_ci, rms_ci, verdict
from testbed.campaigns.storage import MU_AXES

__all__ = ["CHECK_FRACTIONS", "INSIDE_3SIGMA", "check_rows", "coverage_verdict",
           "master_findings", "master_error_section", "master_table", "nees_ratio"]

#: Check times as fractions of the record (60, 300, 600 s of a 600 s record).
CHECK_FRACTIONS = (0.1, 0.5, 1.0)
#: Share of a Gaussian error inside ±3σ.
INSIDE_3SIGMA = 0.9973
#: Models in display order, with what they are.
MODELS = {"own": "Gauss-Markov states of the run's own master statistics",
          "white-own": "white noise told those statistics",
          "white": "the former white noise, 0.5′ / 0.02 m/s / 1 m"}


def check_rows(data, runs, t_s):
    """Each run's history row nearest ``t_s`` [s], with its ``seed_index`` (runs shorter
    than ``t_s`` are left out).

    Returns
    -------
    DataFrame
        One row per run: ``seed_index``, ``t_s``, ``mu_err_*_arcmin``, ``sigma_mu_*_arcmin``,
        ``nees_mu``.
    """
    rows = []
    for run_id, seed in zip(runs["run_id"], runs["seed_index"]):
        h = history(data, run_id)
        if h["t_s"].iloc[-1] < t_s - 1e-6:
            continue
        row = h.iloc[int(np.argmin(np.abs(h["t_s"].to_numpy() - t_s)))].copy()
        row["seed_index"] = seed
        rows.append(row)
    return pd.DataFrame(rows)


def nees_ratio(nees):
    """Mean NEES over seeds divided by its expected 3, with its 95 % chi-square interval.

    Each seed's NEES is the sum of three squared whitened errors (chi-square with 3 degrees
    of freedom times the ratio for a filter whose P is off by a scale), so it enters
    :func:`reports.stats.rms_ci` as three values ``sqrt(NEES / 3)``: their mean square is the
    ratio and the interval has the exact 3 degrees of freedom per seed.

    Parameters
    ----------
    nees : array_like, shape (n,)
        NEES of μ per seed [-].
    """
    r = rms_ci(np.repeat(np.sqrt(np.asarray(nees, dtype=float) / 3.0), 3))
    return Estimate(r.value ** 2, r.lo ** 2, r.hi ** 2, r.n // 3)


def coverage_verdict(share):
    """"refuted" when the whole interval of the share inside ±3σ lies below 99.7 % (the filter
    claims more than it knows), else "not refuted"."""
    return "refuted" if share.hi < INSIDE_3SIGMA else "not refuted"


def master_table(data, ok):
    """Per master grade, model and check time: coverage and NEES Estimates.

    Returns
    -------
    DataFrame
        Columns ``master_grade, master_error, t_s, seeds, inside3, nees`` (Estimates:
        share of axis errors inside ±3σ, mean NEES / 3) and ``rows`` (:func:`check_rows`).
    """
    record_s = float(ok["duration_s"].max())
    out = []
    for (grade, model), g in ok.groupby(["master_grade", "master_error"], sort=False):
        for frac in CHECK_FRACTIONS:
            rows = check_rows(data, g, frac * record_s)
            if not len(rows):
                continue
            err = rows[[f"mu_err_{a}_arcmin" for a in MU_AXES]].to_numpy()
            sig = rows[[f"sigma_mu_{a}_arcmin" for a in MU_AXES]].to_numpy()
            out.append({"master_grade": grade, "master_error": model, "t_s": frac * record_s,
                        "seeds": len(rows), "inside3": proportion_ci(np.abs(err) <= 3 * sig),
                        "nees": nees_ratio(rows["nees_mu"]), "rows": rows})
    return pd.DataFrame(out)


def _models(table):
    return sorted(pd.unique(table["master_error"]),
                  key=lambda m: list(MODELS).index(m) if m in MODELS else 9)


def _panel_figure(table, column, ylabel, guide):
    grades = list(pd.unique(table["master_grade"]))
    fig, axes = panel_row(len(grades))
    for ax, grade in zip(axes, grades):
        for i, m in enumerate(_models(table)):
            g = table[(table["master_grade"] == grade) & (table["master_error"] == m)]
            ci_curve(ax, g["t_s"], g[column], COLORS[i], value_text("master_error", m),
                     shift=1.04 ** i)
        guide(ax)
        log_x_axis(ax, sorted(pd.unique(table["t_s"])), "time since the start of the record [s]",
                   value_text("master_grade", grade))
    axes[0].set_ylabel(ylabel)
    axes[0].legend(fontsize=6.5)
    fig.tight_layout()
    return fig


def _history_figure(data, ok):
    """RMS over the seeds of |μ error| (solid) and of the filter's |σ_μ| (dashed) against time,
    per master-error model; one panel per master grade."""
    grades = list(pd.unique(ok["master_grade"]))
    fig, axes = panel_row(len(grades))
    for ax, grade in zip(axes, grades):
        runs = ok[ok["master_grade"] == grade]
        t = common_time(data, runs)
        for i, m in enumerate(_models(runs)):
            sel = runs[runs["master_error"] == m]
            for col, ls, label in (("mu_err", "-", value_text("master_error", m)),
                                   ("sigma_mu", "--", None)):
                sq = sum(stack(data, sel, f"{col}_{a}_arcmin", t) ** 2 for a in MU_AXES)
                ax.plot(*thin_line(t, np.sqrt(sq.mean(axis=0))), ls=ls, color=COLORS[i],
                        lw=1.1, label=label)
        ax.set_yscale("log")
        ax.set_xlabel("time since the start of the record [s]")
        ax.set_title(value_text("master_grade", grade), fontsize=9)
        ax.grid(True, which="both", alpha=0.25)
    axes[0].set_ylabel("RMS |μ error|, |σ_μ| [arcmin]")
    axes[0].legend(fontsize=6.5)
    fig.tight_layout()
    return Figure("μ error and the filter's σ against time", fig,
                  "RMS over the seeds of |μ error| (solid) and of the filter's own |σ_μ| "
                  "(dashed, same colour) per master-error model: where the error stays above "
                  "the σ the filter claims more than it knows.")


def _nees_guide(ax):
    ax.axhspan(1 / NEAR, NEAR, color="0.88", zorder=0, label=f"honest: within {NEAR:g}x")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_yscale("log")


def _coverage_guide(ax):
    ax.axhline(INSIDE_3SIGMA, color="k", lw=0.8, ls="--", label="Gaussian: 99.7 %")
    ax.set_ylim(0.0, 1.05)


def _answer(ok, table):
    out = []
    last = table[np.isclose(table["t_s"], table["t_s"].max())]
    for _, r in last.iterrows():
        out.append(f"{value_text('master_grade', r['master_grade']).capitalize()}, "
                   f"{r['master_error']} model, at {r['t_s']:g} s ({r['seeds']} seeds): "
                   f"mean NEES / 3 {r['nees'].text()} -- honest (within {NEAR:g}x): "
                   f"{verdict(r['nees'], 'near')}; {100 * r['inside3'].value:.3g} % of axis "
                   f"errors inside ±3σ (95 % CI {100 * r['inside3'].lo:.3g} to "
                   f"{100 * r['inside3'].hi:.3g} %) -- 99.7 % {coverage_verdict(r['inside3'])}.")
    for grade, g in last.groupby("master_grade", sort=False):
        models = set(g["master_error"])
        for m in ("white", "white-own"):
            if {"own", m} <= models:
                a, b = (g[g["master_error"] == x]["rows"].iloc[0].assign(master_error=x)
                        for x in (m, "own"))
                est = ratio_ci(*paired(pd.concat([a, b]), "master_error", m, "own", "nees_mu"))
                out.append(f"{value_text('master_grade', grade).capitalize()}: the {m} model's "
                           f"NEES against the own model's at {g['t_s'].iloc[0]:g} s, paired "
                           f"by seed, ratio {est.text()}: the {m} model is more over-confident "
                           f"-- {verdict(est, 'above')}.")
    return out


def master_findings(campaigns):
    """Findings of the master-error study: a ``Section(kind="findings")``, or None when no
    campaign varies the master-error model."""
    data, ok = transfer_campaign(campaigns, "master_error")
    if data is None or "nees_mu" not in history(data, ok["run_id"].iloc[0]):
        return None
    table = master_table(data, ok)
    record_s = float(ok["duration_s"].max())
    checks = ", ".join(f"{t:g}" for t in pd.unique(table["t_s"]))
    models = "; ".join(f"{m}: {MODELS[m]}" for m in _models(table) if m in MODELS)
    paragraphs = [
        "Question: on records long enough for the master INS's own errors to drift, does the "
        "filter's σ of μ still cover its error, with the master's error as Gauss-Markov "
        "states and with the former white-noise model?",
        f"Setup: {ok['seed_index'].nunique()} seeds per configuration, {record_s:g} s records "
        f"({value_text('scenario', ok['scenario'].iloc[0])}), master-error models ({models}), "
        f"checked at {checks} s. Honest: "
        f"mean NEES / 3 within {NEAR:g}x of 1 and 99.7 % of the axis errors inside ±3σ; a "
        "verdict is 'supported' or 'refuted' only when the whole 95 % interval says so."]
    paragraphs += _answer(ok, table)
    items = [Figure("Mean NEES against time", _panel_figure(
                 table, "nees", "mean NEES / 3", _nees_guide),
                 "Mean over the seeds of the NEES of μ (full 3 x 3 covariance) divided by its "
                 "expected 3, with its 95 % interval, per master-error model; one panel per "
                 "master grade. Above the grey band the filter claims more than it knows."),
             Figure("Coverage of ±3σ against time", _panel_figure(
                 table, "inside3", "share of axis errors inside ±3σ", _coverage_guide),
                 "Share of the μ axis errors inside the filter's ±3σ with its 95 % "
                 "Clopper-Pearson interval (the axes counted as independent draws)."),
             _history_figure(data, ok)]
    return Section("Findings: master-error", paragraphs, items, kind="findings")


def master_error_section(data, ok):
    """Appendix of the master-error study: coverage and NEES per grade, model and check time
    (the whole index beside it); None unless the model varies or the histories lack the
    NEES."""
    if "master_error" not in ok or ok["master_error"].nunique() < 2 or \
            "nees_mu" not in history(data, ok["run_id"].iloc[0]):
        return None
    table = master_table(data, ok)
    shown = pd.DataFrame({
        "master": table["master_grade"], "master error model": table["master_error"],
        "t [s]": table["t_s"].map(lambda t: f"{t:g}"), "seeds": table["seeds"].astype(str),
        "inside ±3σ": table["inside3"].map(Estimate.text),
        "mean NEES / 3": table["nees"].map(Estimate.text),
        "honest NEES": table["nees"].map(lambda e: verdict(e, "near"))})
    return Section("Appendix: master-error coverage per configuration", [], [Table(
        "μ coverage and NEES per master grade, master-error model and time", shown,
        "NEES with the filter's full 3 x 3 covariance of μ; 95 % intervals.", data=ok)],
        kind="appendix")
