"""Benchmark of ``fly``: a 120 s flight at 200 Hz, both IMUs, flexure and vibration.

Reports, as medians of ``--repeat`` runs (default 5):

* the whole ``run_fly`` (JSBSim flight + truths + IMUs + master INS + writing + picture)
  as a multiple of real time (target >= 40x);
* its parts: JSBSim flight (``fly_truth``, pilots included), synthesis, writing;
* JSBSim's bare stepping time (trimmed FDM, ``run()`` only, no pilots, no logging) and the
  whole run as a multiple of it.

Usage: ``python benchmarks/bench_fly.py [--scenario wing-rock] [--repeat 5]``
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from aircraft_scenarios import apply_overrides, load_scenario
from testbed.commands.fly import run_fly
from bench_flight import bare_stepping  # the script directory is on sys.path


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="wing-rock")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    spec = apply_overrides(load_scenario(args.scenario), ["duration_s=120", "rate_hz=200"])
    walls, bare = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            walls.append(run_fly(spec, Path(tmp) / f"run{i}")["wall_time_s"])
            bare.append(bare_stepping(spec))
    med = {k: statistics.median(w[k] for w in walls) for k in walls[0]}
    bare_s = statistics.median(bare)
    print(f"scenario {spec.name}: {spec.duration_s:g} s at {spec.rate_hz:g} Hz, "
          f"median of {args.repeat}")
    for k in ("flight", "synthesis", "write", "total"):
        print(f"  {k:10s} {med[k]:7.3f} s")
    print(f"  bare JSBSim stepping {bare_s:7.3f} s (settle + record)")
    print(f"  run_fly: {spec.duration_s / med['total']:.1f}x real time (target >= 40x), "
          f"{med['total'] / bare_s:.1f}x bare JSBSim stepping")


if __name__ == "__main__":
    main()
