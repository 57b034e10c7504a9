"""Command schedules of the manoeuvres, as functions of the logging time t (s).

t = 0 is the first logged row; the settle period before it has t < 0. Angles in rad, speeds in
m/s, headings clockwise from North (JSBSim/pilot convention; the truth table converts).

The airborne schedules run through the scenario's phases (:attr:`ScenarioSpec.phases`: one
for a single manoeuvre, several for a sequence), each on its own clock tau = t - (phase
start); the settle period belongs to the first phase, anything after the record's end to the
last. How phases join (bank and speed continuous) is documented on
:class:`~aircraft_scenarios.manoeuvres.Phase`.
"""

from __future__ import annotations

import bisect
import math

import numpy as np
from scipy.integrate import trapezoid

from aircraft_scenarios.manoeuvres import Phase
from aircraft_scenarios.spec import ScenarioSpec
from sinsalign.units import G0

__all__ = ["BANKING", "BankSchedule", "SpeedSchedule", "HeadingSchedule", "wrap_pi"]

#: Manoeuvres that command bank (the others hold heading with it).
BANKING = ("wing-rock", "s-turn")


def wrap_pi(a: float) -> float:
    """Wrap an angle to [-pi, pi), rad."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _hann(x: float) -> tuple[float, float]:
    """Raised-cosine ramp 0 -> 1 over x in [0, 1] (0 below, 1 above) and its x-derivative."""
    if x <= 0.0:
        return 0.0, 0.0
    if x >= 1.0:
        return 1.0, 0.0
    return 0.5 - 0.5 * math.cos(math.pi * x), 0.5 * math.pi * math.sin(math.pi * x)


class _Timeline:
    """The phases of a scenario on the logging clock: which phase a time t is in."""

    def __init__(self, spec: ScenarioSpec) -> None:
        self.phases: tuple[Phase, ...] = spec.phases
        starts = np.concatenate([[0.0], np.cumsum([p.duration_s for p in self.phases])])
        self.starts = [float(s) for s in starts[:-1]]
        self.settle_s = spec.settle_time_s
        self.consts = [_constants(p) for p in self.phases]
        self.single = len(self.phases) == 1

    def at(self, t: float) -> tuple[int, Phase, float]:
        """(index, phase, tau) of logging time t; tau < 0 in the settle period."""
        if self.single:
            return 0, self.phases[0], t
        i = max(bisect.bisect_right(self.starts, t) - 1, 0)
        return i, self.phases[i], t - self.starts[i]

    def is_last(self, i: int) -> bool:
        """True for the sequence's last phase (it does not hand over to another)."""
        return i == len(self.phases) - 1


def _constants(ph: Phase) -> tuple[float, ...]:
    """A phase's schedule constants in SI (computed once: the pilot asks at every step).

    wing-rock: (A [rad], w [rad/s], period [s]); s-turn: (bank [rad], half period [s],
    roll rate [rad/s]); accel-decel: (speed change [m/s], acceleration [m/s^2], hold [s],
    ramp time [s]); level: ().
    """
    if ph.manoeuvre == "wing-rock":
        f = ph.wing_rock.frequency_hz
        return math.radians(ph.wing_rock.amplitude_deg), 2.0 * math.pi * f, 1.0 / f
    if ph.manoeuvre == "s-turn":
        st = ph.s_turn
        return math.radians(st.bank_deg), st.half_period_s, math.radians(st.roll_rate_dps)
    if ph.manoeuvre == "accel-decel":
        ad = ph.accel_decel
        return (ad.speed_change_mps, ad.accel_mps2, ad.hold_s,
                ad.speed_change_mps / ad.accel_mps2)
    return ()


class BankSchedule:
    """Commanded bank angle phi_c(t) and its rate (rad, rad/s); right wing down positive.

    wing-rock: ``g(tau) A sin(2 pi f tau)``. The amplitude envelope g (raised cosine): the
    first phase ramps up from zero over the first half of the settle time, so the logged
    record starts in the steady oscillation; a later phase ramps up over its first period;
    a phase followed by another ramps down over its last period (bank and roll rate reach 0
    at its end). s-turn: 0 until tau = 0, then +bank, -bank, ... each for ``half_period_s``,
    reversals at ``roll_rate_dps``; followed by another phase, the bank is limited to
    ``roll_rate_dps (duration_s - tau)`` so that it rolls out to wings level by the phase's
    end. Other manoeuvres: heading hold (:meth:`active_at` False).
    """

    def __init__(self, spec: ScenarioSpec) -> None:
        self.line = _Timeline(spec) if spec.phases else None
        # the pilot and the logger ask at each step's t: answered once
        self._t, self._now = math.nan, (0.0, 0.0, 0.0, None)

    def active_at(self, t: float) -> bool:
        """True when the manoeuvre at t commands bank (otherwise the pilot holds heading)."""
        return self.at(t)[3] in BANKING

    def kind_at(self, t: float) -> str | None:
        """The manoeuvre flown at t (None on the ground)."""
        return self.at(t)[3]

    def __call__(self, t: float) -> tuple[float, float]:
        """(phi_c, phidot_c) at logging time t."""
        now = self.at(t)
        return now[0], now[1]

    def accel(self, t: float) -> float:
        """Commanded roll acceleration, rad/s^2 (a wing rock at full amplitude; 0 otherwise)."""
        return self.at(t)[2]

    def at(self, t: float) -> tuple[float, float, float, str | None]:
        """(phi_c [rad], phidot_c [rad/s], phiddot_c [rad/s^2], manoeuvre) at logging time t
        (the manoeuvre commands bank when it is in :data:`BANKING`, None on the ground)."""
        if t != self._t:
            self._t, self._now = t, self._evaluate(t)
        return self._now

    def _evaluate(self, t: float) -> tuple[float, float, float, str | None]:
        if self.line is None:
            return 0.0, 0.0, 0.0, None
        i, ph, tau = self.line.at(t)
        kind, last = ph.manoeuvre, self.line.is_last(i)
        c = self.line.consts[i]
        if kind == "wing-rock":
            A, w, period = c
            g, gdot = self._envelope(i, ph.duration_s, period, tau, last)
            sw, cw = math.sin(w * tau), math.cos(w * tau)
            phidd = -A * w * w * sw if g >= 1.0 else 0.0
            return g * A * sw, A * (g * w * cw + gdot * sw), phidd, kind
        if kind == "s-turn":
            phi, phid = _s_turn(c, tau)
            if last:
                return phi, phid, 0.0, kind
            rate = c[2]
            cap = rate * max(ph.duration_s - tau, 0.0)
            if abs(phi) <= cap:
                return phi, phid, 0.0, kind
            sgn = 1.0 if phi > 0.0 else -1.0
            return sgn * cap, -sgn * rate, 0.0, kind
        return 0.0, 0.0, 0.0, kind

    def _envelope(self, i: int, duration_s: float, period: float, tau: float, last: bool
                  ) -> tuple[float, float]:
        """Wing-rock amplitude envelope g (0..1) at phase time tau and its rate, 1/s."""
        if i == 0:
            ramp_s = 0.5 * self.line.settle_s
            if ramp_s <= 0.0:
                g, gdot = 1.0, 0.0
            else:
                g, gdot = _hann((tau + self.line.settle_s) / ramp_s)
                gdot /= ramp_s
        else:
            g, gdot = _hann(tau / period)
            gdot /= period
        if not last:
            h, hdot = _hann((duration_s - tau) / period)
            g, gdot = g * h, gdot * h - g * hdot / period
        return g, gdot


def _s_turn(c: tuple[float, ...], tau: float) -> tuple[float, float]:
    """The S-turn's bank and bank rate at phase time tau (rad, rad/s), wings level before 0;
    ``c`` its :func:`_constants`."""
    if tau <= 0.0:
        return 0.0, 0.0
    B, T, rate = c
    k = int(tau // T)
    target = B if k % 2 == 0 else -B
    start = 0.0 if k == 0 else -target
    tau_k = tau - k * T
    t_roll = abs(target - start) / rate
    if tau_k < t_roll:
        sgn = 1.0 if target > start else -1.0
        return start + sgn * rate * tau_k, sgn * rate
    return target, 0.0


class SpeedSchedule:
    """Commanded speed v_c(t) and acceleration (m/s, m/s^2).

    accel-decel: hold ``hold_s`` at ``speed_mps``, accelerate at ``accel_mps2`` by
    ``speed_change_mps``, hold, decelerate back, repeat; followed by another phase, the
    speed excess is limited to ``accel_mps2 (duration_s - tau)`` so that it is back at
    ``speed_mps`` by the phase's end. taxi: ramp from rest to ``speed_mps`` at
    ``taxi.accel_mps2`` starting at the beginning of the settle period. Otherwise constant.
    """

    def __init__(self, spec: ScenarioSpec) -> None:
        self.v0 = spec.speed_mps
        self.settle_s = spec.settle_time_s
        self.taxi_accel = spec.taxi.accel_mps2 if spec.manoeuvre == "taxi" else None
        varies = any(p.manoeuvre == "accel-decel" for p in spec.phases)
        self.line = _Timeline(spec) if varies else None

    def __call__(self, t: float) -> tuple[float, float]:
        """(v_c, vdot_c) at logging time t."""
        if self.taxi_accel is not None:
            v = self.taxi_accel * max(t + self.settle_s, 0.0)
            if v < self.v0:
                return v, self.taxi_accel
            return self.v0, 0.0
        if self.line is None:
            return self.v0, 0.0
        i, ph, tau = self.line.at(t)
        if ph.manoeuvre != "accel-decel":
            return self.v0, 0.0
        c = self.line.consts[i]
        dv, a = _accel_decel(c, tau)
        if not self.line.is_last(i):
            cap = c[1] * max(ph.duration_s - tau, 0.0)
            if dv > cap:
                dv, a = cap, -c[1]
        return self.v0 + dv, a


def _accel_decel(c: tuple[float, ...], tau: float) -> tuple[float, float]:
    """Speed above ``speed_mps`` and acceleration of the accel-decel cycle at phase time tau;
    ``c`` its :func:`_constants`."""
    if tau <= 0.0:
        return 0.0, 0.0
    dv, a, hold, t_ramp = c
    tau = tau % (2.0 * (hold + t_ramp))
    if tau < hold:
        return 0.0, 0.0
    tau -= hold
    if tau < t_ramp:
        return a * tau, a
    tau -= t_ramp
    if tau < hold:
        return dv, 0.0
    tau -= hold
    return dv - a * tau, -a


class HeadingSchedule:
    """Commanded true heading (clockwise from North) and its rate (rad, rad/s).

    Taxi: the initial heading changed by each turn of ``taxi.turns`` at ``turn_rate_dps``.
    Airborne: constant through each phase (held on average by a wing rock, by the bank in
    level and accel-decel phases; an S-turn does not hold it). The first phase's is the
    initial heading; each later phase's adds the heading change the commanded bank of the
    phases before it makes in coordinated turns at ``speed_mps`` (the integral of
    ``g tan(phi_c) / v``), so a phase after S-turns holds the heading they left, not the
    initial one.
    """

    #: Sampling interval of the turn-rate integral, s (a tenth of the fastest roll reversal).
    STEP_S = 0.05

    def __init__(self, spec: ScenarioSpec) -> None:
        self.psi0 = math.radians(spec.heading_deg)
        self.turns: list[tuple[float, float]] = []
        self.rate = 0.0
        self.line = None
        if spec.manoeuvre == "taxi":
            self.turns = [(tn.at_s, math.radians(tn.delta_deg)) for tn in spec.taxi.turns]
            self.rate = math.radians(spec.taxi.turn_rate_dps)
        elif len(spec.phases) > 1:
            self.line = _Timeline(spec)
            self.psi_phase = self._phase_headings(spec)

    def _phase_headings(self, spec: ScenarioSpec) -> list[float]:
        bank = BankSchedule(spec)
        out, psi = [], self.psi0
        for start, ph in zip(self.line.starts, self.line.phases):
            out.append(psi)
            if ph.manoeuvre in BANKING:
                n = max(int(math.ceil(ph.duration_s / self.STEP_S)), 1)
                t = np.linspace(start, start + ph.duration_s, n + 1)
                phi = np.array([bank(x)[0] for x in t[:-1]] + [bank(t[-1] - 1e-9)[0]])
                psi += trapezoid(G0 * np.tan(phi) / spec.speed_mps, t)
        return out

    def __call__(self, t: float) -> tuple[float, float]:
        """(psi_c, psidot_c) at logging time t."""
        if self.line is not None:
            return wrap_pi(self.psi_phase[self.line.at(t)[0]]), 0.0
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
