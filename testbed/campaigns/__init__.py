"""Campaigns: grid files, run kinds, the resumable runner, storage, built-in studies."""
