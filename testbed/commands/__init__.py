"""Orchestrators behind the command line: fly, align, transfer."""

__all__ = ["align", "flight_picture", "fly", "run_dir", "transfer"]
