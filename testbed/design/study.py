"""The ``design`` study: the fastest flyable manoeuvre and filter settings on each platform
for a tactical and a MEMS slave.

Four designs (:data:`CASES`), each a ``design`` run (:func:`testbed.commands.design.run_design`)
in ``DIR/<case>/`` with its own report, and one study report in ``DIR`` that puts them side by
side: per case the best design, its Monte-Carlo RMS time to the target against the platform's
built-in wing rock (paired ratio, 95 % interval, verdict), the screening's rank agreement, and
the four convergence curves. Everything the study report shows is read back from the case
directories, so ``sins-testbed report DIR`` draws it again without running anything.

The MEMS target is 3 arcmin: a MEMS slave's gyro noise keeps the filter's σ of μ above 1
arcmin on every screened 737 flight of 120 s (best 1.4 arcmin), so a 1 arcmin design has no
answer to confirm.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from reports.document import Figure, Report, Section, Table
from testbed.design.search import DesignSettings

__all__ = ["CASES", "SIZES", "DesignCase", "case_settings", "run_design_study",
           "is_design_study", "design_study_report", "write_design_study_report"]


@dataclass(frozen=True)
class DesignCase:
    """One design of the study: platform, slave grade and target [arcmin]."""

    platform: str
    slave_grade: str
    target_arcmin: float

    @property
    def name(self):
        return f"{self.platform}-{self.slave_grade}"


CASES = (DesignCase("737", "tactical", 1.0), DesignCase("737", "mems", 3.0),
         DesignCase("A4", "tactical", 1.0), DesignCase("A4", "mems", 3.0))
#: quick -> the design's size: candidates screened, record length [s], Monte-Carlo seeds,
#: confirmed best and spread-out candidates. The quick size keeps 4 seeds (a paired ratio
#: with 3 degrees of freedom) and 120 s records (the 737's tactical design gets within 1
#: arcmin in about a minute).
SIZES = {True: {"budget": 16, "duration_s": 120.0, "seeds": 4, "top": 2, "sample": 3},
         False: {"budget": 60, "duration_s": 300.0, "seeds": 10, "top": 3, "sample": 5}}
#: The design report's file of each case.
SUMMARY_FILE = "design.json"


def case_settings(case, quick):
    """The :class:`DesignSettings` of one case at the quick or full size."""
    return replace(DesignSettings(), platform=case.platform, slave_grade=case.slave_grade,
                   target_arcmin=case.target_arcmin, **SIZES[quick])


def run_design_study(out_dir, quick=False, workers=None, cluster=None, reuse_older=False):
    """Run every case into ``out_dir/<case>`` (resuming stored runs) and write the study
    report into ``out_dir``."""
    from testbed.commands.design import run_design

    out = Path(out_dir)
    for case in CASES:
        run_design(case_settings(case, quick), out / case.name, workers=workers,
                   cluster=cluster, reuse_older=reuse_older)
    return write_design_study_report(out)


def is_design_study(directory):
    """Whether ``directory`` holds a ``design`` study (its ``study.json`` says so)."""
    from testbed.campaigns.storage import STUDY_FILE

    path = Path(directory) / STUDY_FILE
    try:
        return json.loads(path.read_text(encoding="utf-8")).get("study") == "design"
    except (OSError, ValueError, AttributeError):
        return False           # not a study directory: the report says what it lacks


def _cases(out_dir):
    """(case, its design.json, its directory) for every case stored in ``out_dir``."""
    found = []
    for case in CASES:
        d = Path(out_dir) / case.name
        if (d / SUMMARY_FILE).is_file():
            found.append((case, json.loads((d / SUMMARY_FILE).read_text(encoding="utf-8")), d))
    return found


def _rms_curves(case_dir, summary):
    """Time and RMS over seeds of the μ error per axis (3, m) [arcmin] of the best design and
    the reference, from the case's confirmation runs."""
    import pandas as pd

    from testbed.design.candidate import Candidate
    from testbed.design.search import histories_of, rms_over_seeds

    conf = Path(case_dir) / "confirmation"
    index = pd.read_parquet(conf / "index.parquet")
    curves = {}
    for role in ("best", "reference"):
        if role not in summary:
            continue
        fields = {k: summary[role][k] for k in Candidate.model_fields}
        curves[role] = rms_over_seeds(histories_of(conf, index, Candidate(**fields)))
    return curves


def _convergence_figure(found):
    fig, axes = plt.subplots(2, 2, figsize=(6.5, 4.6), sharex=False)
    for ax, (case, summary, d) in zip(axes.ravel(), found):
        curves = _rms_curves(d, summary)       # the case's histories, read once
        for role, colour in (("best", "tab:blue"), ("reference", "tab:orange")):
            curve = curves.get(role)
            if curve is None:
                continue
            t, rms = curve
            ax.plot(t, rms.max(axis=0), c=colour, lw=1,
                    label="designed" if role == "best" else "built-in wing rock")
        ax.axhline(case.target_arcmin, c="k", lw=0.8)
        ax.set_yscale("log")
        ax.set_title(f"{case.platform}, {case.slave_grade} slave", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes[:, 0]:
        ax.set_ylabel("worst-axis RMS μ error [arcmin]", fontsize=7)
    for ax in axes[1]:
        ax.set_xlabel("time since start [s]", fontsize=7)
    axes[0, 0].legend(fontsize=6)
    for ax in axes.ravel()[len(found):]:
        ax.set_visible(False)
    fig.tight_layout()
    return fig


def _time_text(t):
    return "not within the record" if t is None or not np.isfinite(t) else f"{t:.3g} s"


def _case_row(case, summary):
    best = summary.get("best")
    s = summary["settings"]
    row = {"case": case.name, "target [arcmin]": f"{case.target_arcmin:g}",
           "screened": str(summary["screened"]), "record [s]": f"{s['duration_s']:g}",
           "seeds": str(s["seeds"])}
    if best is None:
        return {**row, "best design": "none reached the target", "RMS time": "-",
                "ratio to wing rock (95 % CI)": "-", "30 % sooner": summary[
                    "verdict_30_percent_sooner"]}
    named = best["text"] + (" (the built-in wing rock: no candidate beats it)"
                            if best.get("is_reference") else "")
    return {**row, "best design": named, "RMS time": _time_text(best["mc_rms_s"]),
            "ratio to wing rock (95 % CI)":
                f"{best['ratio']:.2f} ({best['ratio_lo']:.2f}-{best['ratio_hi']:.2f})",
            "30 % sooner": summary["verdict_30_percent_sooner"]}


def _reference_time(case_dir):
    """The built-in wing rock's Monte-Carlo RMS time [s] in a case (NaN: not within the
    record)."""
    import pandas as pd

    confirmed = pd.read_parquet(Path(case_dir) / "confirmed.parquet")
    return float(confirmed.loc[confirmed["role"] == "reference", "mc_rms_s"].iloc[0])


def _case_text(case, summary, case_dir):
    s, best = summary["settings"], summary.get("best")
    rho = summary["rank_correlation"]
    head = (f"{case.platform}, {case.slave_grade} slave, {case.target_arcmin:g} arcmin "
            f"({summary['screened']} candidates screened, {s['seeds']} seeds, "
            f"{s['duration_s']:g} s records): ")
    rank = (f" Screening and Monte-Carlo rank the confirmed candidates with a Spearman "
            f"correlation of {rho['spearman_rho']:.2f} (p = {rho['p']:.2g})."
            if rho["spearman_rho"] is not None and np.isfinite(rho["spearman_rho"]) else
            " The screening's rank agreement is undefined (no confirmed candidate reached the "
            "target, so every Monte-Carlo time is the same censored value).")
    if best is None:
        return (head + f"no confirmed candidate's RMS error reached {case.target_arcmin:g} "
                "arcmin on every axis within the record while flyable on every seed." + rank)
    if best.get("is_reference"):
        return (head + f"no screened candidate beats the built-in wing rock, which (with "
                f"{best['scheme']} matching every {best['filter_period_s']:g} s) gets within "
                f"the target on every axis first, from {_time_text(best['mc_rms_s'])}; 'at "
                f"least 30 % sooner': {summary['verdict_30_percent_sooner']}." + rank)
    t_ref = _reference_time(case_dir)
    reference = (f"the built-in wing rock's {t_ref:.3g} s" if np.isfinite(t_ref) else
                 "the time of the built-in wing rock, which does not get there within the "
                 "record (counted as the record length: the ratio is an upper bound)")
    return (head + f"fly {best['text']}; the RMS error is within the target on every axis "
            f"from {_time_text(best['mc_rms_s'])}: {best['ratio']:.2f} (95 % CI "
            f"{best['ratio_lo']:.2f} to {best['ratio_hi']:.2f}, seeds resampled in pairs) "
            f"times {reference}; 'at least 30 % sooner': "
            f"{summary['verdict_30_percent_sooner']}." + rank)


def design_study_report(out_dir):
    """The :class:`~reports.document.Report` of a design study directory."""
    import pandas as pd

    found = _cases(out_dir)
    if not found:
        raise FileNotFoundError(f"{out_dir}: no design case with {SUMMARY_FILE}")
    question = ("Question: what should the pilot fly, and how should the transfer-alignment "
                "filter be set, so that every axis of the slave's mounting misalignment μ is "
                "known to the target soonest -- on the 737's wing and on the A-4's pylon, with a "
                "tactical and a MEMS slave -- and how much sooner is that than the built-in "
                "wing rock?")
    rows = pd.DataFrame([_case_row(case, summary) for case, summary, _ in found])
    findings = Section("Findings: manoeuvre design", [question] + [
        _case_text(case, summary, d) for case, summary, d in found], [
        Figure("Convergence of each designed manoeuvre against the built-in wing rock",
               _convergence_figure(found),
               "Worst axis of the RMS over seeds of the μ error; the line is the target."),
        Table("The best design of each case", rows)], kind="findings")
    pointer = Section("Each design", [
        f"Each case's Pareto front, screened and confirmed candidates and best.toml are in "
        f"its own directory: {', '.join(f'{c.name}/report.html' for c, _, _ in found)}."])
    return Report("Manoeuvre and filter design (study design)",
                  f"{len(found)} of {len(CASES)} cases", [findings, pointer])


def write_design_study_report(out_dir):
    """Write the study report (HTML, PDF, tables) into ``out_dir``; returns their paths."""
    from reports import write_document

    with plt.rc_context({"figure.max_open_warning": 0}):
        return write_document(design_study_report(out_dir), out_dir)
