"""Flight envelopes of the aircraft the manoeuvre controllers are tuned for.

The numbers are deliberately conservative fractions of what the bundled JSBSim models can do,
so that a scenario that passes validation is one the Python controllers fly to the tolerances the
tests check (bank within 10 %, altitude within 30 m, taxi speed within 2 m/s).

Measured on jsbsim 1.3.3 (full-aileron step after trim):
737 at 200 m/s, 3000 m: steady roll rate 53 deg/s, so 30 deg/s is allowed for a commanded
schedule (about 55 % of full authority, leaving the rest to the feedback loop).
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass

__all__ = ["AircraftEnvelope", "ENVELOPES", "bundled_aircraft", "envelope_for"]


@dataclass(frozen=True)
class AircraftEnvelope:
    """What one aircraft may be asked to fly.

    Attributes
    ----------
    name : str
        JSBSim model name (directory under ``aircraft/``).
    airborne : bool
        The airborne controllers (level, s-turn, wing-rock, accel-decel) are tuned for it.
    ground : bool
        The ground controllers (parked, taxi) are tuned for it.
    v_air_min_mps, v_air_max_mps : float
        True-airspeed range of the airborne manoeuvres, m/s.
    alt_air_min_m, alt_air_max_m : float
        Height range (above the WGS-84 ellipsoid) of the airborne manoeuvres, m.
    max_roll_rate_dps : float
        Largest roll rate a commanded bank schedule may ask for, deg/s.
    max_bank_deg : float
        Largest commanded bank angle, deg.
    roll_bandwidth_hz : float
        Highest wing-rock frequency, Hz (the closed roll loop tracks to 10 % below it).
    max_accel_mps2 : float
        Largest commanded along-track acceleration/deceleration in flight, m/s^2.
    v_taxi_min_mps, v_taxi_max_mps : float
        Ground-speed range of the taxi manoeuvre, m/s.
    max_taxi_lat_accel_mps2 : float
        Largest lateral acceleration (speed * turn rate) in taxi turns, m/s^2.
    """

    name: str
    airborne: bool
    ground: bool
    v_air_min_mps: float = 0.0
    v_air_max_mps: float = 0.0
    alt_air_min_m: float = 300.0
    alt_air_max_m: float = 0.0
    max_roll_rate_dps: float = 0.0
    max_bank_deg: float = 0.0
    roll_bandwidth_hz: float = 0.0
    max_accel_mps2: float = 0.0
    v_taxi_min_mps: float = 0.0
    v_taxi_max_mps: float = 0.0
    max_taxi_lat_accel_mps2: float = 0.0


ENVELOPES: dict[str, AircraftEnvelope] = {
    "737": AircraftEnvelope(
        name="737", airborne=True, ground=False,
        v_air_min_mps=130.0, v_air_max_mps=240.0, alt_air_min_m=500.0, alt_air_max_m=10000.0,
        max_roll_rate_dps=30.0, max_bank_deg=45.0, roll_bandwidth_hz=0.4, max_accel_mps2=1.0,
    ),
    "c172p": AircraftEnvelope(
        name="c172p", airborne=False, ground=True,
        v_taxi_min_mps=3.0, v_taxi_max_mps=15.0, max_taxi_lat_accel_mps2=2.5,
    ),
}


@functools.lru_cache(maxsize=1)
def bundled_aircraft() -> tuple[str, ...]:
    """Names of the aircraft models bundled with the installed jsbsim package.

    Returns
    -------
    tuple of str
        Sorted model names ``X`` for which ``<root>/aircraft/X/X.xml`` exists.
    """
    import jsbsim  # local import: only the data directory is needed here

    root = os.path.join(jsbsim.get_default_root_dir(), "aircraft")
    names = []
    for entry in os.listdir(root):
        if os.path.isfile(os.path.join(root, entry, entry + ".xml")):
            names.append(entry)
    return tuple(sorted(names))


def envelope_for(aircraft: str) -> AircraftEnvelope | None:
    """Envelope of ``aircraft`` or ``None`` if no controller is tuned for it."""
    return ENVELOPES.get(aircraft)
