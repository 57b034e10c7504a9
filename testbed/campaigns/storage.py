"""Where a campaign's results live on disk: the result layout's file names, reading and writing.

A campaign directory holds ``campaign.json`` (the expanded campaign), ``runs/<run_id>/``
(``result.json`` plus the run's Parquet tables) and ``index.parquet`` (one row per run); a
study directory adds ``study.json``; ``study all`` writes ``studies.json`` beside the studies.

Only the driver writes. A run is written into ``runs/.tmp-<id>-<random>`` and renamed into
place, so a crash leaves no half-written run, and :func:`clean_leftovers` removes what a
crashed driver left behind. The reports and the run kinds import the names from here, so the
writers import their libraries (pandas, :mod:`sinsalign.io`) when they write.
"""

from __future__ import annotations

import json
import shutil
import uuid
from pathlib import Path

import numpy as np

#: The campaign as expanded (points, seeds, kinds).
CAMPAIGN_FILE = "campaign.json"
#: One row per run: parameters, status, metrics.
INDEX_FILE = "index.parquet"
#: A run's metrics, info and status, inside its run directory.
RESULT_FILE = "result.json"
#: The folder of the run directories.
RUNS_DIR = "runs"
#: A study's name and description, beside its campaign files.
STUDY_FILE = "study.json"
#: The list of studies that ``study all`` wrote.
STUDIES_FILE = "studies.json"

#: Axis suffixes of the attitude-error columns (``phi_E_arcmin`` ...): navigation frame ENU.
PHI_AXES = ("E", "N", "U")
#: Axis suffixes of the mounting-misalignment and flexure columns (``mu_err_x_arcmin`` ...):
#: body axes x, y, z (master body RFU, conventions: docs/conventions.md).
MU_AXES = ("x", "y", "z")

_TMP_PREFIX = ".tmp-"
_OLD_PREFIX = ".old-"


def json_default(obj):
    """JSON form of the numpy scalars and arrays a run's results may hold."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def write_run(runs_dir, run_id, result, tables):
    """Write one run directory atomically: into a temporary directory, then renamed into place.

    Parameters
    ----------
    runs_dir : pathlib.Path
        The campaign's ``runs/`` folder.
    run_id : str
    result : dict
        The ``result.json`` record (JSON-serialisable, numpy scalars allowed).
    tables : dict of str -> pandas.DataFrame
        Written as ``<name>.parquet``.
    """
    from sinsalign.io import write_json

    final = runs_dir / run_id
    tmp = runs_dir / f"{_TMP_PREFIX}{run_id}-{uuid.uuid4().hex[:8]}"
    tmp.mkdir()
    for name, table in tables.items():
        table.to_parquet(tmp / f"{name}.parquet", index=False)
    write_json(result, tmp / RESULT_FILE, indent=1, default=json_default)
    if final.exists():  # a failed run being replaced by its retry
        old = runs_dir / f"{_OLD_PREFIX}{run_id}-{uuid.uuid4().hex[:8]}"
        final.rename(old)
        tmp.rename(final)
        shutil.rmtree(old)
    else:
        tmp.rename(final)


def read_result(runs_dir, run_id):
    """The stored ``result.json`` of a run, or None if it has none (yet)."""
    path = Path(runs_dir) / run_id / RESULT_FILE
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        return None


def clean_leftovers(runs_dir):
    """Remove temporary directories a crashed or killed driver left behind."""
    for path in runs_dir.iterdir():
        if path.name.startswith((_TMP_PREFIX, _OLD_PREFIX)):
            shutil.rmtree(path, ignore_errors=True)


def _param_value(value):
    return json.dumps(value) if isinstance(value, (list, dict)) else value


def _code_columns(code):
    """The index columns of a run's code stamp (None where a run predates the stamp)."""
    return {"code_hash": code.get("source_hash"), "git_revision": code.get("revision"),
            "git_dirty": code.get("dirty")}


def build_index(out_dir, specs):
    """The campaign index from the run directories: one row per stored run of ``specs``.

    Written to ``out_dir/index.parquet`` (atomically) and returned as a DataFrame.
    """
    import pandas as pd

    from sinsalign.io import atomic_path

    runs_dir = Path(out_dir) / RUNS_DIR
    rows = []
    for spec in specs:
        res = read_result(runs_dir, spec.run_id)
        if res is None:
            continue
        row = {"run_id": spec.run_id, "point_id": spec.point_id, "kind": spec.kind,
               "status": res["status"], "error": res["error"], "seed_index": spec.seed_index,
               "elapsed_s": res["elapsed_s"], "cpu_s": res.get("cpu_s", float("nan")),
               "worker": res["worker"],
               **_code_columns(res.get("code") or {})}
        row.update({k: _param_value(v) for k, v in spec.params.items()})
        row.update(res["metrics"])
        rows.append(row)
    index = pd.DataFrame(rows)
    with atomic_path(Path(out_dir) / INDEX_FILE) as tmp:
        index.to_parquet(tmp, index=False)
    return index
