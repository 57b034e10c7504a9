"""Run a campaign: on a local process pool or a Dask cluster, resumably.

Directory layout of a campaign ``DIR`` (file names and writing:
:mod:`testbed.campaigns.storage`)::

    DIR/campaign.json          the campaign spec, run count, provenance
    DIR/index.parquet          one row per run of the campaign (rebuilt from runs/)
    DIR/runs/<run_id>/result.json    params, seed, status, error, metrics, info
    DIR/runs/<run_id>/<table>.parquet  the run's time series

Guarantees
----------
* **Resumable.** A run whose ``result.json`` says ``ok`` is skipped; failed
  runs are retried (a transient failure should not stick).
* **Atomic.** Only the driver writes. A finished run is written to
  ``runs/.tmp-<id>-<random>`` and renamed into place, so a crash loses at
  most the runs in flight and the one being written, never leaves a
  half-written run, and leftovers of a crash are removed on the next start.
  A Ctrl-C waits for the run being written.
* **Carries on.** A run that raises is recorded as ``failed`` with the
  exception's type and first line (``RuntimeError: ...``: a bug is not
  mistaken for bad input) and the traceback in ``result.json``.
* **Same results everywhere.** A run depends only on its params and seed
  (:class:`~testbed.campaigns.spec.RunSpec`), so the pool and Dask agree exactly.
* **No shared file system needed.** Workers return results; the driver
  writes them. Workers build everything (JSBSim included) themselves.

Ctrl-C: runs not started are cancelled; the runs in flight are finished
and recorded (a second Ctrl-C abandons them); the index is written; then
``KeyboardInterrupt`` propagates (the CLI exits 130).
"""

from __future__ import annotations

import json
import os
import signal
import socket
import sys
import threading
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pandas as pd

from sinsalign.errors import InputError
from sinsalign.io import write_json
from testbed.campaigns.kinds import RunOutput, get_kind
from testbed.campaigns.spec import CampaignError, expand, load_campaign
from testbed.campaigns.storage import (CAMPAIGN_FILE, RUNS_DIR, build_index, clean_leftovers,
                                       json_default, read_result, write_run)
from testbed.manifest import code_stamp, provenance, source_hash


@dataclass
class Outcome:
    """A finished run as the worker returns it to the driver."""

    run_id: str
    status: str                       # "ok" or "failed"
    elapsed_s: float
    worker: str
    cpu_s: float = float("nan")       # the worker's CPU time: wall time means little under load
    metrics: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)
    tables: dict = field(default_factory=dict)
    error: str | None = None
    traceback: str | None = None
    code: dict = field(default_factory=dict)


@dataclass
class CampaignResult:
    """What :func:`run_campaign` did."""

    out_dir: Path
    total: int
    skipped: int
    ok: int
    failed: int
    index: pd.DataFrame


def _one_line(exc):
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


def _check_output(out):
    if not isinstance(out, RunOutput):
        raise TypeError(f"run kind returned {type(out).__name__}, not RunOutput")
    for key, value in out.metrics.items():
        if not isinstance(value, (bool, int, float, str, np.integer, np.floating)):
            raise TypeError(f"metric {key!r} is a {type(value).__name__}, not a scalar")


def execute(spec):
    """Compute one run (in a worker). Exceptions become a ``failed`` outcome."""
    kind = get_kind(spec.kind)
    worker = f"{socket.gethostname()}:{os.getpid()}"
    code = code_stamp()                # the code this worker imported made the result
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        out = kind.run(kind.params.model_validate(spec.params), spec.rng())
        _check_output(out)
    except Exception as exc:  # recorded, and the campaign carries on
        return Outcome(spec.run_id, "failed", time.perf_counter() - t0, worker,
                       time.process_time() - c0, error=_one_line(exc),
                       traceback=traceback.format_exc(), code=code)
    metrics = {k: (v.item() if isinstance(v, np.generic) else v) for k, v in out.metrics.items()}
    return Outcome(spec.run_id, "ok", time.perf_counter() - t0, worker,
                   time.process_time() - c0, metrics, out.info, out.tables, code=code)


def _result_record(spec, outcome):
    """The ``result.json`` record of a finished run."""
    return {
        "run_id": spec.run_id, "point_id": spec.point_id, "kind": spec.kind,
        "kind_version": get_kind(spec.kind).version, "status": outcome.status,
        "error": outcome.error, "params": spec.params, "seed": spec.seed_dict(),
        "metrics": outcome.metrics, "info": outcome.info, "tables": sorted(outcome.tables),
        "elapsed_s": outcome.elapsed_s, "cpu_s": outcome.cpu_s, "worker": outcome.worker,
        "finished_at": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "traceback": outcome.traceback, "code": outcome.code,
    }


# --- execution ----------------------------------------------------------------------

def _ignore_sigint():
    """Worker initializer: Ctrl-C is the driver's to handle (no tracebacks from workers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextmanager
def _sigint_deferred():
    """Hold a Ctrl-C that arrives inside the block until the block ends.

    The driver writes each finished run inside it, so a Ctrl-C never loses a run that has
    finished (a crash still loses at most the run being written). Only the main thread
    may set signal handlers, and only a handler Python installed can be put back; otherwise
    the block runs as it is.
    """
    previous = signal.getsignal(signal.SIGINT)
    if threading.current_thread() is not threading.main_thread() or previous is None:
        yield
        return
    caught = []
    signal.signal(signal.SIGINT, lambda *args: caught.append(args))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if caught and callable(previous):
            previous(*caught[0])


def _drain(futures, on_done, cancel):
    """Hand finished futures to on_done; on Ctrl-C cancel what has not started,
    finish what is in flight, then re-raise (a second Ctrl-C abandons the rest)."""
    handled = set()
    try:
        for fut in futures.completed():
            handled.add(fut)
            on_done(fut.result())
    except KeyboardInterrupt:
        cancel()
        print("interrupted: recording the runs in flight (Ctrl-C again to abandon them)",
              file=sys.stderr)
        for fut in futures.completed(exclude=handled):
            on_done(fut.result())
        raise


class _PoolFutures:
    def __init__(self, pool, specs):
        self.futures = [pool.submit(execute, s) for s in specs]

    def completed(self, exclude=()):
        """Iterate the futures as they finish, leaving out cancelled and excluded ones."""
        return as_completed([f for f in self.futures if f not in exclude and not f.cancelled()])


class _DaskFutures:
    def __init__(self, client, specs):
        self.futures = client.map(execute, specs, pure=False)

    def completed(self, exclude=()):
        from dask.distributed import as_completed as dask_completed

        return dask_completed([f for f in self.futures
                               if f not in exclude and not f.cancelled()])


def _run_pool(specs, workers, on_done):
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_ignore_sigint)
    try:
        futures = _PoolFutures(pool, specs)
        _drain(futures, on_done, lambda: [f.cancel() for f in futures.futures])
    finally:
        pool.shutdown(wait=False, cancel_futures=True)


def _connect(address):
    try:
        from dask.distributed import Client
    except ImportError:
        raise InputError("--cluster needs Dask: install the 'cluster' extra "
                         "(pip install -e '.[cluster]')") from None
    try:
        return Client(address, timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"cannot reach the Dask scheduler at {address}: {_one_line(exc)}") from None


def _run_dask(specs, address, on_done):
    with _connect(address) as client:
        futures = _DaskFutures(client, specs)
        try:
            _drain(futures, on_done, lambda: client.cancel(futures.futures))
        finally:
            client.cancel(futures.futures)


def cluster_threads(address):
    """How many runs the Dask cluster at ``address`` runs at once (its worker threads)."""
    with _connect(address) as client:
        return max(1, sum(client.nthreads().values()))


def default_workers():
    """The cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()


def _prepare_dir(out, campaign, n_runs):
    """Create the campaign directory (or check it holds this campaign) and record the spec."""
    (out / RUNS_DIR).mkdir(parents=True, exist_ok=True)
    path = out / CAMPAIGN_FILE
    if path.exists():
        old = json.loads(path.read_text())["campaign"]
        for key in ("name", "kind"):
            if old[key] != getattr(campaign, key):
                raise CampaignError(f"{out} holds campaign {old['name']!r} (kind {old['kind']!r});"
                                    f" use another --out for {campaign.name!r}")
    write_json({"campaign": campaign.model_dump(mode="json"), "n_runs": n_runs,
                **provenance()}, path, indent=1, default=json_default)
    clean_leftovers(out / RUNS_DIR)


def _reusable(result, reuse_older):
    """Whether a stored run stands: it succeeded, and the code that made it is today's
    (:func:`testbed.manifest.source_hash`) unless ``reuse_older``."""
    if (result or {}).get("status") != "ok":
        return False
    return reuse_older or (result.get("code") or {}).get("source_hash") == source_hash()


def run_campaign(campaign, out_dir, workers=None, cluster=None, progress=True,
                 reuse_older=False):
    """Run every missing or failed run of ``campaign`` into ``out_dir``.

    Parameters
    ----------
    campaign : Campaign
    out_dir : path-like
        Campaign directory (created; reused to resume).
    workers : int, optional
        Local worker processes (default: the available cores). Ignored with ``cluster``.
    cluster : str, optional
        Address of a Dask scheduler (``tcp://host:8786``): run there instead.
    progress : bool
        Show a tqdm progress bar with ETA on stderr.
    reuse_older : bool
        Keep stored runs made by other code (another source hash) instead of rerunning
        them; the report then names every code version of its runs.

    Returns
    -------
    CampaignResult
    """
    from tqdm import tqdm

    if workers is not None and workers < 1:
        raise InputError(f"--workers must be >= 1, got {workers}")
    out = Path(out_dir)
    specs = expand(campaign)
    _prepare_dir(out, campaign, len(specs))
    runs_dir = out / RUNS_DIR
    todo = [s for s in specs if not _reusable(read_result(runs_dir, s.run_id), reuse_older)]
    by_id = {s.run_id: s for s in todo}
    counts = {"ok": 0, "failed": 0}
    bar = tqdm(total=len(todo), desc=campaign.name, unit="run", disable=None if progress else True,
               file=sys.stderr)

    def on_done(outcome):
        spec = by_id[outcome.run_id]
        with _sigint_deferred():
            write_run(runs_dir, spec.run_id, _result_record(spec, outcome), outcome.tables)
        counts[outcome.status] += 1
        bar.update()
        bar.set_postfix(failed=counts["failed"], refresh=False)

    try:
        if todo and cluster:
            _run_dask(todo, cluster, on_done)
        elif todo:
            _run_pool(todo, workers or default_workers(), on_done)
    finally:
        bar.close()
        index = build_index(out, specs)
    return CampaignResult(out, len(specs), len(specs) - len(todo), counts["ok"], counts["failed"],
                          index)


def run_campaign_file(path, out_dir, workers=None, cluster=None, progress=True,
                      reuse_older=False):
    """Load the campaign TOML file ``path`` and run it into ``out_dir``.

    What ``sins-testbed campaign`` does; the other parameters and the result are those of
    :func:`run_campaign`.

    Raises
    ------
    CampaignError
        A campaign file that cannot be read or is invalid (one line naming the field).
    """
    return run_campaign(load_campaign(path), out_dir, workers=workers, cluster=cluster,
                        progress=progress, reuse_older=reuse_older)
