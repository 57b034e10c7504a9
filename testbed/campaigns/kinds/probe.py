"""The ``probe`` run kind: a synthetic load for measuring the runner and checking a cluster."""

from __future__ import annotations

import time

from pydantic import Field

from testbed.campaigns.kinds.base import KindParams, RunOutput


class ProbeParams(KindParams):
    """Parameters of a ``probe`` run."""

    n: int = Field(1, ge=1, le=10_000_000)
    sleep_s: float = Field(0.0, ge=0.0, le=3600.0)
    fail_message: str | None = None
    label: str = ""


def run_probe(p, rng):
    """Draw ``n`` standard normals, sleep, then fail with ``fail_message`` if it is set."""
    x = rng.standard_normal(p.n)
    time.sleep(p.sleep_s)
    if p.fail_message is not None:
        raise RuntimeError(p.fail_message)
    return RunOutput({"mean": float(x.mean()), "first": float(x[0])})
