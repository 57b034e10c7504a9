"""Command schedules of the manoeuvres, as functions of the logging time t (s).

t = 0 is the first logged row; the settle period before it has t < 0. Angles in rad, speeds in
m/s, headings clockwise from North (JSBSim/pilot convention; the truth table converts).
"""

from __future__ import annotations

import math

from aircraft_scenarios.spec import ScenarioSpec

__all__ = ["BankSchedule", "SpeedSchedule", "HeadingSchedule", "wrap_pi"]


def wrap_pi(a: float) -> float:
    """Wrap an angle to [-pi, pi), rad."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class BankSchedule:
    """Commanded bank angle phi_c(t) and its rate (rad, rad/s); right wing down positive.

    wing-rock: ``A sin(2 pi f t)`` for t >= 0; during the settle period the same sine with an
    amplitude ramped up from zero over the first half of the settle time, so the logged record
    starts in the steady oscillation. s-turn: 0 until t = 0, then +bank, -bank, ... each for
    ``half_period_s``, reversals at ``roll_rate_dps``. Other manoeuvres: None (heading hold).
    """

    def __init__(self, spec: ScenarioSpec) -> None:
        self.kind = spec.manoeuvre
        self.settle_s = spec.settle_time_s
        if self.kind == "wing-rock":
            self.A = math.radians(spec.wing_rock.amplitude_deg)
            self.w = 2.0 * math.pi * spec.wing_rock.frequency_hz
        elif self.kind == "s-turn":
            self.B = math.radians(spec.s_turn.bank_deg)
            self.T = spec.s_turn.half_period_s
            self.rate = math.radians(spec.s_turn.roll_rate_dps)

    @property
    def active(self) -> bool:
        """True when the manoeuvre commands bank (otherwise the pilot holds heading)."""
        return self.kind in ("wing-rock", "s-turn")

    def __call__(self, t: float) -> tuple[float, float]:
        """(phi_c, phidot_c) at logging time t."""
        if self.kind == "wing-rock":
            g, gdot = self._ramp(t)
            sw, cw = math.sin(self.w * t), math.cos(self.w * t)
            return g * self.A * sw, self.A * (g * self.w * cw + gdot * sw)
        if self.kind == "s-turn":
            if t <= 0.0:
                return 0.0, 0.0
            k = int(t // self.T)
            target = self.B if k % 2 == 0 else -self.B
            start = 0.0 if k == 0 else -target
            tau = t - k * self.T
            t_roll = abs(target - start) / self.rate
            if tau < t_roll:
                sgn = 1.0 if target > start else -1.0
                return start + sgn * self.rate * tau, sgn * self.rate
            return target, 0.0
        return 0.0, 0.0

    def accel(self, t: float) -> float:
        """Commanded roll acceleration, rad/s^2 (wing-rock once ramped up; 0 otherwise)."""
        if self.kind == "wing-rock" and self._ramp(t)[0] >= 1.0:
            return -self.A * self.w * self.w * math.sin(self.w * t)
        return 0.0

    def _ramp(self, t: float) -> tuple[float, float]:
        """Amplitude envelope (0..1) of the wing-rock during the settle period and its rate."""
        ramp_s = 0.5 * self.settle_s
        s = t + self.settle_s
        if ramp_s <= 0.0 or s >= ramp_s:
            return 1.0, 0.0
        x = math.pi * max(s, 0.0) / ramp_s
        return 0.5 - 0.5 * math.cos(x), 0.5 * math.pi / ramp_s * math.sin(x)


class SpeedSchedule:
    """Commanded speed v_c(t) and acceleration (m/s, m/s^2).

    accel-decel: hold ``hold_s`` at ``speed_mps``, accelerate at ``accel_mps2`` by
    ``speed_change_mps``, hold, decelerate back, repeat. taxi: ramp from rest to ``speed_mps``
    at ``taxi.accel_mps2`` starting at the beginning of the settle period. Otherwise constant.
    """

    def __init__(self, spec: ScenarioSpec) -> None:
        self.kind = spec.manoeuvre
        self.v0 = spec.speed_mps
        self.settle_s = spec.settle_time_s
        if self.kind == "accel-decel":
            ad = spec.accel_decel
            self.dv, self.a, self.hold = ad.speed_change_mps, ad.accel_mps2, ad.hold_s
            self.t_ramp = self.dv / self.a
            self.period = 2.0 * (self.hold + self.t_ramp)
        elif self.kind == "taxi":
            self.a = spec.taxi.accel_mps2

    def __call__(self, t: float) -> tuple[float, float]:
        """(v_c, vdot_c) at logging time t."""
        if self.kind == "accel-decel":
            if t <= 0.0:
                return self.v0, 0.0
            tau = t % self.period
            if tau < self.hold:
                return self.v0, 0.0
            tau -= self.hold
            if tau < self.t_ramp:
                return self.v0 + self.a * tau, self.a
            tau -= self.t_ramp
            if tau < self.hold:
                return self.v0 + self.dv, 0.0
            tau -= self.hold
            return self.v0 + self.dv - self.a * tau, -self.a
        if self.kind == "taxi":
            s = t + self.settle_s
            v = self.a * max(s, 0.0)
            if v < self.v0:
                return v, self.a
            return self.v0, 0.0
        return self.v0, 0.0


class HeadingSchedule:
    """Commanded true heading (clockwise from North) and its rate (rad, rad/s).

    Taxi: the initial heading changed by each turn of ``taxi.turns`` at ``turn_rate_dps``.
    Airborne: the initial heading (held on average by the bank command).
    """

    def __init__(self, spec: ScenarioSpec) -> None:
        self.psi0 = math.radians(spec.heading_deg)
        self.turns: list[tuple[float, float]] = []
        self.rate = 0.0
        if spec.manoeuvre == "taxi":
            self.turns = [(tn.at_s, math.radians(tn.delta_deg)) for tn in spec.taxi.turns]
            self.rate = math.radians(spec.taxi.turn_rate_dps)

    def __call__(self, t: float) -> tuple[float, float]:
        """(psi_c, psidot_c) at logging time t."""
        psi, rate = self.psi0, 0.0
        for at, delta in self.turns:
            if t <= at:
                break
            dur = abs(delta) / self.rate
            if t < at + dur:
                sgn = 1.0 if delta > 0 else -1.0
                psi += sgn * self.rate * (t - at)
                rate = sgn * self.rate
                break
            psi += delta
        return wrap_pi(psi), rate
