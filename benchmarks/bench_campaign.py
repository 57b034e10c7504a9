"""Campaign runner throughput and overhead.

* Throughput: a static Kalman-alignment campaign (kf, 120 s at 100 Hz per run)
  on 1 and on 2 local workers, in runs per minute (each worker pays ~0.8 s of imports
  on its first run, so short campaigns scale less).
* Overhead: a campaign of trivial ``probe`` runs (one random number each),
  so the wall time per run is the runner's own cost: pool dispatch, result
  transfer, atomic write of the run directory, the index.

Usage: ``python benchmarks/bench_campaign.py [--runs N] [--probes N]``
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from testbed.campaigns.spec import parse_campaign
from testbed.campaigns.runner import run_campaign


def _timed(campaign, workers):
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = run_campaign(campaign, Path(tmp) / "c", workers=workers, progress=False)
        wall = time.perf_counter() - t0
        t1 = time.perf_counter()
        again = run_campaign(campaign, Path(tmp) / "c", workers=workers, progress=False)
        resume = time.perf_counter() - t1
    assert res.failed == 0 and res.ok == res.total and again.skipped == res.total
    return wall, resume, res


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=48, help="static runs (seeds) per throughput test")
    ap.add_argument("--probes", type=int, default=400, help="trivial runs for the overhead test")
    args = ap.parse_args()

    static = parse_campaign({"name": "bench-static", "kind": "static", "seeds": args.runs,
                             "fixed": {"method": "kf", "duration_s": 120.0}})
    print(f"static kf campaign, {args.runs} runs of 120 s at 100 Hz")
    per_worker = {}
    for workers in (1, 2):
        wall, resume, res = _timed(static, workers)
        compute = res.index["elapsed_s"].sum()
        per_worker[workers] = wall
        print(f"  workers={workers}: {wall:6.2f} s wall, {60 * res.total / wall:6.1f} runs/min "
              f"(compute in runs {compute:.2f} s); resume with all done: {resume:.3f} s")
    print(f"  speed-up 2 vs 1 workers: {per_worker[1] / per_worker[2]:.2f}")

    probe = parse_campaign({"name": "bench-probe", "kind": "probe", "seeds": args.probes})
    print(f"trivial probe campaign, {args.probes} runs")
    for workers in (1, 2):
        wall, resume, res = _timed(probe, workers)
        print(f"  workers={workers}: {1e3 * wall / res.total:6.2f} ms per run wall "
              f"(run body {1e3 * res.index['elapsed_s'].mean():.3f} ms); "
              f"resume scan {1e3 * resume / res.total:.3f} ms per run")


if __name__ == "__main__":
    main()
