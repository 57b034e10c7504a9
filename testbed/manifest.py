"""Provenance of a run directory: ``manifest.json`` (inputs, versions, git revision), and the
code stamp of every campaign run (:func:`code_stamp`)."""

from __future__ import annotations

import hashlib
import subprocess
from functools import lru_cache
from importlib import metadata
from pathlib import Path

PACKAGES = ("sins-testbed", "jsbsim", "numpy", "scipy", "pandas", "pyarrow", "pydantic")


def versions():
    """Installed versions of the packages a result depends on."""
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def git_revision():
    """The project's git revision and whether tracked files differ from it."""
    root = Path(__file__).resolve().parents[1]

    def git(*args):
        return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()

    try:
        return {"revision": git("rev-parse", "HEAD"),
                "dirty": git("status", "--porcelain", "--untracked-files=no") != ""}
    except (OSError, subprocess.SubprocessError):
        return {"revision": None, "dirty": None}


#: The packages whose sources make a run's result (the reports only read results).
CODE_PACKAGES = ("sinsalign", "aircraft_scenarios", "testbed")


@lru_cache(maxsize=1)
def source_hash():
    """SHA-256 (first 16 hex digits) of the sources that make results: every ``.py`` and
    ``.toml`` file of :data:`CODE_PACKAGES`, by relative path and content. Two trees with the
    same hash compute the same runs, whatever git says (an installed copy has no git)."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for package in CODE_PACKAGES:
        for path in sorted((root / package).rglob("*")):
            if path.suffix in (".py", ".toml") and path.is_file():
                digest.update(str(path.relative_to(root)).encode() + b"\0")
                digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


@lru_cache(maxsize=1)
def code_stamp():
    """What made a result: the sources' hash and the git revision (with its dirty flag)."""
    return {"source_hash": source_hash(), **git_revision()}


def provenance():
    """Versions and git revision, as every manifest and ``campaign.json`` records them."""
    return {"versions": versions(), "git": git_revision()}


def write_manifest(out_dir, command, inputs, **extra):
    """Write ``out_dir/manifest.json`` atomically; returns the manifest."""
    from sinsalign.io import write_json  # loads pandas: only when a manifest is written

    manifest = {"command": command, "inputs": inputs, **extra, **provenance()}
    write_json(manifest, Path(out_dir) / "manifest.json", indent=2, default=str)
    return manifest
