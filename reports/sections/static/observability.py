"""Body and appendix sections of the ``observability`` run kind (course notes 7.2 (6)).

The degrees of observability are on the static study's findings page
(:func:`reports.sections.static.findings.observability_figure`); here: the rank, the
unobservable directions, the heading σ of the covariance run, and in the appendix the
degrees per state.
"""

from __future__ import annotations

import pandas as pd

from reports import figures
from reports.document import Figure, Section, Table
from reports.tables import formatted


def observability_sections(data):
    """Report sections of an ``observability`` campaign."""
    ok = data.ok
    if not len(ok):
        return []
    cases = {r["case"]: r for _, r in ok.iterrows()}
    states = {c: data.table(r["run_id"], "states") for c, r in cases.items()}
    paragraphs = []
    for case, row in cases.items():
        dirs = data.result(row["run_id"])["info"]["directions"]
        paragraphs += [f"{case}: unobservable direction {d}" for d in dirs]
    rank = pd.DataFrame([(c, r["rank"], r["n_states"], r["duration_s"], r["filter_period_s"])
                         for c, r in cases.items()],
                        columns=["case", "rank", "states", "duration [s]", "filter period [s]"])
    curves = []
    for case, row in cases.items():
        sig = data.table(row["run_id"], "sigma")
        curves.append((case, sig["t_s"].to_numpy(), sig["sigma_phi_U_arcmin"].to_numpy()))
    items = [Table("Rank of the total observability matrix (velocity measurement)",
                   formatted(rank)),
             Figure("Heading sigma, static vs two-position",
                    figures.histories([{"ylabel": "σ φU [arcmin]", "curves": curves,
                                        "log": True}]),
                    "Heading 1σ of the Kalman covariance recursion of the observability "
                    "model (covariance run).")]
    table = pd.DataFrame({"state": list(next(iter(states.values()))["state"])})
    for case, st in states.items():
        table[f"SVD degree, {case}"] = st["sv_degree"].to_numpy()
        table[f"σ0/σend, {case}"] = st["eta_cov"].to_numpy()
    raw = pd.concat([st.assign(case=case) for case, st in states.items()], ignore_index=True)
    appendix = Section("Appendix: degrees of observability per state", [],
                       [Table("Degrees of observability per state", formatted(table),
                              data=raw)], kind="appendix")
    return [Section("Observability", paragraphs, items), appendix]
