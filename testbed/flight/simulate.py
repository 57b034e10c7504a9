"""Fly a scenario in JSBSim and log the truth at every JSBSim step.

:func:`fly_truth` builds and trims an ``FGFDMExec`` (inside the call: it cannot be pickled),
flies the settle period and the manoeuvre with the Python pilots of
:mod:`aircraft_scenarios.controllers`, and returns the truth of the aircraft CG as a
``pandas.DataFrame`` in the testbed conventions (ENU, body RFU, SI; docs/conventions.md).

Timing (JSBSim 1.3.3 ``FGFDMExec::Run``: time is incremented, then Propagate integrates the
state from t[k-1] to t[k] with the derivatives computed at the end of the previous step, then
every other model - atmosphere, FCS, propulsion, aerodynamics, ground reactions, forces and
FGAccelerations - is evaluated on the new state). So after ``run()`` number k every logged
column belongs to the same instant t[k] = k dt:

- position, velocity, attitude, ``omega_ib``, ``omega_eb``: the integrated state at t[k];
- ``f`` (specific force) and ``omegadot_ib``: the derivatives JSBSim evaluated on the state at
  t[k] (with the controls set after row k-1), i.e. the values that Propagate uses to step from
  t[k] to t[k+1]. JSBSim's default integrators (verified on the logged truth by
  tests/test_flight.py::test_truth_is_jsbsim_integration_consistent):

  * ECI velocity, Adams-Bashforth 2: ``v_i[k+1] = v_i[k] + dt (1.5 a_i[k] - 0.5 a_i[k-1])``
    with ``a_i = C_b^i f_b + g_J2`` (residual < 1e-12 m/s per step in flight);
  * attitude quaternion (ECI), Euler on the rate at the start of the step: the rotation
    from t[k] to t[k+1] is ``omega_ib[k] dt`` (not the mid-point rate);
  * body rate, Euler: ``omega_ib[k+1] = omega_ib[k] + dt omegadot_ib[k]``;
  * ECI position, Adams-Bashforth 3 on the ECI velocity.

  An IMU increment over (t[k-1], t[k]] that reproduces this truth exactly is therefore
  ``dtheta = omega_ib[k-1] dt`` and, in the inertial frame, ``dt (1.5 f[k-1] - 0.5 f[k-2])``
  - the specific force of the row is aligned with the state of the row, and the interval's
  effective mean is about ``f(t[k-1] + dt/2)``.

``accelerations/a-pilot-*`` and ``accelerations/Nz`` are *not* used: FGAuxiliary computes them
before FGAccelerations in the same step (one step stale) and at the eye point.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd

import jsbsim

from aircraft_scenarios.controllers import PilotInput, Trim, make_pilot
from aircraft_scenarios.schedules import BANKING, BankSchedule, HeadingSchedule, SpeedSchedule
from aircraft_scenarios.spec import ScenarioSpec
from sinsalign.rotations import dcm_to_euler
from sinsalign.units import G0
from testbed.flight.frames import FT_TO_M, C_bn_from_jsbsim_euler
from testbed.flight.session import FlightError, NodeCache, build_fdm, quiet_jsbsim

__all__ = ["fly_truth", "TRUTH_COLUMNS", "TRAJECTORY_COLUMNS", "JSBSIM_GRAVITY", "FlightError"]

#: Trajectory format (docs/conventions.md) (the first ten columns of the truth table).
TRAJECTORY_COLUMNS = ["t_s", "lat_deg", "lon_deg", "h_m", "ve_mps", "vn_mps", "vu_mps",
                      "pitch_deg", "roll_deg", "yaw_deg"]

#: All columns of :func:`fly_truth`'s table, in order (``wow_<i>`` per wheel appended).
TRUTH_COLUMNS = TRAJECTORY_COLUMNS + [
    "omega_ib_x_radps", "omega_ib_y_radps", "omega_ib_z_radps",
    "omega_eb_x_radps", "omega_eb_y_radps", "omega_eb_z_radps",
    "f_x_mps2", "f_y_mps2", "f_z_mps2",
    "omegadot_ib_x_radps2", "omegadot_ib_y_radps2", "omegadot_ib_z_radps2",
    "ecef_x_m", "ecef_y_m", "ecef_z_m",
    "gravitation_mps2", "load_factor_g", "airspeed_mps", "alpha_deg", "beta_deg", "h_agl_m",
    "cmd_roll_deg", "cmd_heading_deg", "cmd_speed_mps", "throttle_norm", "wow_all",
]

#: JSBSim 1.3.3's default planet (FGInertial constructor; no bundled aircraft loads another):
#: WGS-84 ellipsoid, gravitation GM/r^2 with the J2 term ("gtWGS84"), no higher harmonics.
#: The centrifugal term is applied separately by FGAccelerations.
JSBSIM_GRAVITY = {
    "model": "WGS84-J2",
    "GM_m3ps2": 14.0764417572e15 * FT_TO_M ** 3,
    "J2": 1.08262982e-3,
    "a_m": 20925646.32546 * FT_TO_M,
    "b_m": 20855486.5951 * FT_TO_M,
    "omega_ie_radps": 7.292115e-5,
}

# JSBSim properties read at every step, in buffer order.
_PROPS = [
    "position/lat-geod-rad", "position/long-gc-rad", "position/geod-alt-ft",   # 0-2
    "velocities/v-east-fps", "velocities/v-north-fps", "velocities/v-down-fps",  # 3-5
    "attitude/phi-rad", "attitude/theta-rad", "attitude/psi-rad",             # 6-8
    "velocities/pi-rad_sec", "velocities/qi-rad_sec", "velocities/ri-rad_sec",  # 9-11
    "velocities/p-rad_sec", "velocities/q-rad_sec", "velocities/r-rad_sec",    # 12-14
    "forces/fbx-total-lbs", "forces/fby-total-lbs", "forces/fbz-total-lbs",    # 15-17
    "inertia/mass-slugs",                                                      # 18
    "accelerations/pidot-rad_sec2", "accelerations/qidot-rad_sec2",            # 19-20
    "accelerations/ridot-rad_sec2",                                            # 21
    "position/ecef-x-ft", "position/ecef-y-ft", "position/ecef-z-ft",          # 22-24
    "accelerations/gravity-ft_sec2", "velocities/vt-fps", "aero/alpha-rad",    # 25-27
    "aero/beta-rad", "position/h-agl-ft", "velocities/vg-fps",                 # 28-30
    "simulation/sim-time-sec", "fcs/throttle-pos-norm",                        # 31-32
]
_N_FIXED = len(_PROPS)


def _wheel_props(nodes: NodeCache) -> list[str]:
    """WOW properties of the wheels (JSBSim binds gear/unit[i]/WOW for BOGEY contacts)."""
    out = []
    for i in range(64):
        path = "gear/unit/WOW" if i == 0 else f"gear/unit[{i}]/WOW"
        if not nodes.has(path):
            break
        out.append(path)
    return out


class _Gusts:
    """First-order Gauss-Markov gusts, NED, ft/s (vertical sigma half the horizontal)."""

    def __init__(self, spec: ScenarioSpec) -> None:
        g = spec.gusts
        self.on = g.enabled
        self.rng = np.random.default_rng(g.seed)
        dt = spec.dt_s
        self.phi = math.exp(-dt / g.tau_s)
        sig = np.array([1.0, 1.0, 0.5]) * g.sigma_mps / FT_TO_M
        self.q = sig * math.sqrt(1.0 - self.phi ** 2)
        self.x = self.rng.standard_normal(3) * sig

    def step(self) -> np.ndarray:
        self.x = self.phi * self.x + self.q * self.rng.standard_normal(3)
        return self.x


def _trim_of(nodes: NodeCache) -> Trim:
    return Trim(aileron=nodes.get("fcs/aileron-cmd-norm"),
                elevator=nodes.get("fcs/elevator-cmd-norm"),
                rudder=nodes.get("fcs/rudder-cmd-norm"),
                throttle=nodes.get("fcs/throttle-cmd-norm"),
                theta=nodes.get("attitude/theta-rad"))


def fly_truth(spec: ScenarioSpec, *, progress=None) -> pd.DataFrame:
    """Fly ``spec`` in JSBSim and return the CG truth at every step.

    Parameters
    ----------
    spec : ScenarioSpec
    progress : callable, optional
        Called as ``progress(fraction)`` about once per simulated second.

    Returns
    -------
    pandas.DataFrame
        ``N + 1`` rows, ``N = round(duration_s * rate_hz)``; row k at ``t_s = k / rate_hz``
        (0 = end of the settle period). All columns float64, SI:

        - ``t_s`` time, s;
        - ``lat_deg``, ``lon_deg`` geodetic latitude / longitude, deg; ``h_m`` height above
          the WGS-84 ellipsoid (JSBSim ``position/geod-alt-ft``, not ``h-sl``), m;
        - ``ve_mps, vn_mps, vu_mps`` Earth-relative velocity, ENU, m/s;
        - ``pitch_deg, roll_deg, yaw_deg`` attitude of body RFU w.r.t. ENU,
          ``C_b^n = Rz(yaw) Rx(pitch) Ry(roll)``; pitch nose-up +, roll right-wing-down +,
          yaw counter-clockwise from North in (-180, 180] (heading = -yaw mod 360);
        - ``omega_ib_{x,y,z}_radps`` inertial angular rate, body RFU, rad/s;
          ``omega_eb_*`` the Earth-relative body rate (JSBSim p, q, r), RFU, rad/s;
        - ``f_{x,y,z}_mps2`` specific force at the CG, body RFU, m/s^2 (total non-gravitational
          force incl. resolved ground friction / mass; at rest about [0, 0, +9.8]);
        - ``omegadot_ib_*_radps2`` inertial angular acceleration (derivative of omega_ib in
          the body frame), RFU, rad/s^2;
        - ``ecef_{x,y,z}_m`` CG position, ECEF, m;
        - ``gravitation_mps2`` magnitude of JSBSim's J2 gravitation (no centrifugal), m/s^2;
        - ``load_factor_g`` = f_z / 9.80665; ``airspeed_mps``; ``alpha_deg``, ``beta_deg``;
          ``h_agl_m`` height of the CG above the terrain, m;
        - ``cmd_roll_deg`` (NaN when heading is held), ``cmd_heading_deg`` (clockwise from North),
          ``cmd_speed_mps`` the manoeuvre commands; ``throttle_norm`` throttle position;
        - ``wow_all`` 1.0 when every wheel touches the ground, and ``wow_<i>`` per wheel.

        ``DataFrame.attrs``: ``scenario`` (spec as dict), ``jsbsim_version``, ``rate_hz``,
        ``settle_s``, ``gravity`` (:data:`JSBSIM_GRAVITY`), ``trim``, ``wall_time_s``.

    Raises
    ------
    FlightError, TrimError
        JSBSim could not load, trim or fly the scenario (message names the cause).
    """
    wall0 = time.perf_counter()
    with quiet_jsbsim() as logger:
        fdm = build_fdm(spec, logger)
        nodes = NodeCache(fdm)
        trim = _trim_of(nodes)
        pilot = make_pilot(spec, trim)
        bank, heading, speed = BankSchedule(spec), HeadingSchedule(spec), SpeedSchedule(spec)
        wheels = _wheel_props(nodes)
        read = [nodes.node(p).get_double_value for p in _PROPS + wheels]
        set_ail = nodes.node("fcs/aileron-cmd-norm").set_double_value
        set_elev = nodes.node("fcs/elevator-cmd-norm").set_double_value
        set_rud = nodes.node("fcs/rudder-cmd-norm").set_double_value
        thr_nodes = [nodes.node(p).set_double_value for p in
                     ("fcs/throttle-cmd-norm", "fcs/throttle-cmd-norm[1]",
                      "fcs/throttle-cmd-norm[2]", "fcs/throttle-cmd-norm[3]")
                     if nodes.has(p)]
        set_steer = nodes.node("fcs/steer-cmd-norm").set_double_value
        set_bl = nodes.node("fcs/left-brake-cmd-norm").set_double_value
        set_br = nodes.node("fcs/right-brake-cmd-norm").set_double_value
        set_sb = nodes.node("fcs/speedbrake-cmd-norm").set_double_value
        gusts = _Gusts(spec)
        gust_set = [nodes.node(f"atmosphere/gust-{a}-fps").set_double_value
                    for a in ("north", "east", "down")]
        if spec.turbulence.severity > 0 and not spec.on_ground:
            nodes.set("atmosphere/turb-type", 3)
            nodes.set("atmosphere/turbulence/milspec/severity", spec.turbulence.severity)
            nodes.set("atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps",
                      spec.turbulence.windspeed_at_20ft_mps / FT_TO_M)

        dt = spec.dt_s
        n_settle = int(round(spec.settle_time_s * spec.rate_hz))
        n_log = int(round(spec.duration_s * spec.rate_hz))
        ncol = len(read)
        buf = np.empty((n_log + 1, ncol))
        cmd = np.empty((n_log + 1, 3))
        s = PilotInput()
        ground = spec.on_ground
        t_sim0 = nodes.get("simulation/sim-time-sec")
        every = max(int(spec.rate_hz), 1)
        run = fdm.run
        for k in range(-n_settle, n_log + 1):
            t = k * dt
            row = [f() for f in read]
            if k >= 0:
                buf[k] = row
                phi_c, _, _, kind = bank.at(t)
                cmd[k, 0] = phi_c if kind in BANKING else math.nan
                cmd[k, 1] = heading(t)[0]
                cmd[k, 2] = speed(t)[0]
                if progress is not None and k % every == 0:
                    progress(k / n_log)
            if k == n_log:
                break
            s.t = t
            s.phi, s.theta, s.psi = row[6], row[7], row[8]
            s.p, s.q, s.r = row[12], row[13], row[14]
            s.vt = row[26] * FT_TO_M
            s.vg = row[30] * FT_TO_M
            s.h = row[2] * FT_TO_M
            s.hdot = -row[5] * FT_TO_M
            s.beta = row[28]
            c = pilot.update(s)
            set_ail(c.aileron)
            set_elev(c.elevator)
            set_rud(c.rudder)
            for f in thr_nodes:
                f(c.throttle)
            if ground:
                set_steer(c.steer)
                set_bl(c.brake_left)
                set_br(c.brake_right)
            else:
                set_sb(c.speedbrake)
            if gusts.on:
                gn, ge, gd = gusts.step()
                gust_set[0](gn)
                gust_set[1](ge)
                gust_set[2](gd)
            if not run():
                raise FlightError(f"scenario {spec.name!r}: JSBSim stopped the simulation at "
                                  f"t={t:.3f} s "
                                  f"{logger.last_errors()}".strip())
            if not ground and (k % every == 0) and nodes.get("position/h-agl-ft") < 50.0:
                raise FlightError(f"scenario {spec.name!r}: {spec.aircraft} descended to the "
                                  f"ground at "
                                  f"t={t:.1f} s (controller lost the aircraft)")
        t_sim_log0 = t_sim0 + n_settle * dt
        sim_t = buf[:, 31] - t_sim_log0
        t_s = np.arange(n_log + 1) / spec.rate_hz
        if np.max(np.abs(sim_t - t_s)) > 1e-6:
            raise RuntimeError("JSBSim sim time drifted from k*dt (internal error)")
        if not np.all(np.isfinite(buf)):
            raise FlightError(f"scenario {spec.name!r}: JSBSim state became non-finite "
                              f"{logger.last_errors()}".strip())

    df = _truth_table(buf, cmd, t_s, len(wheels))
    df.attrs.update({
        "scenario": spec.model_dump(mode="json"),
        "jsbsim_version": jsbsim.__version__,
        "rate_hz": float(spec.rate_hz),
        "settle_s": n_settle * dt,
        "gravity": dict(JSBSIM_GRAVITY),
        "trim": {"aileron": trim.aileron, "elevator": trim.elevator, "rudder": trim.rudder,
                 "throttle": trim.throttle, "theta_rad": trim.theta},
        "wall_time_s": time.perf_counter() - wall0,
    })
    return df


def _truth_table(buf: np.ndarray, cmd: np.ndarray, t_s: np.ndarray, n_wheels: int
                 ) -> pd.DataFrame:
    """Convert the raw JSBSim buffer (FRD/NED, ft) to the truth table (RFU/ENU, SI)."""
    C_bn = C_bn_from_jsbsim_euler(buf[:, 6], buf[:, 7], buf[:, 8])
    pitch, roll, yaw = dcm_to_euler(C_bn)
    mass = buf[:, 18]
    fx, fy, fz = (buf[:, 15 + i] / mass * FT_TO_M for i in range(3))   # lbf/slug = ft/s^2
    cols = {
        "t_s": t_s,
        "lat_deg": np.degrees(buf[:, 0]),
        "lon_deg": np.degrees(buf[:, 1]),
        "h_m": buf[:, 2] * FT_TO_M,
        "ve_mps": buf[:, 3] * FT_TO_M,
        "vn_mps": buf[:, 4] * FT_TO_M,
        "vu_mps": -buf[:, 5] * FT_TO_M,
        "pitch_deg": np.degrees(pitch),
        "roll_deg": np.degrees(roll),
        "yaw_deg": np.degrees(yaw),
        "omega_ib_x_radps": buf[:, 10], "omega_ib_y_radps": buf[:, 9],
        "omega_ib_z_radps": -buf[:, 11],
        "omega_eb_x_radps": buf[:, 13], "omega_eb_y_radps": buf[:, 12],
        "omega_eb_z_radps": -buf[:, 14],
        "f_x_mps2": fy, "f_y_mps2": fx, "f_z_mps2": -fz,
        "omegadot_ib_x_radps2": buf[:, 20], "omegadot_ib_y_radps2": buf[:, 19],
        "omegadot_ib_z_radps2": -buf[:, 21],
        "ecef_x_m": buf[:, 22] * FT_TO_M, "ecef_y_m": buf[:, 23] * FT_TO_M,
        "ecef_z_m": buf[:, 24] * FT_TO_M,
        "gravitation_mps2": buf[:, 25] * FT_TO_M,
        "load_factor_g": -fz / G0,
        "airspeed_mps": buf[:, 26] * FT_TO_M,
        "alpha_deg": np.degrees(buf[:, 27]),
        "beta_deg": np.degrees(buf[:, 28]),
        "h_agl_m": buf[:, 29] * FT_TO_M,
        "cmd_roll_deg": np.degrees(cmd[:, 0]),
        "cmd_heading_deg": np.degrees(cmd[:, 1]) % 360.0,
        "cmd_speed_mps": cmd[:, 2],
        "throttle_norm": buf[:, 32],
    }
    wow = buf[:, _N_FIXED:_N_FIXED + n_wheels]
    cols["wow_all"] = (np.all(wow > 0.5, axis=1) if n_wheels else np.zeros(len(t_s))
                       ).astype(float)
    for i in range(n_wheels):
        cols[f"wow_{i}"] = (wow[:, i] > 0.5).astype(float)
    return pd.DataFrame(cols)
