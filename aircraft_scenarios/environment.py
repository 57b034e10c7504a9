"""The scenario's environment: steady wind, gusts and JSBSim turbulence (SI units; headings
clockwise from North in degrees; conventions: docs/conventions.md)."""

from __future__ import annotations

from pydantic import Field

from aircraft_scenarios.base import Model

__all__ = ["Wind", "Gusts", "Turbulence"]


class Wind(Model):
    """Steady wind, constant with height.

    Attributes
    ----------
    speed_mps : float
        Wind speed, m/s, 0..30.
    from_deg : float
        Direction the wind blows FROM, clockwise from North, deg (meteorological), 0..360.
    """

    speed_mps: float = Field(0.0, ge=0.0, le=30.0)
    from_deg: float = Field(0.0, ge=0.0, lt=360.0)


class Gusts(Model):
    """Random gusts added to the wind (first-order Gauss-Markov per NED axis, set each step).

    Works on the ground (unlike JSBSim's MIL-F-8785C turbulence, which needs airspeed).

    Attributes
    ----------
    enabled : bool
        Gusts on/off. Off by default (parked, taxi and airborne alike).
    sigma_mps : float
        Standard deviation of each horizontal gust component, m/s (vertical: half of it).
    tau_s : float
        Correlation time, s.
    seed : int
        Seed of the gust generator and of JSBSim's turbulence random generator.
    """

    enabled: bool = False
    sigma_mps: float = Field(2.0, gt=0.0, le=15.0)
    tau_s: float = Field(2.0, gt=0.0, le=100.0)
    seed: int = Field(1, ge=0)


class Turbulence(Model):
    """JSBSim MIL-F-8785C turbulence (``atmosphere/turb-type`` 3), airborne manoeuvres only.

    Attributes
    ----------
    severity : int
        Probability-of-exceedance index 0..7 (0 = off, 3 = moderate, 6 = severe).
    windspeed_at_20ft_mps : float
        Wind speed 20 ft above ground that scales low-altitude turbulence, m/s.
    """

    severity: int = Field(0, ge=0, le=7)
    windspeed_at_20ft_mps: float = Field(7.7, ge=0.0, le=40.0)
