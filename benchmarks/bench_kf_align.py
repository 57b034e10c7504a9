"""Speed of the 12-state Kalman fine alignment, strapdown included.

600 s of 100 Hz navigation-grade IMU data, filter period 0.1 s (6000 filter
steps): static base (Phi, Q discretised once) and swaying base (a batch of
Phi, Q per feedback segment). Prints the median wall time of 5 runs and the
ratio to real time; the target is >= 300x, the aim 1000x (< 0.6 s).

Run: ``.venv/bin/python benchmarks/bench_kf_align.py``
"""

import time

import numpy as np

from sinsalign import sensors
from sinsalign.io import ImuRecord
from sinsalign.static.kf import fine_align
from sinsalign.static.priors import AlignmentPriors
from sinsalign.profiles import swaying_base
from sinsalign.units import ARCMIN
from sinsalign.rotations import apply_misalignment
from sinsalign.strapdown import increments_from_trajectory

LAT, LON, H = np.radians(34.0), np.radians(108.0), 400.0
DURATION_S, RUNS = 600.0, 5


def _case(sway):
    grade = sensors.GRADES["navigation"]
    amplitude = np.radians([1.0, 1.0, 1.0]) if sway else np.zeros(3)
    truth = swaying_base(LAT, LON, H, np.radians([1.0, -2.0, 30.0]), DURATION_S,
                         sway_amplitude=amplitude)
    t, dtheta, dv = increments_from_trajectory(truth)
    rng = np.random.default_rng(0)
    dtheta, dv = sensors.corrupt(t, dtheta, dv, grade.draw(rng), grade, rng)
    C_bn0 = apply_misalignment(truth.C_bn[0], np.array([2.0, -3.0, 8.0]) * ARCMIN)
    priors = AlignmentPriors.from_grade(grade)
    return (ImuRecord(t, dtheta, dv), LAT, LON, H, C_bn0, priors), truth.t[0]


def main():
    for name, sway in (("static", False), ("swaying 1 deg", True)):
        args, t0 = _case(sway)
        times = []
        for _ in range(RUNS):
            tic = time.perf_counter()
            fine_align(*args, t0=t0, filter_period_s=0.1)
            times.append(time.perf_counter() - tic)
        median = float(np.median(times))
        print(f"{name:14s} {DURATION_S:.0f} s @ 100 Hz, T = 0.1 s: median {median:.3f} s "
              f"of {RUNS} runs -> {DURATION_S / median:.0f}x real time")


if __name__ == "__main__":
    main()
