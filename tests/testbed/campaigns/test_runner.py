"""The campaign runner: pool and Dask agree, failures are recorded, interruption resumes."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from sinsalign import io
from sinsalign.errors import InputError
from testbed.campaigns.runner import run_campaign, run_campaign_file
from testbed.campaigns.spec import expand, parse_campaign
from testbed.campaigns.storage import build_index

ROOT = Path(__file__).resolve().parents[3]  # the repository


def _probe_campaign(seeds=3, **grid):
    return parse_campaign({"name": "probe", "kind": "probe", "seed": 5, "seeds": seeds,
                           "grid": grid or {"n": [1, 100]}})


def test_failed_run_is_recorded_and_the_campaign_carries_on(tmp_path):
    c = _probe_campaign(seeds=2, n=[3], fail_message=[None, "disk on fire"])
    res = run_campaign(c, tmp_path, workers=2, progress=False)
    assert (res.total, res.ok, res.failed) == (4, 2, 2)
    failed = res.index[res.index["status"] == "failed"]
    assert list(failed["error"]) == ["RuntimeError: disk on fire"] * 2
    stored = json.loads((tmp_path / "runs" / failed["run_id"].iloc[0] / "result.json").read_text())
    assert stored["status"] == "failed" and "disk on fire" in stored["traceback"]
    # Rerun: the successes are skipped, the failures retried (and fail again), listed once.
    again = run_campaign(c, tmp_path, workers=2, progress=False)
    assert (again.skipped, again.ok, again.failed) == (2, 0, 2)
    assert again.index["run_id"].is_unique and len(again.index) == 4


def test_results_are_seeded_and_identical_across_worker_counts(tmp_path):
    c = _probe_campaign(seeds=4)
    a = run_campaign(c, tmp_path / "a", workers=1, progress=False).index
    b = run_campaign(c, tmp_path / "b", workers=2, progress=False).index
    cols = ["run_id", "mean", "first"]
    pd.testing.assert_frame_equal(a[cols], b[cols], check_exact=True)
    # Common random numbers: the two grid points share each seed's first draw; 4 seeds differ.
    assert a["first"].nunique() == 4


def _static_small():
    return parse_campaign({"name": "s", "kind": "static", "seed": 3, "seeds": 2,
                           "fixed": {"duration_s": 60.0, "rate_hz": 50.0},
                           "grid": {"method": ["coarse", "kf"]}})


def test_dask_local_cluster_gives_the_pool_results(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    c = _static_small()
    pool = run_campaign(c, tmp_path / "pool", workers=2, progress=False).index
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        dask = run_campaign(c, tmp_path / "dask", cluster=cluster.scheduler_address,
                            progress=False).index
    metrics = [col for col in pool.columns if col.endswith(("_arcmin", "_s", "_dph", "_ug"))
               and col not in ("elapsed_s", "cpu_s", "duration_s", "filter_period_s")]
    assert len(metrics) > 20 and (pool["status"] == "ok").all()
    key = ["run_id"]
    pd.testing.assert_frame_equal(pool.sort_values(key)[key + metrics].reset_index(drop=True),
                                  dask.sort_values(key)[key + metrics].reset_index(drop=True),
                                  check_exact=True)
    h_pool = pd.read_parquet(tmp_path / "pool/runs" / pool["run_id"].iloc[-1] / "history.parquet")
    h_dask = pd.read_parquet(tmp_path / "dask/runs" / pool["run_id"].iloc[-1] / "history.parquet")
    pd.testing.assert_frame_equal(h_pool, h_dask, check_exact=True)


def test_interrupted_campaign_resumes_skipping_finished_runs(tmp_path):
    """SIGINT (Ctrl-C) to a running `sins-testbed campaign`, then rerun to completion."""
    spec = tmp_path / "c.toml"
    # 1 s runs: the whole campaign takes 12 s on 2 workers; the Ctrl-C goes out as soon as
    # the first run is stored, so about 11 s of runs are still to do.
    spec.write_text('name = "slow"\nkind = "probe"\nseeds = 12\n'
                    '[grid]\nsleep_s = [1.0]\nlabel = ["a", "b"]\n')
    out = tmp_path / "out"
    # Default Ctrl-C handling in the child even when this test runs as a background job
    # (a non-interactive shell starts those with SIGINT ignored, and the child inherits it).
    proc = subprocess.Popen([sys.executable, "-m", "testbed.cli", "campaign", str(spec),
                             "--out", str(out), "--workers", "2"], cwd=ROOT,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    runs = out / "runs"
    deadline = time.monotonic() + 120  # the driver and its workers start (imports) first
    while not list(runs.glob("*/result.json")):  # synchronise on the first stored run
        assert proc.poll() is None and time.monotonic() < deadline, "no run finished"
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    done = {p.name: (p / "result.json").read_text() for p in runs.iterdir()}
    # The stored run plus the one in flight on the other worker (finished and recorded).
    assert 2 <= len(done) < 24
    assert not any(name.startswith(".") for name in done)  # nothing half-written
    c = parse_campaign({"name": "slow", "kind": "probe", "seeds": 12,
                        "grid": {"sleep_s": [1.0], "label": ["a", "b"]}})
    res = run_campaign(c, out, workers=2, progress=False)
    assert res.skipped == len(done) and res.ok == 24 - len(done) and res.failed == 0
    assert len(res.index) == 24 and res.index["run_id"].is_unique
    for name, text in done.items():  # finished runs were not recomputed
        assert (runs / name / "result.json").read_text() == text


def test_crash_while_writing_loses_only_that_run(tmp_path, monkeypatch):
    c = _probe_campaign(seeds=2)
    specs = expand(c)
    real = io.write_json
    calls = {"n": 0}

    def crash_on_third(data, path, **kw):
        if path.name == "result.json":
            calls["n"] += 1
            if calls["n"] == 3:
                raise KeyboardInterrupt  # as if the driver died mid-write
        return real(data, path, **kw)

    monkeypatch.setattr(io, "write_json", crash_on_third)
    with pytest.raises(KeyboardInterrupt):
        run_campaign(c, tmp_path, workers=1, progress=False)
    monkeypatch.setattr(io, "write_json", real)
    stored = [p for p in (tmp_path / "runs").iterdir()]
    complete = [p for p in stored if not p.name.startswith(".")]
    # The interrupted write is lost; the runs before it and those still in flight are kept.
    assert len(complete) == len(specs) - 1
    assert all((p / "result.json").exists() for p in complete)
    assert sum(p.name.startswith(".tmp-") for p in stored) == 1  # the run being written
    res = run_campaign(c, tmp_path, workers=1, progress=False)
    assert (res.skipped, res.ok) == (len(specs) - 1, 1)
    assert not any(p.name.startswith(".") for p in (tmp_path / "runs").iterdir())
    assert len(build_index(tmp_path, specs)) == len(specs)


def test_cluster_without_dask_names_the_extra(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # import fails: not installed
    with pytest.raises(InputError) as exc:
        run_campaign(_probe_campaign(seeds=1), tmp_path, cluster="tcp://127.0.0.1:8786",
                     progress=False)
    text = str(exc.value)
    assert "'cluster' extra" in text and ".[cluster]" in text and "\n" not in text


def test_directory_of_another_campaign_is_refused(tmp_path):
    run_campaign(_probe_campaign(seeds=1), tmp_path, workers=1, progress=False)
    other = parse_campaign({"name": "other", "kind": "probe"})
    with pytest.raises(ValueError, match="holds campaign 'probe'"):
        run_campaign(other, tmp_path, workers=1, progress=False)


def test_campaign_file_runs_as_its_parsed_campaign(tmp_path):
    """run_campaign_file (the `campaign` command) gives the index of run_campaign on the file's
    campaign: same runs, same results."""
    path = tmp_path / "c.toml"
    path.write_text('name = "probe"\nkind = "probe"\nseed = 5\nseeds = 2\n[grid]\nn = [1, 100]\n')
    a = run_campaign_file(path, tmp_path / "a", workers=1, progress=False).index
    b = run_campaign(_probe_campaign(seeds=2), tmp_path / "b", workers=1, progress=False).index
    cols = ["run_id", "mean", "first"]
    pd.testing.assert_frame_equal(a[cols], b[cols], check_exact=True)


def _stamp_as_older_code(out, run_ids):
    """Rewrite stored results as if an older source tree had made them."""
    for run_id in run_ids:
        path = out / "runs" / run_id / "result.json"
        record = json.loads(path.read_text())
        record["code"] = {**record["code"], "source_hash": "0123456789abcdef"}
        path.write_text(json.dumps(record))


def test_runs_of_older_code_are_rerun_or_reused_only_on_request_and_then_named(tmp_path):
    from reports.data import CampaignData
    from reports.sections.generic import code_text
    from testbed.manifest import source_hash

    c = _probe_campaign(seeds=2)
    first = run_campaign(c, tmp_path, workers=1, progress=False)
    assert set(first.index["code_hash"]) == {source_hash()}
    assert code_text(first.index).startswith("All runs were made by one code version")
    # Half the runs come from older code: a resume reruns exactly those.
    old = list(first.index["run_id"][:2])
    _stamp_as_older_code(tmp_path, old)
    again = run_campaign(c, tmp_path, workers=1, progress=False)
    assert (again.skipped, again.ok) == (2, 2)
    assert set(again.index["code_hash"]) == {source_hash()}
    # On request the older runs are kept, and the report says the code is mixed.
    _stamp_as_older_code(tmp_path, old)
    kept = run_campaign(c, tmp_path, workers=1, progress=False, reuse_older=True)
    assert (kept.skipped, kept.ok) == (4, 0)
    text = code_text(CampaignData(tmp_path).index)
    assert text.startswith("Warning: these runs were made by 2 different code versions")
    assert "0123456789abcdef" in text and source_hash() in text
