"""The fighter (A-4) built-ins flown in JSBSim: bank as commanded, inside the envelope.

Each 120 s flight takes under a second of wall time (jsbsim 1.3.3, 200 Hz); every test that
flies JSBSim is marked slow.
"""

import dataclasses
import math

import numpy as np
import pytest

from aircraft_scenarios import apply_overrides, load_scenario
from aircraft_scenarios.envelope import ENVELOPES
from sinsalign.errors import InputError
from testbed.cli import main
from testbed.commands import fly
from testbed.flight.session import TrimError
from testbed.flight.simulate import fly_truth
from test_flight import amplitude_at, flown   # same directory: one flight cache

#: Seeds of the gusts and of JSBSim's turbulence flown on top of the calm built-in (the flight
#: depends on no other seed: a campaign's seed draws the sensors only).
GUST_SEEDS = (1, 2, 3)
#: Height tolerance of the airborne flight tests (as for the 737), m.
ALT_TOL_M = 30.0


def assert_inside_envelope(df):
    """Load factor, roll rate and height over the whole record inside the aircraft's limits."""
    env = ENVELOPES[df.attrs["scenario"]["aircraft"]]
    n = df.load_factor_g.values
    assert 0.0 < n.min() and n.max() < env.max_load_factor_g
    p_dps = np.degrees(np.abs(df.omega_eb_y_radps.values))   # roll rate: about forward y
    assert p_dps.max() < env.max_roll_rate_dps
    assert np.max(np.abs(df.h_m - df.attrs["scenario"]["alt_m"])) < ALT_TOL_M


def gusty(seed):
    return ("gusts.enabled=true", f"gusts.seed={seed}")


def turbulent(seed):
    """Moderate MIL-F-8785C turbulence (severity 3), seeded by ``gusts.seed``."""
    return ("turbulence.severity=3", f"gusts.seed={seed}")


#: Calm, gusty and turbulent flights of every seed.
WEATHER = [()] + [gusty(s) for s in GUST_SEEDS] + [turbulent(s) for s in GUST_SEEDS]


@pytest.mark.slow
@pytest.mark.parametrize("overrides", WEATHER)
def test_fighter_wing_rock_amplitude_within_5_percent(overrides):
    # measured (calm): amplitude +1.1 %, n 0.98..1.14 g, roll rate 57 deg/s, height 0.7 m;
    # gusts / turbulence, seeds 1-3: amplitude +1.0..1.3 %, n 0.51..1.59 g, roll rate at most
    # 59.8 deg/s, height within 7.9 m
    df = flown("fighter-wing-rock", *overrides)
    wr = df.attrs["scenario"]["wing_rock"]
    amp = amplitude_at(df.t_s.values, df.roll_deg.values, wr["frequency_hz"])
    assert amp == pytest.approx(wr["amplitude_deg"], rel=0.05)
    assert_inside_envelope(df)


@pytest.mark.slow
@pytest.mark.parametrize("overrides", WEATHER)
def test_fighter_s_turn_banks_within_5_percent(overrides):
    # measured (calm): bank within 3.0 % (the roll-in overshoot), n 0.79..2.16 g,
    # roll rate 50 deg/s, height 2.9 m; gusts / turbulence, seeds 1-3: bank within 3.95 %,
    # n 0.55..2.65 g, roll rate at most 51.4 deg/s, height within 11.1 m
    df = flown("fighter-s-turn", *overrides)
    bank = df.attrs["scenario"]["s_turn"]["bank_deg"]
    cmd = df.cmd_roll_deg.values
    hold = np.abs(np.abs(cmd) - bank) < 1e-9
    assert np.any(hold & (cmd > 0)) and np.any(hold & (cmd < 0))
    assert np.max(np.abs(df.roll_deg.values[hold] - cmd[hold])) < 0.05 * bank
    assert df.load_factor_g.max() > 1.0 / math.cos(math.radians(bank)) - 0.1  # 60 deg: 2 g
    assert_inside_envelope(df)


def test_fighter_scenarios_put_the_slave_on_a_pylon():
    wing = load_scenario("wing-rock").sensors
    for name in ("fighter-wing-rock", "fighter-s-turn"):
        s = load_scenario(name).sensors
        assert s.lever_arm_m[0] >= 3.0 and s.lever_arm_m[2] < 0.0     # out and below the wing
        assert abs(s.flexure.bending_rad_per_g[1]) > abs(wing.flexure.bending_rad_per_g[1])
        assert all(a > b for a, b in zip(s.flexure.sigma_arcmin, wing.flexure.sigma_arcmin))
        v, v_wing = s.vibration, wing.vibration
        assert v.broadband_accel_rms_mps2 > v_wing.broadband_accel_rms_mps2
        assert v.broadband_gyro_rms_dps > v_wing.broadband_gyro_rms_dps
        assert (max(m.accel_amplitude_mps2 for m in v.modes)
                > max(m.accel_amplitude_mps2 for m in v_wing.modes))


@pytest.mark.slow
def test_fly_fighter_writes_the_run_directory(tmp_path):
    spec = apply_overrides(load_scenario("fighter-wing-rock"), ["duration_s=10"])
    summary = fly.run_fly(spec, tmp_path / "run")
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == sorted(fly.RUN_FILES)
    assert summary["jsbsim_steps"] == 2000
    assert summary["load_factor_range_g"][1] < ENVELOPES["A4"].max_load_factor_g


@pytest.mark.slow
def test_fighter_trim_failure_is_one_line(tmp_path, capsys, monkeypatch):
    # 50 m/s is far below the A-4's stall speed: widen the envelope so validation lets it
    # through to JSBSim's trim, which must fail as bad input (exit 2, one line).
    monkeypatch.setitem(ENVELOPES, "A4", dataclasses.replace(ENVELOPES["A4"],
                                                             v_air_min_mps=10.0))
    spec = apply_overrides(load_scenario("fighter-wing-rock"), ["speed_mps=50"])
    with pytest.raises(TrimError) as info:
        fly_truth(spec)
    assert isinstance(info.value, InputError)
    msg = str(info.value)
    assert msg.startswith("scenario 'fighter-wing-rock': JSBSim full trim of A4 failed")
    assert "\n" not in msg
    code = main(["fly", "fighter-wing-rock", "--set", "speed_mps=50",
                 "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and "JSBSim full trim of A4 failed" in err and err.count("\n") == 1
