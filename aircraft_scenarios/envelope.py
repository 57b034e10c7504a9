"""Flight envelopes of the aircraft the manoeuvre controllers are tuned for.

The numbers are deliberately conservative fractions of what the bundled JSBSim models can do,
so that a scenario that passes validation is one the Python controllers fly to the tolerances the
tests check (bank within 10 %, altitude within 30 m, taxi speed within 2 m/s).

Measured on jsbsim 1.3.3 (full-aileron step after trim):
737 at 200 m/s, 3000 m: steady roll rate 53 deg/s, so 30 deg/s is allowed for a commanded
schedule (about 55 % of full authority, leaving the rest to the feedback loop).

The fighter is the A-4 (Skyhawk), chosen among the bundled fighters (f16, f15, T38, A4, F4N;
all trim at 150-215 m/s, 1.5-4.5 km) because it flies the bank schedules cleanly:

- A4: full-aileron steady roll rate 138 deg/s at 150 m/s, 1.5 km (the slowest corner; 186 at
  200 m/s, 3 km, 193 at 215 m/s, 4.5 km), linear in the aileron, time constant 0.21 s; with
  its own bank gains it tracks a 30 deg, 0.4 Hz wing rock (75 deg/s, beyond the 70 allowed)
  within 3 % and 60 deg banks rolled at 45 deg/s within 4.3 %, holding height within 12 m
  and speed within 2.3 m/s over the corners of its speed and height range.
- f16: it trims wherever the others do (engines started or not); its full trim fails from
  its own initialisation file ``reset00`` (at rest on the runway: JSBSim's F-16 scripts
  start there and take off) and where lift runs out (80 m/s at 6 km, 100 m/s at 9 km:
  "wdot doesn't appear to be trimmable"). Its fly-by-wire takes the lateral stick as a
  roll-rate command (about 150 deg/s per unit, 0.12 s), but the bundled model's flaperon
  mixer (``fcs/flaperon-summer`` adds ``-fcs/aileron-speed-compensated`` of both wings)
  turns every roll command into a symmetric flap deflection that changes lift
  (``CLDflaps``): a 30 deg/s roll-in drops the load factor from 1 g to -1.3 g within 0.1 s,
  and a 0.3 Hz wing rock swings it between -0.3 and 2.4 g. A wing rock on it measures the
  model's artefact, not a manoeuvre.
- f15: full-aileron roll rate only 39 deg/s at 150 m/s (no margin for a fighter wing rock).
- T38, F4N: slower roll response (0.32-0.38 s); 5-8 % wing-rock amplitude error with the
  737's loops (the A-4 flew 3 % with them before its own gains).

Its load-factor limit is 3 g (the A-4 is stressed for +8 g): the pitch loop holds altitude
in banks up to 60 deg (2 g steady); the flight tests check the whole record against it.
Accelerations along track are not measured on it (``accel-decel`` is refused).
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
    max_load_factor_g : float
        Largest load factor a flown record may show, g (0: not stated). The largest bank
        ``max_bank_deg`` needs ``1 / cos(max_bank_deg)`` steady.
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
    max_load_factor_g: float = 0.0
    roll_bandwidth_hz: float = 0.0
    max_accel_mps2: float = 0.0
    v_taxi_min_mps: float = 0.0
    v_taxi_max_mps: float = 0.0
    max_taxi_lat_accel_mps2: float = 0.0


ENVELOPES: dict[str, AircraftEnvelope] = {
    "737": AircraftEnvelope(
        # load factor: 2 g, well inside the 737's +2.5 g limit load; its 45 deg bank limit
        # needs 1.41 g steady
        name="737", airborne=True, ground=False,
        v_air_min_mps=130.0, v_air_max_mps=240.0, alt_air_min_m=500.0, alt_air_max_m=10000.0,
        max_roll_rate_dps=30.0, max_bank_deg=45.0, max_load_factor_g=2.0, roll_bandwidth_hz=0.4,
        max_accel_mps2=1.0,
    ),
    "A4": AircraftEnvelope(
        # roll rate: 70 deg/s = 51 % of the full-aileron 138 deg/s at the slowest corner (an
        # S-turn's roll-in overshoots the commanded rate by up to 15 %; a wing rock by 1 %);
        # bandwidth: 25 deg at 0.5 Hz flown within 1 % at 150 m/s, 1.5 km
        name="A4", airborne=True, ground=False,
        v_air_min_mps=150.0, v_air_max_mps=215.0, alt_air_min_m=1500.0, alt_air_max_m=4500.0,
        max_roll_rate_dps=70.0, max_bank_deg=60.0, max_load_factor_g=3.0,
        roll_bandwidth_hz=0.5, max_accel_mps2=0.0,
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
