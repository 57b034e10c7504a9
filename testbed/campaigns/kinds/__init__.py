"""Run kinds: what one run of a campaign computes.

A run kind is a pydantic parameter model (``extra='forbid'``, so a misspelt
field is an error naming it) and a function ``run(params, rng) -> RunOutput``.
The function builds everything it needs itself -- it runs in a worker process
or on a Dask worker, and nothing unpicklable (a JSBSim ``FGFDMExec``) may
cross that boundary -- and draws every random number from ``rng``, so a run
is reproduced exactly by its parameters and seed.

Kinds, one module each: ``static`` (self-alignment on a static, swaying or
two-position base), ``observability`` (the static / two-position observability
analysis; deterministic, so it ignores the seed), ``transfer`` (transfer alignment
on a JSBSim flight), ``design`` (a manoeuvre-design candidate flown and aligned) and
``probe`` (a synthetic load for the runner). To add a kind:
write its module (a :class:`KindParams` model and a run function), register it in
:data:`KINDS` and give it a :data:`KIND_VERSION`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from sinsalign.errors import InputError
from testbed.campaigns.kinds.base import KindParams, RunOutput
from testbed.campaigns.kinds.design import DesignParams, run_design_kind
from testbed.campaigns.kinds.observability import ObservabilityParams, run_observability
from testbed.campaigns.kinds.probe import ProbeParams, run_probe
from testbed.campaigns.kinds.static import StaticParams, run_static
from testbed.campaigns.kinds.transfer import TransferParams, run_transfer_kind

__all__ = ["KIND_VERSION", "KINDS", "DesignParams", "KindParams", "ObservabilityParams", "ProbeParams",
           "RunKind", "RunOutput", "StaticParams", "TransferParams", "get_kind"]

#: Output schema version of the run kinds' results; part of every run id, so
#: bumping it after a change of what a kind computes invalidates stored runs.
KIND_VERSION = {"design": 1, "static": 3, "observability": 2, "probe": 1, "transfer": 3}


@dataclass(frozen=True)
class RunKind:
    """A registered run kind: its parameter model, its function, whether it is seeded."""

    name: str
    params: type
    run: Callable
    seeded: bool = True

    @property
    def version(self):
        return KIND_VERSION[self.name]


KINDS = {k.name: k for k in (
    RunKind("static", StaticParams, run_static),
    RunKind("observability", ObservabilityParams, run_observability, seeded=False),
    RunKind("transfer", TransferParams, run_transfer_kind),
    RunKind("probe", ProbeParams, run_probe),
    RunKind("design", DesignParams, run_design_kind),
)}


def get_kind(name):
    """The run kind called ``name``; an :class:`InputError` naming the known ones."""
    try:
        return KINDS[name]
    except KeyError:
        raise InputError(f"unknown run kind {name!r}; use one of {', '.join(KINDS)}") from None
