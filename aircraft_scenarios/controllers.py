"""Manoeuvre controllers (the "pilots") flying the bundled JSBSim aircraft.

The bundled models have no autopilot usable for these manoeuvres, so simple feedback laws on
aileron, elevator, rudder, throttle (and nose-wheel steering and brakes on the ground) do it.
The pilots see a :class:`PilotInput` in JSBSim conventions (body FRD rates, true heading
clockwise from North, SI units) and return normalised JSBSim commands; no JSBSim import here.

Measured JSBSim 1.3.3 control signs: aileron +  -> roll right; elevator + -> nose down;
rudder + -> nose left (positive sideslip); steer + -> turn right.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from aircraft_scenarios.schedules import (BANKING, BankSchedule, HeadingSchedule, SpeedSchedule,
                                          wrap_pi)
from aircraft_scenarios.spec import ScenarioSpec
from sinsalign.units import G0

__all__ = ["PilotInput", "Surfaces", "Controls", "Trim", "PID", "ParkedPilot", "TaxiPilot",
           "AirGains", "AIR_GAINS", "AirPilot", "make_pilot"]


def _clamp(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


@dataclass
class PilotInput:
    """What a pilot sees at logging time ``t`` (s). JSBSim conventions, SI units.

    phi, theta, psi : roll (right wing down +), pitch (nose up +), true heading (clockwise
    from North), rad. p, q, r : body FRD angular rate relative to Earth, rad/s. vt : true
    airspeed, m/s. vg : ground speed, m/s. h : height above the ellipsoid, m. hdot : vertical
    speed (up +), m/s. beta : sideslip, rad.
    """

    t: float = 0.0
    phi: float = 0.0
    theta: float = 0.0
    psi: float = 0.0
    p: float = 0.0
    q: float = 0.0
    r: float = 0.0
    vt: float = 0.0
    vg: float = 0.0
    h: float = 0.0
    hdot: float = 0.0
    beta: float = 0.0


@dataclass
class Surfaces:
    """Aileron, elevator, rudder and throttle positions, normalised as JSBSim's
    ``fcs/*-cmd-norm`` (what the trim sets and every pilot commands)."""

    aileron: float = 0.0
    elevator: float = 0.0
    rudder: float = 0.0
    throttle: float = 0.0


@dataclass
class Controls(Surfaces):
    """Normalised JSBSim commands (``fcs/*-cmd-norm``): the surfaces plus steering, brakes and
    speed brake."""

    steer: float = 0.0
    brake_left: float = 0.0
    brake_right: float = 0.0
    speedbrake: float = 0.0


@dataclass
class Trim(Surfaces):
    """Trimmed control positions and pitch attitude ``theta`` [rad] (from JSBSim's trim)."""

    theta: float = 0.0


@dataclass
class PID:
    """PI(D) on an error with anti-windup clamp of the integral.

    ``out = kp e + ki int(e) + kd edot``; ``int(e)`` clamped to ``+-i_limit / ki``.
    """

    kp: float
    ki: float = 0.0
    kd: float = 0.0
    i_limit: float = math.inf
    integral: float = field(default=0.0)

    def step(self, e: float, edot: float, dt: float) -> float:
        """Advance by ``dt`` with error ``e`` and error rate ``edot``; return the output."""
        if self.ki:
            self.integral += e * dt
            lim = self.i_limit / abs(self.ki)
            self.integral = _clamp(self.integral, -lim, lim)
        return self.kp * e + self.ki * self.integral + self.kd * edot


class ParkedPilot:
    """Brakes set, throttle at idle (engine running), controls neutral."""

    def __init__(self, spec: ScenarioSpec, trim: Trim) -> None:
        self.c = Controls(brake_left=1.0, brake_right=1.0, throttle=0.0)

    def update(self, s: PilotInput) -> Controls:
        """Constant controls."""
        return self.c


class TaxiPilot:
    """Ground speed by throttle and brakes, heading by nose-wheel steering.

    Steering: feed-forward of the commanded turn rate (measured c172p yaw-rate gain
    r / (steer V) = 0.092 rad/m) plus feedback on heading error and yaw rate. Elevator held
    slightly nose-down so the nose wheel stays loaded (weight on all wheels throughout).
    """

    STEER_GAIN = 0.092  # c172p: yaw rate per (unit steer * ground speed), rad/m

    def __init__(self, spec: ScenarioSpec, trim: Trim, dt: float) -> None:
        self.dt = dt
        self.speed = SpeedSchedule(spec)
        self.heading = HeadingSchedule(spec)
        self.v_pid = PID(kp=0.25, ki=0.08, i_limit=0.5)
        self.c = Controls(elevator=0.1)

    def update(self, s: PilotInput) -> Controls:
        """One control step at ``s.t``."""
        c = self.c
        v_c, a_c = self.speed(s.t)
        psi_c, r_c = self.heading(s.t)
        v = max(s.vg, 0.5)
        e_psi = wrap_pi(psi_c - s.psi)
        steer = r_c / (self.STEER_GAIN * v) + (2.0 * e_psi + 0.8 * (r_c - s.r)) / (self.STEER_GAIN * v)
        c.steer = _clamp(steer, -1.0, 1.0)
        ev = v_c - s.vg
        thr = 0.02 + 0.2 * a_c + self.v_pid.step(ev, 0.0, self.dt)
        if thr < 0.0:
            brake = _clamp(-4.0 * thr, 0.0, 1.0)
            self.v_pid.integral = max(self.v_pid.integral, -0.2 / self.v_pid.ki)
        else:
            brake = 0.0
        c.throttle = _clamp(thr, 0.0, 1.0)
        c.brake_left = c.brake_right = brake
        return c


@dataclass(frozen=True)
class AirGains:
    """Gains of :class:`AirPilot` for one aircraft (what differs between airframes).

    Attributes
    ----------
    roll_gain_dps : float
        Measured steady roll rate per unit ``fcs/aileron-cmd-norm`` in the linear range,
        deg/s; the roll feed-forward inverts it.
    roll_tau_s : float
        Measured time constant of the roll-rate response to an aileron step, s.
    k_phi, ki_phi, i_phi : float
        Bank-angle PI: aileron per rad of bank error, per rad s, and the integral's clamp
        (aileron units).
    k_p : float
        Aileron per rad/s of roll-rate error.
    k_theta, k_q : float
        Elevator per rad of pitch-attitude error and per rad/s of pitch-rate error.
    """

    roll_gain_dps: float
    roll_tau_s: float
    k_phi: float
    ki_phi: float
    i_phi: float
    k_p: float
    k_theta: float
    k_q: float


#: Pilot gains per aircraft (every key of ``aircraft_scenarios.envelope.ENVELOPES`` flown in
#: the air), from the roll response to an aileron step after trim, p = G/(tau s + 1) aileron.
#: 737 at 200 m/s: G = 49 deg/s, tau = 0.45 s (linear up to 0.5 aileron). A-4 at 150-215 m/s,
#: 1.5-4.5 km: G = 134-193 deg/s, tau = 0.20-0.22 s (linear to full aileron); the bank loop
#: gain k_phi G is 9.7 /s against the 737's 5.1 /s, the same fraction of 1/tau; the 737's
#: pitch gains hold the A-4's height within 12 m in 60 deg banks over its range.
AIR_GAINS: dict[str, AirGains] = {
    "737": AirGains(roll_gain_dps=49.0, roll_tau_s=0.45, k_phi=6.0, ki_phi=1.0, i_phi=0.2,
                    k_p=2.5, k_theta=4.0, k_q=3.0),
    "A4": AirGains(roll_gain_dps=185.0, roll_tau_s=0.21, k_phi=3.0, ki_phi=0.3, i_phi=0.06,
                   k_p=1.0, k_theta=4.0, k_q=3.0),
}


class AirPilot:
    """Altitude, speed and heading hold with a bank-angle tracker (gains: :data:`AIR_GAINS`).

    Roll: ``aileron = ff phidot_c + k_phi (phi_c - phi) + k_p (phidot_c - p) + k_i int``;
    heading hold (level, accel-decel) commands bank from the heading error. Yaw: sideslip
    feedback and a yaw damper about the coordinated-turn rate. Pitch: altitude -> vertical
    speed -> pitch attitude (with integral and a bank feed-forward) -> elevator with pitch-rate
    damping about the turn rate. Speed: PI on true airspeed with acceleration feed-forward on
    throttle; speed brakes when idle is not enough.
    """

    def __init__(self, spec: ScenarioSpec, trim: Trim, dt: float) -> None:
        self.dt = dt
        self.trim = trim
        self.bank = BankSchedule(spec)
        self.speed = SpeedSchedule(spec)
        self.heading = HeadingSchedule(spec)
        self.h_c = spec.alt_m
        g = AIR_GAINS[spec.aircraft]
        # roll rate p = G/(tau s + 1) aileron: the feed-forward inverts it
        self.roll_ff = 1.0 / math.radians(g.roll_gain_dps)
        self.roll_tau = g.roll_tau_s
        self.roll_pid = PID(kp=g.k_phi, ki=g.ki_phi, i_limit=g.i_phi)
        self.k_p = g.k_p
        self.beta_pid = PID(kp=4.0, ki=2.0, i_limit=0.3)
        self.k_r = 2.0
        self.vs_pid = PID(kp=0.8, ki=0.25, i_limit=0.1)    # rad of pitch per (m/s / V)
        self.k_theta = g.k_theta
        self.k_q = g.k_q
        self.k_bank_theta = 0.05
        self.v_pid = PID(kp=0.05, ki=0.01, i_limit=0.4)
        self.thr_ff = 0.35   # throttle per m/s^2 of commanded acceleration
        self.c = Controls(**{f.name: getattr(trim, f.name) for f in fields(Surfaces)})

    def update(self, s: PilotInput) -> Controls:
        """One control step at ``s.t``."""
        c, dt, tr = self.c, self.dt, self.trim
        v = max(s.vt, 1.0)
        # --- roll
        phi_c, phid_c, phidd_c, kind = self.bank.at(s.t)
        if kind in BANKING:
            if kind == "wing-rock":
                psi_c, _ = self.heading(s.t)
                phi_c += _clamp(0.5 * wrap_pi(psi_c - s.psi), -0.035, 0.035)
        else:
            psi_c, _ = self.heading(s.t)
            phi_c = _clamp(1.5 * wrap_pi(psi_c - s.psi), -0.17, 0.17)
        e_phi = phi_c - s.phi
        ail = tr.aileron + self.roll_ff * (phid_c + self.roll_tau * phidd_c)
        ail += self.k_p * (phid_c - s.p)
        ail += self.roll_pid.step(e_phi, 0.0, dt)
        c.aileron = _clamp(ail, -1.0, 1.0)
        # --- yaw
        r_turn = G0 * math.sin(s.phi) * math.cos(s.theta) / v
        rud = tr.rudder - self.beta_pid.step(s.beta, 0.0, dt) + self.k_r * (s.r - r_turn)
        c.rudder = _clamp(rud, -1.0, 1.0)
        # --- pitch / altitude
        cphi = max(math.cos(s.phi), 0.5)
        hdot_c = _clamp(0.15 * (self.h_c - s.h), -8.0, 8.0)
        theta_c = tr.theta + hdot_c / v + self.vs_pid.step((hdot_c - s.hdot) / v, 0.0, dt)
        theta_c += self.k_bank_theta * (1.0 / cphi - 1.0)
        q_turn = G0 * math.sin(s.phi) * math.tan(s.phi) * math.cos(s.theta) / v
        elev = tr.elevator - self.k_theta * (theta_c - s.theta) + self.k_q * (s.q - q_turn)
        c.elevator = _clamp(elev, -1.0, 1.0)
        # --- speed
        v_c, a_c = self.speed(s.t)
        thr = tr.throttle + self.thr_ff * a_c + self.v_pid.step(v_c - s.vt, 0.0, dt)
        c.throttle = _clamp(thr, 0.0, 1.0)
        c.speedbrake = _clamp(-0.5 * (v_c - s.vt + 3.0), 0.0, 1.0) if thr <= 0.0 else 0.0
        return c


def make_pilot(spec: ScenarioSpec, trim: Trim):
    """The pilot flying ``spec``'s manoeuvre (an object with ``update(PilotInput)``)."""
    if spec.manoeuvre == "parked":
        return ParkedPilot(spec, trim)
    if spec.manoeuvre == "taxi":
        return TaxiPilot(spec, trim, spec.dt_s)
    return AirPilot(spec, trim, spec.dt_s)
