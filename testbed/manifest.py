"""Provenance of a run directory: ``manifest.json`` (inputs, versions, git revision)."""

from __future__ import annotations

import subprocess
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


def provenance():
    """Versions and git revision, as every manifest and ``campaign.json`` records them."""
    return {"versions": versions(), "git": git_revision()}


def write_manifest(out_dir, command, inputs, **extra):
    """Write ``out_dir/manifest.json`` atomically; returns the manifest."""
    from sinsalign.io import write_json  # loads pandas: only when a manifest is written

    manifest = {"command": command, "inputs": inputs, **extra, **provenance()}
    write_json(manifest, Path(out_dir) / "manifest.json", indent=2, default=str)
    return manifest
