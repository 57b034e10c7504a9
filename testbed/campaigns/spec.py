"""Campaign files: a grid of runs of one run kind, times Monte-Carlo seeds.

A campaign file (TOML)::

    name = "static-demo"
    kind = "static"            # a run kind of testbed.campaigns.kinds
    seed = 2024                # campaign seed: SeedSequence(seed).spawn(seeds)
    seeds = 10                 # Monte-Carlo seeds per grid point

    [fixed]                    # parameters shared by every run
    duration_s = 300.0

    [[grid]]                   # a sub-grid: the Cartesian product of its lists
    method = ["coarse", "pi", "kf"]
    grade = ["navigation", "tactical"]

    [[grid]]                   # more sub-grids are added to the union
    method = ["kf"]
    passes = [3]

``grid`` may also be a single table (``[grid]``). Every point of every
sub-grid, merged with ``fixed``, is validated by the kind's parameter model,
so a misspelt field or an impossible value is a one-line :class:`CampaignError`
naming where it is (``fixed.duration_s`` or ``grid[1].passes``).

Seeds: seed index i of every grid point gets the i-th child of
``SeedSequence(seed)``. Grid points thus share their random streams (common
random numbers), which makes comparisons between methods paired, and adding
seeds keeps the earlier ones. Unseeded kinds (deterministic analyses) run
once per point.

A run's id is a hash of its kind, the kind's version, its validated
parameters (defaults filled in) and its seed, so it is the same whichever
campaign asks for it: the runner skips runs whose results exist.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from sinsalign.errors import InputError

from testbed.campaigns.kinds import get_kind

#: Length of a run id (hex digits of a SHA-256).
RUN_ID_LEN = 16


class CampaignError(InputError):
    """Malformed campaign: one line naming the field."""


class Campaign(BaseModel):
    """A campaign specification (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
    kind: str
    description: str = ""
    seed: int = Field(0, ge=0, lt=2**63)
    seeds: int = Field(1, ge=1, le=100_000)
    fixed: dict[str, Any] = {}
    grid: list[dict[str, list]] = [{}]

    @field_validator("kind")
    @classmethod
    def _known_kind(cls, value):
        get_kind(value)
        return value

    @field_validator("grid", mode="before")
    @classmethod
    def _grid_list(cls, value):
        return [value] if isinstance(value, dict) else value

    @field_validator("grid")
    @classmethod
    def _grid_values(cls, value):
        if not value:
            raise ValueError("needs at least one sub-grid")
        for i, sub in enumerate(value):
            for key, values in sub.items():
                if not values:
                    raise ValueError(f"grid[{i}].{key} is an empty list")
        return value


@dataclass(frozen=True)
class RunSpec:
    """One run: what a worker needs to compute it (picklable, JSON-able).

    Attributes
    ----------
    run_id : str
        Hash of kind, version, params and seed.
    point_id : str
        Hash of kind, version and params only: the runs of one grid point
        (its Monte-Carlo seeds) share it.
    kind : str
    params : dict
        Validated parameters with defaults filled in (JSON types).
    seed_index : int
    seed_entropy : int
    spawn_key : tuple of int
    """

    run_id: str
    point_id: str
    kind: str
    params: dict
    seed_index: int
    seed_entropy: int
    spawn_key: tuple

    def rng(self):
        """The run's random generator: its own, independent stream."""
        return np.random.default_rng(np.random.SeedSequence(self.seed_entropy,
                                                            spawn_key=self.spawn_key))

    def seed_dict(self):
        return {"index": self.seed_index, "entropy": self.seed_entropy,
                "spawn_key": list(self.spawn_key)}


def _hash(obj):
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:RUN_ID_LEN]


def _first_error(exc):
    """(location, message) of a pydantic error, as one line."""
    err = exc.errors()[0]
    where = ".".join(str(x) for x in err["loc"])
    return where, err["msg"].replace("Value error, ", "")


def parse_campaign(data, source="campaign"):
    """Validate a campaign mapping (e.g. parsed TOML) into a :class:`Campaign`."""
    try:
        campaign = Campaign.model_validate(data)
    except ValidationError as exc:
        where, msg = _first_error(exc)
        raise CampaignError(f"{source}: {where or 'campaign'}: {msg}") from None
    expand(campaign, source)  # every point must be valid before anything runs
    return campaign


def load_campaign(path):
    """Read and validate a campaign TOML file."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise CampaignError(f"campaign file {path} not found") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise CampaignError(f"{path}: invalid TOML: {exc}") from None
    except OSError as exc:
        raise CampaignError(f"campaign file {path}: cannot read: {exc.strerror}") from None
    return parse_campaign(data, str(path))


def _points(campaign, source):
    """Validated parameter dicts of every grid point, in grid order, without duplicates."""
    kind = get_kind(campaign.kind)
    seen, points = set(), []
    for i, sub in enumerate(campaign.grid):
        both = sorted(set(sub) & set(campaign.fixed))
        if both:
            raise CampaignError(f"{source}: grid[{i}].{both[0]} is also in [fixed]")
        keys = list(sub)
        for combo in itertools.product(*(sub[k] for k in keys)):
            raw = {**campaign.fixed, **dict(zip(keys, combo))}
            try:
                params = kind.params.model_validate(raw).model_dump(mode="json")
            except ValidationError as exc:
                where, msg = _first_error(exc)
                block = "fixed" if where.split(".")[0] in campaign.fixed else f"grid[{i}]"
                label = f"{block}.{where}" if where else f"grid[{i}] point {_label(combo, keys)}"
                raise CampaignError(f"{source}: {label}: {msg}") from None
            key = json.dumps(params, sort_keys=True)
            if key not in seen:
                seen.add(key)
                points.append(params)
    return points


def _label(combo, keys):
    return "{" + ", ".join(f"{k}={v!r}" for k, v in zip(keys, combo)) + "}"


def _file_digests(params):
    """SHA-256 of the files a point's parameters name (e.g. a grade file ``FILE.toml``): a
    run depends on the file's contents, not only on its path."""
    digests = {}
    for key, value in params.items():
        if isinstance(value, str) and value.endswith(".toml") and Path(value).is_file():
            digests[key] = hashlib.sha256(Path(value).read_bytes()).hexdigest()
    return digests


def expand(campaign, source="campaign"):
    """All runs of a campaign: grid points x seeds, as :class:`RunSpec` (point-major).

    The run and point ids hash the kind, its version, the parameters and the contents of the
    files they name (:func:`_file_digests`), so editing a grade file makes new runs."""
    kind = get_kind(campaign.kind)
    n_seeds = campaign.seeds if kind.seeded else 1
    children = np.random.SeedSequence(campaign.seed).spawn(n_seeds)
    specs = []
    for params in _points(campaign, source):
        point = {"kind": kind.name, "version": kind.version, "params": params}
        files = _file_digests(params)
        if files:   # only then: the ids of runs without files stay what they were
            point["files"] = files
        point_id = _hash(point)
        for i, child in enumerate(children):
            seed = [int(child.entropy), list(child.spawn_key)] if kind.seeded else None
            specs.append(RunSpec(run_id=_hash({**point, "seed": seed}), point_id=point_id,
                                 kind=kind.name, params=params, seed_index=i,
                                 seed_entropy=int(child.entropy),
                                 spawn_key=tuple(child.spawn_key)))
    return specs
