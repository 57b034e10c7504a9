"""Sections every report has (failed runs) and the fallback for kinds without their own."""

from __future__ import annotations

import json

import pandas as pd

from reports.document import Section, Table
from reports.tables import stats_table

#: Index columns that are bookkeeping, not parameters or metrics.
BOOKKEEPING = ("run_id", "point_id", "kind", "status", "error", "seed_index", "elapsed_s",
               "cpu_s", "worker", "code_hash", "git_revision", "git_dirty")


def code_text(index):
    """Which code made the runs: one sentence, a warning when several versions are mixed."""
    if "code_hash" not in index:
        index = index.assign(code_hash=None, git_revision=None, git_dirty=None)
    versions = []
    for (code, rev, dirty), g in index.groupby(
            [index["code_hash"].fillna("unknown"), index["git_revision"].fillna("unknown"),
             index["git_dirty"].fillna(False)], sort=False):
        versions.append(f"source hash {code} (git {str(rev)[:12]}"
                        f"{', modified' if dirty else ''}): {len(g)} runs")
    if len(versions) == 1:
        return f"All runs were made by one code version, {versions[0].rsplit(':', 1)[0]}."
    return (f"Warning: these runs were made by {len(versions)} different code versions, and "
            f"their results are mixed here: {'; '.join(versions)}.")


def point_labels(index, params):
    """A label per row from the parameters that vary across the campaign's points."""
    varying = [p for p in params if p in index and index[p].astype(str).nunique() > 1]
    if not varying:
        return pd.Series(["all runs"] * len(index), index=index.index)
    return index[varying].astype(str).apply(
        lambda r: ", ".join(f"{k}={v}" for k, v in r.items()), axis=1)


def _params(data):
    spec = data.spec
    return list(spec["fixed"]) + [k for sub in spec["grid"] for k in sub]


def failed_section(data):
    """The failed runs of a campaign with their messages (or the count of successes)."""
    idx = data.index
    name = data.spec["name"]
    if not len(idx):
        return Section(f"Runs of {name}", ["No runs are stored yet."])
    failed = idx[idx["status"] != "ok"]
    # Indices written before runs recorded their CPU time have no "cpu_s".
    cpu = f" ({idx['cpu_s'].sum():.3g} s of CPU)" if "cpu_s" in idx else ""
    text = [f"{len(idx) - len(failed)} of {data.meta['n_runs']} runs succeeded, "
            f"{len(failed)} failed, {data.meta['n_runs'] - len(idx)} not run yet; "
            f"total compute time {idx['elapsed_s'].sum():.3g} s{cpu}.", code_text(idx)]
    if not len(failed):
        return Section(f"Runs of {name}", text)
    table = pd.DataFrame({"run": failed["run_id"],
                          "configuration": point_labels(failed, _params(data)),
                          "seed": failed["seed_index"].astype(str), "error": failed["error"]})
    return Section(f"Runs of {name}", text, [Table("Failed runs", table)])


def generic_sections(data):
    """Statistics of every numeric metric per grid point (kinds without their own section)."""
    ok = data.ok
    if not len(ok):
        return []
    ok = ok.assign(configuration=point_labels(ok, _params(data)))
    known = set(BOOKKEEPING) | set(_params(data)) | {"configuration"}
    metrics = [c for c in ok.columns if c not in known and pd.api.types.is_numeric_dtype(ok[c])
               and not pd.api.types.is_bool_dtype(ok[c])]
    spec = json.dumps({k: data.spec[k] for k in ("kind", "seed", "seeds", "fixed")})
    return [Section(f"Results of {data.spec['name']}", [f"Campaign: {spec}"],
                    [Table("Metrics across seeds", stats_table(ok, "configuration",
                                                              {m: m for m in metrics}))])]
