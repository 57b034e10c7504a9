"""Orchestrators behind the command line: fly, align, transfer."""
