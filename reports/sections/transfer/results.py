"""Final errors, filter honesty and convergence times of every transfer configuration."""

from __future__ import annotations

import numpy as np
import pandas as pd

from reports.document import Section, Table
from reports.sections.transfer.common import (SETTLE_FACTOR, inf_nan, label_runs,
                                              settle_text, settling_time, value_text, varying,
                                              within3)
from reports.tables import fmt, formatted, rms, stats_table
from testbed.campaigns.storage import MU_AXES

__all__ = ["summary", "results_section", "honesty_sentence", "ERROR_HEADERS",
           "HONESTY_HEADERS"]

#: Displayed headers of the two summary tables (newlines keep the PDF columns narrow).
ERROR_HEADERS = {"configuration": "configuration", "seeds": "seeds",
                 **{f"err_{a}": f"RMS err μ{a}\n[arcmin]" for a in MU_AXES},
                 **{f"sigma_{a}": f"mean σ μ{a}\n[arcmin]" for a in MU_AXES}}
HONESTY_HEADERS = {"configuration": "configuration", "err_norm": "RMS |err|\n[arcmin]",
                   "within3": "|err| ≤ 3σ\n[%]", "nees": "mean NEES μ\n(3: honest)",
                   "t_settle": "settling\ntime [s]", "t_1mrad": "median t to\n1 mrad [s]",
                   "reached": "reached\n1 mrad", "nis": "mean NIS"}


def summary(data, ok, group="configuration"):
    """One row per configuration: RMS errors, mean sigmas, coverage, times, NIS.

    Returns
    -------
    DataFrame
        ``err_{x,y,z}``, ``sigma_{x,y,z}``, ``err_norm`` [arcmin], ``within3`` [%], ``nees``,
        ``t_settle`` [s] (NaN: not settled within the record), ``t_1mrad`` [s] (inf: the
        median seed never gets there), ``reached``, ``nis``.
    """
    rows = []
    for name, g in ok.groupby(group, sort=False):
        row = {group: name, "seeds": len(g)}
        for a in MU_AXES:
            row[f"err_{a}"] = rms(g[f"mu_err_{a}_arcmin"])
        for a in MU_AXES:
            row[f"sigma_{a}"] = g[f"sigma_mu_{a}_arcmin"].mean()
        row["err_norm"] = rms(g["mu_err_norm_arcmin"])
        row["within3"] = 100 * within3(g)
        row["nees"] = g["nees_mu"].mean()
        row["t_settle"] = settling_time(data, g)
        row["t_1mrad"] = np.median(inf_nan(g["t_1mrad_err_s"]))
        row["reached"] = f"{int(g['t_1mrad_err_s'].notna().sum())}/{len(g)}"
        row["nis"] = g["nis_mean"].mean()
        rows.append(row)
    return pd.DataFrame(rows)


def _summary_tables(frame):
    shown = formatted(frame)
    shown["t_1mrad"] = [("never" if np.isinf(v) else fmt(v)) for v in frame["t_1mrad"]]
    shown["t_settle"] = [(settle_text(v) if np.isnan(v) else fmt(v)) for v in frame["t_settle"]]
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


def _pivots(ok):
    """Configuration x secondary-factor tables of RMS error and median time."""
    vary = varying(ok)
    if len(vary) < 2:
        return []
    col = "scenario" if "scenario" in vary else min(vary[1:], key=lambda f: ok[f].nunique())
    rows = [f for f in vary if f != col]
    ok = ok.assign(row=label_runs(ok, rows))
    out = []
    for title, fn in (("RMS final |μ error| [arcmin]", lambda g: rms(g["mu_err_norm_arcmin"])),
                      ("median time to 1 mrad, error [s] (inf: never)",
                       lambda g: np.median(inf_nan(g["t_1mrad_err_s"]))),
                      ("mean final σ of μz (heading axis) [arcmin]",
                       lambda g: g["sigma_mu_z_arcmin"].mean())):
        table = ok.groupby(["row", col], sort=False).apply(fn, include_groups=False).unstack(col)
        table = table.reindex(index=pd.unique(ok["row"]), columns=pd.unique(ok[col]))
        table.columns = [value_text(col, c) for c in table.columns]
        out.append(Table(f"{title}: {' x '.join(rows)} against {col}",
                         formatted(table.reset_index().rename(columns={"row": "configuration"}))))
    return out


def results_section(data, ok):
    """Final errors and convergence times: the summary tables, statistics and pivots."""
    items = _summary_tables(summary(data, ok))
    cols = {"mu_err_norm_arcmin": "|μ error| [arcmin]", "t_1mrad_err_s": "t to 1 mrad [s]"}
    items.append(Table("Final |μ error| and time to 1 mrad (error-based) across seeds; seeds "
                       "that never get there are left out of the time statistics (n counts "
                       "the rest)", stats_table(ok, "configuration", cols)))
    return Section("Final errors and convergence times", [], items + _pivots(ok))


def honesty_sentence(ok):
    """How many final axis errors lie inside the filter's ±3σ, and which configurations fail."""
    share = {name: within3(g) for name, g in ok.groupby("configuration", sort=False)}
    bad = [k for k, v in share.items() if v < 0.9]
    text = (f"Filter honesty: {100 * within3(ok):.3g} % of all final axis errors lie inside "
            f"the filter's ± 3σ (99.7 % for an honest Gaussian filter).")
    if bad:
        text += (f" {len(bad)} of {len(share)} configurations have less than 90 % inside: "
                 + "; ".join(f"{k} ({100 * share[k]:.3g} %)" for k in bad[:6])
                 + ("; ..." if len(bad) > 6 else "") + ".")
    return text
