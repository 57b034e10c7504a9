"""Campaigns: grid files, run kinds, the resumable runner, storage, built-in studies."""

__all__ = ["kinds", "runner", "spec", "storage", "studies"]
