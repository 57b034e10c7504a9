"""Manoeuvre and filter design: the fastest flyable way to align to a target accuracy.

:mod:`.candidate` (a manoeuvre and filter settings, as a scenario), :mod:`.flyability` (the
flown record against the aircraft's limits), :mod:`.search` (covariance screening by an
optimiser, then Monte-Carlo confirmation on the campaign runner).
"""
