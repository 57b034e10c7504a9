"""The search space of a design: manoeuvre parameters inside the aircraft's envelope and the
filter settings, as an optimiser trial suggests them.

The space is built so that every suggestion is a commanded schedule the envelope accepts: the
wing-rock frequency is drawn as a fraction of the highest the aircraft's roll-rate limit and roll
bandwidth allow at the drawn amplitude, and the S-turn's time per bank as the roll reversal plus
at least 5 s at bank (:mod:`aircraft_scenarios.spec`). Whether the *flown* record stays inside
the limits is checked after the flight (:mod:`testbed.design.flyability`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from testbed.design.candidate import PATTERNS, Candidate

__all__ = ["SCHEMES", "PERIODS_S", "HANDLINGS", "Space", "space_for", "suggest"]

#: Matching schemes searched: the key schemes of the studies.
SCHEMES = ("velocity", "attitude", "velocity+attitude", "angular-rate")
#: Filter periods searched [s].
PERIODS_S = (0.05, 0.1, 0.2, 0.5)
#: Flexure handlings searched ("none" ignores a flexure that is there).
HANDLINGS = ("noise", "states")
#: Lowest wing-rock frequency searched [Hz] (a slower rock is a slow S-turn).
MIN_ROCK_HZ = 0.05
#: Time at bank an S-turn keeps after its roll reversal, as the envelope asks [s].
MIN_AT_BANK_S = 5.0


@dataclass(frozen=True)
class Space:
    """Ranges of the manoeuvre parameters for one platform (angles deg, rates deg/s, s, Hz)."""

    platform: str
    duration_s: float
    rock_deg: tuple[float, float]
    max_rock_hz: float
    max_roll_rate_dps: float
    rock_s: tuple[float, float]
    bank_deg: tuple[float, float]
    roll_rate_dps: tuple[float, float]
    extra_at_bank_s: tuple[float, float]

    def max_rock_hz_at(self, amplitude_deg):
        """Highest wing-rock frequency at an amplitude: roll-rate limit and bandwidth [Hz]."""
        return min(self.max_rock_hz, self.max_roll_rate_dps / (2 * math.pi * amplitude_deg))


def space_for(platform, duration_s):
    """The search space of a platform from its aircraft's envelope."""
    from aircraft_scenarios.envelope import envelope_for
    from testbed.design.candidate import PLATFORMS
    from aircraft_scenarios import load_scenario

    env = envelope_for(load_scenario(PLATFORMS[platform][0]).aircraft)
    # 90 % of the limits: the flown record overshoots its command a little.
    bank_hi = 0.9 * env.max_bank_deg
    return Space(platform=platform, duration_s=duration_s, rock_deg=(5.0, bank_hi),
                 max_rock_hz=0.9 * env.roll_bandwidth_hz,
                 max_roll_rate_dps=0.9 * env.max_roll_rate_dps,
                 rock_s=(20.0, 0.6 * duration_s), bank_deg=(10.0, bank_hi),
                 roll_rate_dps=(5.0, 0.9 * env.max_roll_rate_dps),
                 extra_at_bank_s=(MIN_AT_BANK_S, max(MIN_AT_BANK_S + 1.0, duration_s / 4)))


def suggest(trial, space):
    """A :class:`Candidate` drawn by an Optuna trial inside ``space``."""
    pattern = trial.suggest_categorical("pattern", PATTERNS)
    rock_deg = trial.suggest_float("rock_deg", *space.rock_deg)
    rock_frac = trial.suggest_float("rock_frac", 0.2, 1.0)
    rock_hz = round(max(MIN_ROCK_HZ, rock_frac * space.max_rock_hz_at(rock_deg)), 4)
    bank_deg = trial.suggest_float("bank_deg", *space.bank_deg)
    roll_rate = trial.suggest_float("roll_rate_dps", *space.roll_rate_dps)
    extra = trial.suggest_float("extra_at_bank_s", *space.extra_at_bank_s)
    rock_s = trial.suggest_float("rock_s", *space.rock_s)
    return Candidate(
        platform=space.platform, pattern=pattern, duration_s=space.duration_s,
        rock_deg=round(rock_deg, 2), rock_hz=rock_hz,
        # at least the four periods a sequence's wing-rock phase needs, rounded up
        rock_s=math.ceil(10.0 * max(rock_s, 4.0 / rock_hz)) / 10.0,
        bank_deg=round(bank_deg, 2), roll_rate_dps=round(roll_rate, 2),
        half_period_s=round(2 * bank_deg / roll_rate + extra, 1),
        scheme=trial.suggest_categorical("scheme", SCHEMES),
        filter_period_s=trial.suggest_categorical("filter_period_s", PERIODS_S),
        flexure_handling=trial.suggest_categorical("flexure_handling", HANDLINGS))
