"""Benchmark: bare JSBSim stepping vs :func:`testbed.flight.simulate.fly_truth`.

A 120 s flight at 200 Hz (built-in ``level``, 737): bare ``fdm.run()`` loop after the same
trim, versus the full truth flight (pilot, logging, conversion). Median of 5 runs each,
printed as seconds and as multiples of real time (simulated s per wall s).

Run: ``python benchmarks/bench_flight.py [SCENARIO]``.
"""

from __future__ import annotations

import statistics
import sys
import time

from aircraft_scenarios import apply_overrides, load_scenario
from testbed.flight.simulate import fly_truth
from testbed.flight.session import build_fdm, quiet_jsbsim


def bare_stepping(spec) -> float:
    """Wall time of the bare ``run()`` loop for the scenario's settle + duration, s."""
    with quiet_jsbsim() as log:
        fdm = build_fdm(spec, log)
        n = int(round((spec.duration_s + spec.settle_time_s) * spec.rate_hz))
        run = fdm.run
        t0 = time.perf_counter()
        for _ in range(n):
            run()
        return time.perf_counter() - t0


def main(name: str = "level") -> None:
    spec = apply_overrides(load_scenario(name), ["duration_s=120", "rate_hz=200"])
    sim_s = spec.duration_s + spec.settle_time_s
    bare = statistics.median(bare_stepping(spec) for _ in range(5))
    full = []
    for _ in range(5):
        t0 = time.perf_counter()
        fly_truth(spec)
        full.append(time.perf_counter() - t0)
    truth = statistics.median(full)
    print(f"scenario {name}: {sim_s:g} s simulated at {spec.rate_hz:g} Hz "
          f"({int(sim_s * spec.rate_hz)} steps), median of 5")
    print(f"  bare JSBSim stepping : {bare:7.3f} s wall = {sim_s / bare:7.0f} x real time")
    print(f"  fly_truth (all)      : {truth:7.3f} s wall = {sim_s / truth:7.0f} x real time "
          f"(includes load + trim)")
    print(f"  overhead fly_truth / bare = {truth / bare:.2f}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
