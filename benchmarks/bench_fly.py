"""Benchmark of ``fly``: a 120 s flight at 200 Hz, both IMUs, flexure and vibration.

Reports, as medians of ``--repeat`` runs (default 5):

* the whole process ``sins-testbed fly`` (start-up imports, JSBSim flight, truths, IMUs,
  master INS, writing and picture) as a multiple of real time (target >= 60x), wall and
  CPU (user + system) time of the process and its child (``fly`` flies JSBSim and draws
  the picture in a forked child, :mod:`testbed.commands.fly`), so the CPU time is the
  work of both cores, steadier on a shared machine but no bound on the wall time;
* the parts of ``run_fly`` in this process: JSBSim flight (``fly_truth`` in the child,
  pilots included; the first repeat includes the parent's imports made meanwhile),
  synthesis, writing (with the wait for the picture);
* JSBSim's bare stepping time (trimmed FDM, ``run()`` only, no pilots, no logging) and
  ``run_fly`` as a multiple of it.

Usage: ``python benchmarks/bench_fly.py [--scenario wing-rock] [--repeat 5]``
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from aircraft_scenarios import apply_overrides, load_scenario
from testbed.commands.fly import run_fly
from bench_flight import bare_stepping  # the script directory is on sys.path

OVERRIDES = ("duration_s=120", "rate_hz=200")
TARGET_X = 60.0


def whole_process(scenario, out):
    """Wall and CPU time [s] of one ``sins-testbed fly`` process."""
    exe = shutil.which("sins-testbed", path=str(Path(sys.executable).parent)) or "sins-testbed"
    argv = [exe, "fly", scenario, "--out", str(out), "--overwrite"]
    for o in OVERRIDES:
        argv += ["--set", o]
    env = {**os.environ, "JSBSIM_DEBUG": "0", "MPLBACKEND": "Agg"}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(argv, check=True, env=env, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="wing-rock")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    spec = apply_overrides(load_scenario(args.scenario), list(OVERRIDES))
    procs, walls, bare = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            procs.append(whole_process(args.scenario, Path(tmp) / f"p{i}"))
            walls.append(run_fly(spec, Path(tmp) / f"run{i}")["wall_time_s"])
            bare.append(bare_stepping(spec))
    wall_p = statistics.median(w for w, _ in procs)
    cpu_p = statistics.median(c for _, c in procs)
    med = {k: statistics.median(w[k] for w in walls) for k in walls[0]}
    bare_s = statistics.median(bare)
    print(f"scenario {spec.name}: {spec.duration_s:g} s at {spec.rate_hz:g} Hz, "
          f"median of {args.repeat}")
    print(f"  whole process sins-testbed fly: {wall_p:7.3f} s wall = "
          f"{spec.duration_s / wall_p:.1f}x real time (target >= {TARGET_X:g}x); "
          f"{cpu_p:.3f} s CPU = {spec.duration_s / cpu_p:.1f}x")
    print("  run_fly in this process:")
    for k in ("flight", "synthesis", "write", "total"):
        print(f"    {k:10s} {med[k]:7.3f} s")
    print(f"  bare JSBSim stepping {bare_s:7.3f} s (settle + record)")
    print(f"  run_fly: {spec.duration_s / med['total']:.1f}x real time, "
          f"{med['total'] / bare_s:.1f}x bare JSBSim stepping")


if __name__ == "__main__":
    main()
