"""Whether a flown record stayed inside the aircraft's limits and tracked its command.

The limits are the aircraft's envelope (:mod:`aircraft_scenarios.envelope`, documented per
aircraft there): peak load factor, bank and roll rate; the tracking tolerances are those the
manoeuvre controllers are tuned to (bank within 10 % of the commanded amplitude, height within
30 m of the start). A commanded schedule inside the envelope can still overshoot when flown,
so the flown truth, not the command, decides.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BANK_TRACK_TOL", "HEIGHT_TOL_M", "ROLL_RATE_MARGIN", "Flyability", "flyability"]

#: RMS bank error allowed, as a fraction of the largest commanded bank [-].
BANK_TRACK_TOL = 0.10
#: Largest height excursion from the start allowed [m].
HEIGHT_TOL_M = 30.0
#: Flown roll rate allowed above the commanded-rate limit (an S-turn's roll-in overshoots
#: its commanded rate by up to 15 % on the A-4, envelope.py) [-].
ROLL_RATE_MARGIN = 1.15


@dataclass(frozen=True)
class Flyability:
    """Peak values of a flown record and the verdict against the aircraft's limits.

    Attributes
    ----------
    peak_load_factor_g, peak_bank_deg, peak_roll_rate_dps, height_excursion_m : float
    bank_track_rms : float
        RMS of (commanded - flown) bank over the largest commanded bank [-].
    flyable : bool
    reason : str
        The first limit exceeded, "" when flyable.
    """

    peak_load_factor_g: float
    peak_bank_deg: float
    peak_roll_rate_dps: float
    height_excursion_m: float
    bank_track_rms: float
    flyable: bool
    reason: str

    def metrics(self):
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def flyability(flight, envelope):
    """Check a flown record against an aircraft's envelope.

    Parameters
    ----------
    flight : DataFrame
        The truth table of :func:`testbed.flight.simulate.fly_truth` (``load_factor_g``,
        ``roll_deg``, ``omega_eb_y_radps`` (roll rate about the forward axis), ``h_m``,
        ``cmd_roll_deg``).
    envelope : aircraft_scenarios.envelope.AircraftEnvelope

    Returns
    -------
    Flyability
    """
    n = flight["load_factor_g"].to_numpy()
    roll = flight["roll_deg"].to_numpy()
    rate = np.degrees(np.abs(flight["omega_eb_y_radps"].to_numpy()))
    h = flight["h_m"].to_numpy()
    cmd = flight["cmd_roll_deg"].to_numpy()
    held = np.isfinite(cmd)
    amp = float(np.max(np.abs(cmd[held]))) if held.any() else 0.0
    track = (float(np.sqrt(np.mean((cmd[held] - roll[held]) ** 2))) / amp
             if amp > 0.0 else 0.0)
    peaks = dict(peak_load_factor_g=float(n.max()), peak_bank_deg=float(np.abs(roll).max()),
                 peak_roll_rate_dps=float(rate.max()),
                 height_excursion_m=float(np.abs(h - h[0]).max()), bank_track_rms=track)
    limits = (
        (peaks["peak_load_factor_g"], envelope.max_load_factor_g, "load factor", "g"),
        (peaks["peak_bank_deg"], envelope.max_bank_deg * (1 + BANK_TRACK_TOL), "bank", "deg"),
        (peaks["peak_roll_rate_dps"], envelope.max_roll_rate_dps * ROLL_RATE_MARGIN,
         "roll rate", "deg/s"),
        (peaks["height_excursion_m"], HEIGHT_TOL_M, "height excursion", "m"),
        (track, BANK_TRACK_TOL, "RMS bank tracking error / amplitude", ""),
    )
    reason = next((f"{name} {value:.3g} {unit} above {limit:.3g} {unit}".replace("  ", " ")
                   for value, limit, name, unit in limits if limit > 0 and value > limit), "")
    return Flyability(**peaks, flyable=not reason, reason=reason)
