"""JSBSim flights (real JSBSim, no mocks): frames, timing, and each built-in manoeuvre.

Each 120 s built-in flight takes well under a second of wall time (jsbsim 1.3.3, 200 Hz), so
every test that flies JSBSim is marked slow.
"""

import math

import numpy as np
import pytest

from aircraft_scenarios import apply_overrides, load_scenario
from testbed.flight.simulate import JSBSIM_GRAVITY, TRAJECTORY_COLUMNS, TRUTH_COLUMNS, fly_truth
from sinsalign.rotations import dcm_to_euler, euler_to_dcm
from testbed.flight.frames import C_bn_from_jsbsim_euler, frd_to_rfu
from sinsalign.errors import InputError
from testbed.flight.session import TrimError

_CACHE = {}


def flown(name, *overrides):
    key = (name,) + overrides
    if key not in _CACHE:
        _CACHE[key] = fly_truth(apply_overrides(load_scenario(name), list(overrides)))
    return _CACHE[key]


def amplitude_at(t, y, f_hz):
    """Least-squares amplitude of the f_hz sinusoid in y (with offset)."""
    w = 2 * np.pi * f_hz
    X = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    c, *_ = np.linalg.lstsq(X, y, rcond=None)
    return math.hypot(c[0], c[1])


# ------------------------------------------------------------------------- frames (no JSBSim)

def test_jsbsim_euler_maps_to_design_euler():
    rng = np.random.default_rng(4)
    phi, theta, psi = (rng.uniform(-3, 3, 200), rng.uniform(-1.4, 1.4, 200),
                       rng.uniform(0, 2 * np.pi, 200))
    C = C_bn_from_jsbsim_euler(phi, theta, psi)
    assert np.allclose(C, euler_to_dcm(theta, phi, -psi), atol=1e-14)


def test_signs_nose_up_and_right_wing_down():
    # nose up 10 deg: the forward axis y_b points up (positive U component), pitch > 0
    C = C_bn_from_jsbsim_euler(np.array([0.0]), np.radians([10.0]), np.array([0.0]))[0]
    assert (C @ [0, 1, 0])[2] > 0
    assert math.degrees(dcm_to_euler(C)[0]) == pytest.approx(10.0)
    # right wing down 10 deg: x_b (right wing) gets a negative U component, roll > 0
    C = C_bn_from_jsbsim_euler(np.radians([10.0]), np.array([0.0]), np.array([0.0]))[0]
    assert (C @ [1, 0, 0])[2] < 0
    assert math.degrees(dcm_to_euler(C)[1]) == pytest.approx(10.0)
    # heading east (JSBSim psi = 90 deg): nose points east, yaw = -90 deg
    C = C_bn_from_jsbsim_euler(np.array([0.0]), np.array([0.0]), np.radians([90.0]))[0]
    assert np.allclose(C @ [0, 1, 0], [1, 0, 0], atol=1e-15)
    assert math.degrees(dcm_to_euler(C)[2]) == pytest.approx(-90.0)


def test_frd_to_rfu():
    assert np.array_equal(frd_to_rfu(np.array([1.0, 2.0, 3.0])), [2.0, 1.0, -3.0])


# ------------------------------------------------------------------------- truth table

@pytest.mark.slow
def test_columns_and_time_base():
    df = flown("level")
    assert list(df.columns[:10]) == TRAJECTORY_COLUMNS
    assert set(TRUTH_COLUMNS) <= set(df.columns)
    assert all(df[c].dtype == np.float64 for c in df.columns)
    assert len(df) == 120 * 200 + 1
    assert np.array_equal(df.t_s.values, np.arange(len(df)) / 200.0)  # exact k / rate_hz
    assert df.attrs["gravity"]["model"] == JSBSIM_GRAVITY["model"]
    assert df.attrs["scenario"]["name"] == "level"


@pytest.mark.slow
def test_level_flight_heading_east():
    df = flown("level")
    assert np.all(np.abs(df.yaw_deg + 90.0) < 1.0)
    assert np.all(df.ve_mps > 195) and np.all(np.abs(df.vn_mps) < 5)
    assert np.max(np.abs(df.h_m - 3000.0)) < 30.0
    assert np.max(np.abs(df.airspeed_mps - 200.0)) < 2.0
    assert np.max(np.abs(df.roll_deg)) < 2.0
    # 1 g flight: specific force mostly along body up
    assert np.mean(df.f_z_mps2) == pytest.approx(9.8, abs=0.1)


@pytest.mark.slow
def test_parked_gravity_direction_and_no_motion():
    df = flown("parked")
    f_b = df[["f_x_mps2", "f_y_mps2", "f_z_mps2"]].values
    C = euler_to_dcm(*(np.radians(df[c].values) for c in ("pitch_deg", "roll_deg",
                                                              "yaw_deg")))
    f_n = np.einsum("kij,kj->ki", C, f_b)
    # at rest f is the reaction to gravity: [0, 0, +g] in ENU, nearly [0, 0, +g] in RFU
    assert np.allclose(f_n[:, :2], 0.0, atol=2e-3)
    assert np.allclose(f_n[:, 2], 9.806, atol=0.01)
    assert np.mean(f_b[:, 2]) == pytest.approx(9.8, abs=0.02)
    pos = df[["ecef_x_m", "ecef_y_m", "ecef_z_m"]].values
    assert np.max(np.linalg.norm(pos - pos[0], axis=1)) < 0.01
    assert np.all(df.wow_all == 1.0)
    assert np.max(np.abs(df[["ve_mps", "vn_mps", "vu_mps"]].values)) < 1e-3
    # Earth rate sensed at rest: |omega_ib| = 7.29e-5 rad/s
    w = np.linalg.norm(df[["omega_ib_x_radps", "omega_ib_y_radps", "omega_ib_z_radps"]], axis=1)
    assert np.allclose(w, 7.292115e-5, rtol=1e-3)


@pytest.mark.slow
def test_parked_with_gusts_sways():
    calm, gusty = flown("parked"), flown("parked-gusty")
    assert np.ptp(gusty.pitch_deg) > 0.3 > 10 * np.ptp(calm.pitch_deg)
    pos = gusty[["ecef_x_m", "ecef_y_m", "ecef_z_m"]].values
    assert np.max(np.linalg.norm(pos - pos[0], axis=1)) > 0.005
    assert np.all(gusty.wow_all == 1.0)


@pytest.mark.slow
def test_wing_rock_amplitude_within_10_percent():
    df = flown("wing-rock")
    amp = amplitude_at(df.t_s.values, df.roll_deg.values, 0.2)
    assert amp == pytest.approx(20.0, rel=0.10)
    assert np.max(np.abs(df.h_m - 3000.0)) < 30.0


@pytest.mark.slow
def test_s_turn_banks_within_10_percent():
    df = flown("s-turn")
    cmd = df.cmd_roll_deg.values
    hold = np.abs(np.abs(cmd) - 30.0) < 1e-9
    assert np.any(hold & (cmd > 0)) and np.any(hold & (cmd < 0))
    assert np.max(np.abs(df.roll_deg.values[hold] - cmd[hold])) < 3.0
    assert np.max(np.abs(df.h_m - 3000.0)) < 30.0


@pytest.mark.slow
def test_accel_decel_tracks_speed():
    df = flown("accel-decel")
    assert df.cmd_speed_mps.min() == 180.0 and df.cmd_speed_mps.max() == 200.0
    assert np.max(np.abs(df.airspeed_mps - df.cmd_speed_mps)) < 2.0
    assert np.max(np.abs(df.h_m - 3000.0)) < 30.0


@pytest.mark.slow
def test_taxi_speed_heading_and_wheels():
    df = flown("taxi")
    speed = np.hypot(df.ve_mps, df.vn_mps)
    assert np.max(np.abs(speed - df.cmd_speed_mps)) < 2.0
    assert np.all(df.wow_all == 1.0)
    heading = (-df.yaw_deg.values) % 360.0
    err = (heading - df.cmd_heading_deg.values + 180.0) % 360.0 - 180.0
    assert np.max(np.abs(err)) < 6.0
    assert heading[int(40 * 200)] == pytest.approx(90.0, abs=3.0)


@pytest.mark.slow
def test_truth_is_jsbsim_integration_consistent():
    """Attitude steps by omega_ib[k] dt; ECI velocity steps by AB2 of f[k] and gravity."""
    df = flown("wing-rock", "duration_s=10")
    dt = 1 / 200.0
    lat, lon = np.radians(df.lat_deg.values), np.radians(df.lon_deg.values)
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    C_ne = np.zeros((len(df), 3, 3))
    C_ne[:, 0] = np.stack([-so, -sl * co, cl * co], 1)
    C_ne[:, 1] = np.stack([co, -sl * so, cl * so], 1)
    C_ne[:, 2] = np.stack([0 * sl, cl, sl], 1)
    C_bn = euler_to_dcm(*(np.radians(df[c].values) for c in ("pitch_deg", "roll_deg",
                                                                 "yaw_deg")))
    wie = JSBSIM_GRAVITY["omega_ie_radps"]
    e = wie * df.t_s.values
    C_ei = np.zeros((len(df), 3, 3))
    C_ei[:, 0, 0], C_ei[:, 0, 1], C_ei[:, 1, 0] = np.cos(e), -np.sin(e), np.sin(e)
    C_ei[:, 1, 1], C_ei[:, 2, 2] = np.cos(e), 1.0
    C_bi = C_ei @ C_ne @ C_bn
    R = np.einsum("kji,kjl->kil", C_bi[:-1], C_bi[1:])
    rate = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0],
                     R[:, 1, 0] - R[:, 0, 1]], 1) / (2 * dt)
    w = df[["omega_ib_x_radps", "omega_ib_y_radps", "omega_ib_z_radps"]].values
    assert np.max(np.abs(rate - w[:-1])) < 2e-6          # JSBSim: Euler on omega_ib[k]
    assert np.max(np.abs(rate - w[1:])) > 100 * np.max(np.abs(rate - w[:-1]))
    # velocity: v_i[k+1] - v_i[k] = dt (1.5 a[k] - 0.5 a[k-1]),  a = C_bi f + g_J2
    r_e = df[["ecef_x_m", "ecef_y_m", "ecef_z_m"]].values
    v_e = np.einsum("kij,kj->ki", C_ne, df[["ve_mps", "vn_mps", "vu_mps"]].values)
    v_i = np.einsum("kij,kj->ki", C_ei, v_e + np.cross([0, 0, wie], r_e))
    r = np.linalg.norm(r_e, axis=1)
    s2 = (r_e[:, 2] / r) ** 2
    pc = 1.5 * JSBSIM_GRAVITY["J2"] * (JSBSIM_GRAVITY["a_m"] / r) ** 2
    gm = JSBSIM_GRAVITY["GM_m3ps2"] / r ** 2
    g_e = -gm[:, None] * r_e / r[:, None] * np.stack(
        [1 + pc * (1 - 5 * s2), 1 + pc * (1 - 5 * s2), 1 + pc * (3 - 5 * s2)], 1)
    assert np.allclose(np.linalg.norm(g_e, axis=1), df.gravitation_mps2, rtol=1e-12)
    f_b = df[["f_x_mps2", "f_y_mps2", "f_z_mps2"]].values
    a_i = np.einsum("kij,kj->ki", C_bi, f_b) + np.einsum("kij,kj->ki", C_ei, g_e)
    dv = np.diff(v_i, axis=0)
    assert np.max(np.abs(dv[1:] - dt * (1.5 * a_i[1:-1] - 0.5 * a_i[:-2]))) < 1e-8


@pytest.mark.slow
def test_height_is_ellipsoidal():
    df = flown("level", "duration_s=1")
    r_e = df[["ecef_x_m", "ecef_y_m", "ecef_z_m"]].values[0]
    a, b = JSBSIM_GRAVITY["a_m"], JSBSIM_GRAVITY["b_m"]
    e2 = 1 - (b / a) ** 2
    lat, lon, h = np.radians(df.lat_deg[0]), np.radians(df.lon_deg[0]), df.h_m[0]
    N = a / math.sqrt(1 - e2 * math.sin(lat) ** 2)
    expect = [(N + h) * math.cos(lat) * math.cos(lon), (N + h) * math.cos(lat) * math.sin(lon),
              (N * (1 - e2) + h) * math.sin(lat)]
    assert np.allclose(r_e, expect, atol=1e-3)
    assert h == pytest.approx(3000.0, abs=1.0)  # after the 5 s settle


@pytest.mark.slow
def test_trim_failure_is_a_clear_error():
    # validation would refuse 50 m/s for the 737; bypass it to reach JSBSim's trim
    spec = load_scenario("level").model_copy(update={"speed_mps": 50.0})
    with pytest.raises(TrimError) as info:
        fly_truth(spec)
    msg = str(info.value)
    assert isinstance(info.value, InputError)             # bad input: exit 2, one line
    assert msg.startswith("scenario 'level': JSBSim full trim of 737 failed") and "\n" not in msg


@pytest.mark.slow
def test_deterministic_with_seed():
    a = flown("parked-gusty", "duration_s=5")
    b = fly_truth(apply_overrides(load_scenario("parked-gusty"), ["duration_s=5"]))
    assert np.array_equal(a.pitch_deg.values, b.pitch_deg.values)
    c = fly_truth(apply_overrides(load_scenario("parked-gusty"),
                                  ["duration_s=5", "gusts.seed=7"]))
    assert not np.array_equal(a.pitch_deg.values, c.pitch_deg.values)


@pytest.mark.slow
@pytest.mark.parametrize("f_hz, amp_deg, extra", [
    (0.1, 20.0, ()), (0.3, 15.0, ()), (0.4, 10.0, ()), (0.15, 30.0, ()),
    (0.2, 20.0, ("speed_mps=150",)), (0.2, 20.0, ("speed_mps=240", "alt_m=8000")),
    (0.2, 20.0, ("turbulence.severity=3",)),
])
@pytest.mark.slow
def test_wing_rock_sweep(f_hz, amp_deg, extra):
    df = flown("wing-rock", f"wing_rock.frequency_hz={f_hz}",
               f"wing_rock.amplitude_deg={amp_deg}", "duration_s=60", *extra)
    amp = amplitude_at(df.t_s.values, df.roll_deg.values, f_hz)
    assert amp == pytest.approx(amp_deg, rel=0.10)
    assert np.max(np.abs(df.h_m - df.attrs["scenario"]["alt_m"])) < 30.0


@pytest.mark.slow
@pytest.mark.parametrize("speed", [5.0, 15.0])
def test_taxi_speed_range(speed):
    df = flown("taxi", f"speed_mps={speed}", "taxi.turn_rate_dps=8")
    assert np.max(np.abs(np.hypot(df.ve_mps, df.vn_mps) - speed)) < 2.0
    assert np.all(df.wow_all == 1.0)
