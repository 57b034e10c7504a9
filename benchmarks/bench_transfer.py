"""Benchmark: transfer alignment with the largest state model, in multiples of real time.

A 60 s synthetic flight (200 m/s, wing rock and heading weave, 5 m lever arm,
light flexure) at 100 Hz, built with the helpers of ``tests/test_transfer.py``;
:func:`sinsalign.transfer.transfer_align` with the 23-state ``flexure`` model,
``velocity+attitude`` matching (6 rows), 0.1 s filter period. Median wall time of
5 runs, printed as seconds and as simulated seconds per wall second (target >= 60).

Run: ``python benchmarks/bench_transfer.py``.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from test_transfer import LEVER, LIGHT_FLEX, WEAVE, make_run, priors  # noqa: E402

from sinsalign.transfer import transfer_align  # noqa: E402

DURATION_S = 60.0


def main() -> None:
    slave, master, nav, truth = make_run(0, duration_s=DURATION_S, flexure=LIGHT_FLEX, **WEAVE)
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        res = transfer_align(slave, master, nav, LEVER, "velocity+attitude", priors(),
                             model="flexure", flexure=LIGHT_FLEX, filter_period_s=0.1,
                             truth=truth)
        times.append(time.perf_counter() - t0)
    wall = statistics.median(times)
    err = res.summary()["mu_error_arcmin"]
    print(f"transfer_align 23 states, {DURATION_S:g} s at 100 Hz, T = 0.1 s: "
          f"{wall:.3f} s wall, {DURATION_S / wall:.0f}x real time "
          f"(final mu error {[round(e, 3) for e in err]} arcmin)")


if __name__ == "__main__":
    main()
