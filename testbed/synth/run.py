"""The synthesis of a fly run: CG flight -> master & slave truth -> IMUs -> master INS.

:func:`synthesize_run` takes a scenario and its CG flight table
(:func:`testbed.flight.simulate.fly_truth`, or :func:`synthetic_flight` without JSBSim) and
builds

* the master-IMU truth at ``sensors.master_offset_m`` from the CG (rigid body), vibrated by
  the engine-driven airframe vibration ``sensors.engine_vibration``
  (:func:`testbed.truth.vibration.airframe_vibration`, :func:`testbed.truth.slave.vibrated_truth`);
* the slave truth at the lever arm ``sensors.lever_arm_m`` with the mounting misalignment
  ``sensors.mu_arcmin``, wing flexure and vibration (:mod:`testbed.truth.flexure`), on the
  vibrating master, sampled ``factor`` times faster than JSBSim when the vibration needs it
  (at least :data:`SAMPLES_PER_CYCLE` samples per cycle of the highest wing or airframe
  vibration frequency);
* both IMUs' increments (:mod:`testbed.synth.imu`) and the master INS
  (:mod:`testbed.synth.master_ins`), and, with ``[master] bus_rate_hz``, the master INS as
  its data bus delivers it (:mod:`testbed.synth.bus`).

The master stays at the JSBSim rate (its truth is the JSBSim record's, every step): the
airframe vibration must have at least :data:`MASTER_SAMPLES_PER_CYCLE` master samples per
cycle (:func:`check_master_vibration`), which keeps the master increments' departure from
the exact integrals of the analytic vibration under 1 ug and 0.001 deg/h rms (see the
constant). The error-free master IMU still integrates back to its truth at rounding level
at any rate (the increments are the strapdown's exact inverse).

With ``sensors.imu_errors = false`` both IMUs are error-free and the master INS starts from
the exact truth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sinsalign import earth
from sinsalign.errors import InputError
from sinsalign.rotations import euler_to_dcm
from sinsalign.strapdown import NAV_COLUMNS, NavSolution
from sinsalign.units import ARCMIN
from sinsalign.vibration import BAND_HZ
from testbed.synth.bus import bus_nav
from testbed.synth.imu import SyntheticImu, sensor_rngs, synthesize_imu
from testbed.synth.master_ins import (InitialErrors, InitialErrorSigmas, baro_heights,
    draw_initial_errors, run_master_ins)
from testbed.truth.flexure import FlexureMotion, flexure_motion
from testbed.truth.slave import (fine_times, offset_truth, omega_ib_from_attitude, slave_truth,
    vibrated_truth)
from testbed.truth.vibration import AirframeVibration, airframe_vibration

__all__ = ["SAMPLES_PER_CYCLE", "MASTER_SAMPLES_PER_CYCLE", "OMEGA_COLUMNS", "FlyProducts",
           "synthesize_run", "slave_rate_factor", "check_master_vibration",
           "cg_truth_from_frame", "synthetic_flight"]

#: Minimum slave samples per cycle of the highest vibration frequency.
SAMPLES_PER_CYCLE = 10
#: Minimum master (JSBSim-rate) samples per cycle of the highest airframe vibration
#: frequency (half the Nyquist frequency). Measured against the exact integrals of the
#: analytic vibration (a 20 times finer record), the c172p idle modes (25.7 Hz, 0.1 m/s^2,
#: 2") give master increments off by 0.12 ug / 1e-4 deg/h rms and 5e-4 ug / 1e-5 deg/h in
#: the mean at 200 Hz (7.8 samples per cycle), 0.8 ug / 7e-4 deg/h rms at 100 Hz (3.9).
MASTER_SAMPLES_PER_CYCLE = 4
#: Files of a fly run directory.
OMEGA_COLUMNS = ("omega_ib_x_radps", "omega_ib_y_radps", "omega_ib_z_radps")


@dataclass
class FlyProducts:
    """Everything a fly run computes (in memory).

    Attributes
    ----------
    truth_master : NavSolution
        Master-IMU truth at the JSBSim steps, shape (n,).
    omega_im_m : ndarray, shape (n, 3)
        Master inertial body rates [rad/s].
    load_factor_g : ndarray, shape (n,)
        Load factor of the flight [g].
    truth_slave : NavSolution
        Slave truth at the slave rate, shape ((n - 1) factor + 1,).
    flex : FlexureMotion
        Flexure at the slave rate.
    factor : int
        Slave samples per JSBSim step.
    imu_master, imu_slave : SyntheticImu
    nav_master : NavSolution
        Master INS, shape (n,) (the start, then every master IMU time).
    ins_errors : InitialErrors
        Initial errors of the master INS.
    airframe : AirframeVibration or None
        Airframe (engine) vibration of the master at the slave rate; None when there is
        none (then the master truth is the rigid body's, bit for bit).
    nav_bus : NavSolution or None
        The master INS as the data bus delivers it, receive stamps
        (:func:`testbed.synth.bus.bus_nav`); None without ``[master] bus_rate_hz``.
    """

    truth_master: NavSolution
    omega_im_m: np.ndarray
    load_factor_g: np.ndarray
    truth_slave: NavSolution
    flex: FlexureMotion
    factor: int
    imu_master: SyntheticImu
    imu_slave: SyntheticImu
    nav_master: NavSolution
    ins_errors: InitialErrors
    airframe: AirframeVibration | None = None
    nav_bus: NavSolution | None = None


# --- inputs ------------------------------------------------------------------------------

def cg_truth_from_frame(df):
    """CG truth, inertial body rates and load factor from a :func:`fly_truth` table.

    Parameters
    ----------
    df : pandas.DataFrame
        Needs the trajectory columns (docs/conventions.md) and ``load_factor_g``.

    Returns
    -------
    nav : NavSolution
    omega_ib_b : ndarray, shape (n, 3)
        Body rates at the samples, from the attitude history
        (:func:`omega_ib_from_attitude`), not the table's ``omega_ib`` columns:
        JSBSim turns its attitude over each step with the rate logged at the step's
        start (see :mod:`testbed.flight.simulate`), so the logged rate is half a step ahead of
        the attitude. The lever-arm velocity and acceleration of every offset point
        must follow the attitude (with the logged rates, acceleration matching under
        wing rock was off by 2 arcmin on error-free data).
    load_factor_g : ndarray, shape (n,)
    """
    need = list(NAV_COLUMNS) + ["load_factor_g"]
    missing = [c for c in need if c not in df.columns]
    if missing:
        raise ValueError(f"flight table: missing column(s) {', '.join(missing)}")
    if len(df) < 3:
        raise ValueError("flight table: need at least 3 rows")
    nav = NavSolution.from_frame(df)
    return nav, omega_ib_from_attitude(nav), df["load_factor_g"].to_numpy(dtype=float)


def slave_rate_factor(spec):
    """Slave samples per JSBSim step: >= SAMPLES_PER_CYCLE per cycle of the top vibration.

    The slave sees its wing vibration and the airframe vibration it inherits.
    """
    s = spec.sensors
    f_max = max(s.vibration.to_si().max_freq_hz, s.engine_vibration.to_si().max_freq_hz)
    return max(1, math.ceil(SAMPLES_PER_CYCLE * f_max / spec.rate_hz - 1e-9))


def check_master_vibration(spec):
    """Reject airframe vibration the JSBSim-rate master cannot carry.

    Raises
    ------
    InputError
        Naming the field, when a mode (or the broadband band's top) has fewer than
        :data:`MASTER_SAMPLES_PER_CYCLE` samples per cycle at ``rate_hz``.
    """
    ev = spec.sensors.engine_vibration
    f_ok = spec.rate_hz / MASTER_SAMPLES_PER_CYCLE
    why = (f"is above rate_hz / {MASTER_SAMPLES_PER_CYCLE} = {f_ok:g} Hz (the master IMU "
           f"samples at the JSBSim rate {spec.rate_hz:g} Hz; raise rate_hz)")
    for i, m in enumerate(ev.modes):
        if m.freq_hz > f_ok and (m.accel_amplitude_mps2 > 0 or m.angular_amplitude_arcsec > 0):
            raise InputError(f"sensors.engine_vibration.modes.{i}.freq_hz: {m.freq_hz:g} Hz "
                             f"{why}")
    top = BAND_HZ[1]
    for name in ("broadband_accel_rms_mps2", "broadband_gyro_rms_dps"):
        if getattr(ev, name) > 0 and top > f_ok:
            raise InputError(f"sensors.engine_vibration.{name}: the broadband band's top, "
                             f"{top:g} Hz, {why}")


def _master_truth(spec, rigid, omega, factor, rng):
    """Master truth and rates at the JSBSim steps, and its airframe vibration at the slave
    rate (None without: then the rigid truth itself)."""
    ev = spec.sensors.engine_vibration.to_si()
    if ev.is_empty:
        return rigid, omega, None
    check_master_vibration(spec)
    vib = airframe_vibration(fine_times(rigid.t, factor), ev, rng)
    return (*vibrated_truth(rigid, omega, vib.every(factor)), vib)


def synthetic_flight(duration_s=120.0, rate_hz=200.0, lat_deg=45.0, lon_deg=10.0, h_m=3000.0,
                     speed_mps=200.0, turn_rate_dps=1.5, bank_deg=15.0, rock_deg=10.0,
                     rock_hz=0.2, heave_m=5.0, heave_hz=0.05):
    """An analytic CG truth in :func:`fly_truth`'s format, for tests and work without JSBSim.

    A constant-rate turn in the tangent plane of the start (position and velocity exact
    derivatives of each other), bank plus wing rocking ``rock_deg sin(2 pi rock_hz t)``,
    a vertical heave, a small pitch oscillation. Body rates are estimated from the attitude
    samples (:func:`omega_ib_from_attitude`); the load factor is ``1 / cos(roll)``.

    Returns
    -------
    pandas.DataFrame
        Trajectory columns, ``omega_ib_{x,y,z}_radps``, ``load_factor_g``.
    """
    t = np.arange(int(round(duration_s * rate_hz)) + 1) / rate_hz
    lat0, lon0 = np.radians(lat_deg), np.radians(lon_deg)
    w = np.radians(turn_rate_dps)
    psi = w * t
    v_h = speed_mps * np.column_stack([-np.sin(psi), np.cos(psi)])
    if w == 0.0:
        p_h = np.outer(t, v_h[0])
    else:
        p_h = speed_mps / w * np.column_stack([np.cos(psi) - 1.0, np.sin(psi)])
    wh = 2.0 * np.pi * heave_hz
    p = np.column_stack([p_h, heave_m * np.sin(wh * t)])
    v = np.column_stack([v_h, heave_m * wh * np.cos(wh * t)])
    C_ne0 = earth.C_ne(lat0, lon0)
    r_e = earth.geodetic_to_ecef(lat0, lon0, h_m) + p @ C_ne0.T
    lat, lon, h = earth.ecef_to_geodetic(r_e)
    v_n = np.einsum("kji,kj->ki", earth.C_ne(lat, lon), v @ C_ne0.T)
    roll = np.radians(bank_deg + rock_deg * np.sin(2.0 * np.pi * rock_hz * t))
    pitch = np.radians(2.0 + 0.5 * np.sin(2.0 * np.pi * 0.1 * t))
    nav = NavSolution(t, lat, lon, h, v_n, euler_to_dcm(pitch, roll, psi))
    df = nav.to_frame()
    omega = omega_ib_from_attitude(nav)
    for i, c in enumerate(OMEGA_COLUMNS):
        df[c] = omega[:, i]
    df["load_factor_g"] = 1.0 / np.cos(roll)
    return df


# --- synthesis ---------------------------------------------------------------------------

def synthesize_run(spec, flight, factor=None):
    """Truths, IMUs and master INS of a scenario, from its CG flight table.

    Parameters
    ----------
    spec : aircraft_scenarios.ScenarioSpec
    flight : pandas.DataFrame
        :func:`testbed.flight.simulate.fly_truth` output (or :func:`synthetic_flight`).
    factor : int, optional
        Slave samples per JSBSim step; default :func:`slave_rate_factor`.

    Returns
    -------
    FlyProducts
    """
    s = spec.sensors
    rngs = sensor_rngs(s.seed)
    nav_cg, omega, n_g = cg_truth_from_frame(flight)
    factor = slave_rate_factor(spec) if factor is None else factor
    rigid = offset_truth(nav_cg, omega, s.master_offset_m)
    truth_m, omega_m, vib = _master_truth(spec, rigid, omega, factor, rngs["engine_vibration"])
    t_f = fine_times(rigid.t, factor)
    flex = flexure_motion(t_f, truth_m.t, n_g, s.lever_arm_m, s.flexure, s.vibration.to_si(),
                          rngs["flexure"], rngs["vibration"])
    truth_s = slave_truth(rigid, omega, s.lever_arm_m, np.asarray(s.mu_arcmin) * ARCMIN,
                          flex, factor, airframe=vib)
    imu_m = synthesize_imu(truth_m, s.master_grade, rngs["master_imu"], s.imu_errors)
    imu_s = synthesize_imu(truth_s, s.slave_grade, rngs["slave_imu"], s.imu_errors)
    sigmas = InitialErrorSigmas() if s.imu_errors else InitialErrorSigmas((0, 0, 0), (0, 0, 0),
                                                                          (0, 0, 0))
    ins_errors = draw_initial_errors(rngs["master_ins"], sigmas)
    baro = baro_heights(truth_m, rngs["master_ins"], errors=s.imu_errors)
    nav_m = run_master_ins(imu_m.t, imu_m.dtheta, imu_m.dv, truth_m.at(0), ins_errors,
                           baro=baro)
    return FlyProducts(truth_m, omega_m, n_g, truth_s, flex, int(factor), imu_m, imu_s, nav_m,
                       ins_errors, vib, bus_nav(nav_m, spec.rate_hz, spec.master))

