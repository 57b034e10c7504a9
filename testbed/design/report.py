"""The design report: findings first (the best manoeuvre against the built-in wing rock, with
its confidence interval), the Pareto front, the screening's agreement with the Monte-Carlo,
and the screened candidates whole in an appendix."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from reports.document import Figure, Report, Section, Table
from testbed.design.outcome import FASTER
from testbed.design.search import rms_over_seeds

__all__ = ["design_report"]


def _pareto_figure(screened, fronts):
    fig, axes = plt.subplots(1, 2, figsize=(6.5, 3.0), sharey=True)
    fly = screened[screened["flyable"].astype(bool)]
    bad = screened[~screened["flyable"].astype(bool)]
    for ax, (cost, label) in zip(axes, (("peak_load_factor_g", "peak load factor [g]"),
                                        ("peak_roll_rate_dps", "peak roll rate [deg/s]"))):
        ax.scatter(fly[cost], fly["objective_s"], s=10, c="0.6", label="flyable")
        ax.scatter(bad[cost], bad["objective_s"], s=14, marker="x", c="tab:red",
                   label="outside the limits")
        front = fronts[cost]
        ax.step(front[cost], front["objective_s"], where="post", c="tab:blue", label="Pareto front")
        ax.set_xlabel(label)
        ax.set_yscale("log")
    axes[0].set_ylabel("screening time to target [s]")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def _convergence_figure(outcome, target):
    fig, ax = plt.subplots(figsize=(6.5, 3.0))
    for key, label, colour in (("best", "designed", "tab:blue"),
                               ("reference", "built-in wing rock", "tab:orange")):
        hist = outcome.histories.get(key)
        if not hist:
            continue
        t, rms = rms_over_seeds(hist)
        for i, style in enumerate(("-", "--", ":")):
            ax.plot(t, rms[i], style, c=colour, lw=1,
                    label=f"{label}, axis {'xyz'[i]}")
    ax.axhline(target, c="k", lw=0.8)
    ax.set_yscale("log")
    ax.set_xlabel("time since start [s]")
    ax.set_ylabel("RMS over seeds of μ error [arcmin]")
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    return fig


def _rank_figure(confirmed):
    fig, ax = plt.subplots(figsize=(4.0, 3.0))
    rows = confirmed[confirmed["role"] != "reference"]
    record = np.nanmax(confirmed["mc_rms_s"].to_numpy(dtype=float), initial=1.0)
    ax.scatter(rows["screening_s"], rows["mc_rms_s"].fillna(record * 1.2), s=14)
    ax.set_xscale("log")
    ax.set_xlabel("screening time (filter σ) [s]")
    ax.set_ylabel("Monte-Carlo RMS time [s]")
    fig.tight_layout()
    return fig


def _fmt_time(t):
    return "not within the record" if not np.isfinite(t) else f"{t:.3g} s"


def design_report(settings, screened, fronts, outcome, toml_name):
    """The :class:`~reports.document.Report` of a design."""
    c = outcome.confirmed
    target = settings.target_arcmin
    ref = c[c["role"] == "reference"].iloc[0]
    answer = [f"Question: what should the pilot fly, and how should the filter be set, so that "
              f"every axis of the mounting misalignment μ of a {settings.slave_grade} slave on "
              f"the {settings.platform} is known within {target:g} arcmin soonest?"]
    if outcome.best is None:
        answer.append(f"No confirmed candidate reached {target:g} arcmin RMS on every axis "
                      f"within the {settings.duration_s:g} s record while staying inside the "
                      f"flight limits on every seed; the built-in wing rock "
                      f"({_fmt_time(ref['mc_rms_s'])}). Raise --budget or --duration-s.")
    elif outcome.best_is_reference:
        best = c[c["role"] != "reference"].sort_values("mc_rms_s").iloc[0]
        answer.append(
            f"No screened candidate beats the built-in wing rock: flown with the best "
            f"candidate's filter settings ({outcome.reference.text()}), its RMS over "
            f"{int(ref['seeds'])} seeds of the μ error is within {target:g} arcmin on every "
            f"axis from {_fmt_time(ref['mc_rms_s'])}, the first of the confirmed candidates; "
            f"the best screened one ({best['candidate']}) from {_fmt_time(best['mc_rms_s'])}. "
            f"The claim 'at least {100 * (1 - FASTER):.0f} % sooner' is {outcome.verdict}; "
            f"the wing rock is written as {toml_name}.")
    else:
        b = c[c["role"] == "best"].iloc[0]
        censored = not np.isfinite(ref["mc_rms_s"])
        against = (f"while the built-in wing rock with the same filter does not get there "
                   f"within the {settings.duration_s:g} s record" if censored else
                   f"against {_fmt_time(ref['mc_rms_s'])} for the built-in wing rock with the "
                   f"same filter")
        ratio = (f"{b['ratio']:.2f} (95 % CI {b['ratio_lo']:.2f} to {b['ratio_hi']:.2f}, seeds "
                 f"resampled in pairs" + (", the reference's time taken as the record length: "
                                          "an upper bound)" if censored else ")"))
        answer.append(
            f"Fly {outcome.best.text()}: the RMS over {int(b['seeds'])} seeds of the μ error "
            f"is within {target:g} arcmin on every axis from {_fmt_time(b['mc_rms_s'])}, "
            f"{against}. The time ratio is {ratio}; the claim 'at least "
            f"{100 * (1 - FASTER):.0f} % sooner' is {outcome.verdict}. Its peak load factor "
            f"is {b['peak_load_factor_g']:.2f} g; it is written as {toml_name}.")
    answer.append(f"The covariance screening ({len(screened)} candidates, one error-free "
                  f"flight each) ranks the confirmed candidates as the Monte-Carlo does with "
                  f"a Spearman rank correlation of {outcome.rank_rho:.2f} "
                  f"(p = {outcome.rank_p:.2g}, {int((c['role'] != 'reference').sum())} "
                  f"candidates).")
    findings = Section("Findings: manoeuvre design", answer, [
        Figure("Convergence of the designed manoeuvre and the built-in wing rock",
               _convergence_figure(outcome, target),
               f"RMS over seeds of the μ error per axis; the line is the {target:g} arcmin "
               "target."),
        Figure("Time to the target against the flight's cost", _pareto_figure(screened, fronts),
               "Screening time (filter σ on error-free data, penalised when the target is not "
               "reached) of every candidate; crosses left the aircraft's limits."),
        Figure("Screening against Monte-Carlo", _rank_figure(c),
               "Each confirmed candidate's screening time and Monte-Carlo RMS time."),
    ], kind="findings")
    shown = c.assign(mc_rms_s=c["mc_rms_s"].map(_fmt_time),
                     ratio=[f"{r:.2f} ({lo:.2f}-{hi:.2f})" for r, lo, hi in
                            zip(c["ratio"], c["ratio_lo"], c["ratio_hi"])])
    body = Section("Confirmed candidates", [], [Table(
        "Monte-Carlo confirmation", shown[["role", "candidate", "screening_s", "mc_rms_s",
                                           "ratio", "flyable_all_seeds"]].astype(str), data=c)])
    cols = ["objective_s", "flyable", "reason", "peak_load_factor_g", "peak_roll_rate_dps",
            "candidate"]
    appendix = Section("Screened candidates", [], [Table(
        "Every screened candidate", screened[cols].astype(str), data=screened)],
        kind="appendix")
    return Report(f"Manoeuvre design: {settings.platform}, {settings.slave_grade} slave, "
                  f"{target:g} arcmin", "sins-testbed design", [findings, body, appendix])
