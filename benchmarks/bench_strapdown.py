"""Strapdown mechanisation speed: 600 s of 100 Hz increments, median of 5 runs.

Run: .venv/bin/python benchmarks/bench_strapdown.py
"""

import statistics
import time

import numpy as np

from sinsalign.profiles import swaying_base
from sinsalign.strapdown import increments_from_trajectory, strapdown

DURATION_S, RATE_HZ, RUNS = 600.0, 100.0, 5


def main():
    truth = swaying_base(0.6, 1.9, 100.0, (0.01, 0.02, 0.3), DURATION_S, RATE_HZ,
                         sway_amplitude=np.radians([1.0, 1.0, 1.0]))
    t, dtheta, dv = increments_from_trajectory(truth)
    walls_fwd, walls_inv = [], []
    for _ in range(RUNS):
        t1 = time.perf_counter()
        strapdown(t, dtheta, dv, truth.at(0))
        t2 = time.perf_counter()
        increments_from_trajectory(truth)
        t3 = time.perf_counter()
        walls_fwd.append(t2 - t1)
        walls_inv.append(t3 - t2)
    for name, walls in (("strapdown", walls_fwd), ("increments_from_trajectory", walls_inv)):
        wall = statistics.median(walls)
        print(f"{name:28s} {DURATION_S:.0f} s at {RATE_HZ:.0f} Hz: median {wall:.3f} s "
              f"({DURATION_S / wall:.0f}x real time; runs {', '.join(f'{w:.3f}' for w in walls)})")


if __name__ == "__main__":
    main()
