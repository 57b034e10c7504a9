"""Benchmark: transfer alignment with the largest state models, in multiples of real time.

A 60 s synthetic flight (200 m/s, wing rock and heading weave, 5 m lever arm,
light flexure) at 100 Hz, built with the helpers of ``tests/sinsalign/transfer/conftest.py``;
:func:`sinsalign.transfer.transfer_align` with the ``flexure`` model,
``velocity+attitude`` matching (6 rows), 0.1 s filter period: 29 states with a
bias-only slave (``sensor_errors="bias"``: 23 plus the master's attitude and velocity
errors) and 47 with the full tactical error set (``"bias+scale"``, the largest model).
Median wall time of 5 runs, printed as seconds and as simulated seconds per wall second
(target >= 200).

Run: ``python benchmarks/bench_transfer.py``.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "sinsalign" / "transfer"))

from conftest import LEVER, LIGHT_FLEX, WEAVE, make_run, priors  # noqa: E402

from sinsalign.transfer import transfer_align  # noqa: E402

DURATION_S = 60.0
CASES = (("bias", "bias"), ("bias+scale", "all"))   # sensor_errors, slave errors simulated


def run_case(sensor_errors, slave_errors):
    """Median wall time [s] and the last result of one case."""
    slave, master, nav, truth = make_run(0, duration_s=DURATION_S, flexure=LIGHT_FLEX,
                                         slave_errors=slave_errors, **WEAVE)
    prior = priors(scale_errors=slave_errors == "all")
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        res = transfer_align(slave, master, nav, LEVER, "velocity+attitude", prior,
                             model="flexure", flexure=LIGHT_FLEX, filter_period_s=0.1,
                             truth=truth, sensor_errors=sensor_errors)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), res


def main() -> None:
    for sensor_errors, slave_errors in CASES:
        wall, res = run_case(sensor_errors, slave_errors)
        err = res.summary()["mu_error_arcmin"]
        print(f"transfer_align {len(res.sigma0)} states ({sensor_errors}), {DURATION_S:g} s "
              f"at 100 Hz, T = 0.1 s: {wall:.3f} s wall, {DURATION_S / wall:.0f}x real time "
              f"(final mu error {[round(e, 3) for e in err]} arcmin)")


if __name__ == "__main__":
    main()
