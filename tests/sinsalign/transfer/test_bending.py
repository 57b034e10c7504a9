"""Quasi-static bending under load: the bending states and what they fix.

The slave's station bends by ``theta_b = b (n - 1)``; in a 45 deg wing rock the load factor
of the (uncoordinated) synthetic flight swings from 1 down to cos 45 deg, so a
3 mrad/g bending turns the slave by up to 3 arcmin and back twice per rocking period.
"""

import numpy as np
import pytest

from conftest import (LEVER, NAVIGATION, TACTICAL, MU, master_flight, priors, slave_truth)
from sinsalign import sensors
from sinsalign.io import ImuRecord
from sinsalign.strapdown import increments_from_trajectory
from sinsalign.transfer import TransferTruth, transfer_align
from sinsalign.transfer.bending import BendingModel, load_factor, with_bending
from sinsalign.transfer.windows import Measurement, SegmentData
from sinsalign.units import ARCMIN, G0, MRAD

B_TRUE = np.array([0.0, -3.0, 0.5]) * MRAD    # rad/g
FLIGHT = dict(roll_amp_deg=45.0, roll_hz=0.25)


def _bent_run(seed, duration_s=40.0):
    rng = np.random.default_rng(seed)
    master, w_nm = master_flight(duration_s, **FLIGHT)
    t, dth_m, dv_m = increments_from_trajectory(master)
    n_interval = dv_m[:, 2] / np.diff(master.t) / G0
    t_mid = 0.5 * (master.t[1:] + master.t[:-1])
    n = np.interp(master.t, t_mid, n_interval)
    theta = (n - 1.0)[:, None] * B_TRUE
    slave = slave_truth(master, w_nm, theta, np.gradient(theta, master.t, axis=0))
    _, dth_s, dv_s = increments_from_trajectory(slave)
    errors = TACTICAL.draw(rng)
    errors = sensors.ImuErrors.biases_only(errors.gyro_bias, errors.accel_bias)
    dth_s, dv_s = sensors.corrupt(t, dth_s, dv_s, errors, TACTICAL, rng, t0=0.0)
    dth_m, dv_m = sensors.corrupt(t, dth_m, dv_m, NAVIGATION.draw(rng), NAVIGATION, rng, t0=0.0)
    return (ImuRecord(t, dth_s, dv_s), ImuRecord(t, dth_m, dv_m), master,
            TransferTruth(MU, master.t, theta, slave.C_bn)), n


def test_load_factor_window_means_reproduce_a_known_load_history():
    # n(t) = 1 + 0.3 sin(t): the window means of n - 1 and of n_dot over 0.1 s windows.
    dt = np.full(1000, 0.01)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    n_interval = 1.0 + 0.3 * (np.cos(t[:-1]) - np.cos(t[1:])) / 0.01     # interval means
    dv_m = np.zeros((1000, 3))
    dv_m[:, 2] = n_interval * G0 * dt
    seg = SegmentData(*([None] * 13), dv_m, dt, np.eye(3), LEVER)
    w1 = np.arange(10, 1001, 10)
    w0 = w1 - 10
    dn, n_dot = load_factor(seg, w0, w1)
    exact = 0.3 * (np.cos(t[w0]) - np.cos(t[w1])) / 0.1
    np.testing.assert_allclose(dn, exact, rtol=0, atol=1e-12)
    # The rate: from the intervals at the ends, 0.09 s apart: O(h^2) of the window's mean.
    exact_rate = 0.3 * (np.sin(t[w1]) - np.sin(t[w0])) / 0.1
    np.testing.assert_allclose(n_dot, exact_rate, rtol=0, atol=3e-4)


def test_bending_block_is_the_flexure_blocks_times_the_load():
    m = 4
    a = np.random.default_rng(1).normal(size=(m, 3, 3))
    theta_dot = np.broadcast_to(np.eye(3), (m, 3, 3))
    mm = Measurement(np.zeros((m, 3)), {"a": a, "theta_dot": theta_dot}, np.eye(3), np.zeros(m))
    dt = np.full(40, 0.01)
    dv_m = np.zeros((40, 3))
    dv_m[:, 2] = 1.2 * G0 * dt             # n = 1.2 throughout: n_dot = 0
    C_sm = np.eye(3)
    seg = SegmentData(*([None] * 13), dv_m, dt, C_sm, LEVER)
    w1 = np.array([10, 20, 30, 40])
    (out,) = with_bending([mm], seg, w1 - 10, w1)
    np.testing.assert_allclose(out.blocks["bending"], 0.2 * a, rtol=0, atol=1e-12)


def test_bad_bending_model_is_rejected():
    with pytest.raises(ValueError, match="sigma_rad_per_g"):
        BendingModel(np.zeros(3))
    with pytest.raises(ValueError, match="sigma_rad_per_g"):
        BendingModel([np.nan, 1e-3, 0.0])


def test_bending_states_make_a_bent_wing_honest():
    """Without bending states mu absorbs theta_b and claims it (over 3 sigma on some axis
    of every seed); with them every axis of mu and b is inside 3 sigma."""
    prior = priors(sigma_att_master=0.01 * ARCMIN, sigma_v_master=0.001)
    model = BendingModel(np.full(3, 3.0 * MRAD))
    worst_without, worst_with, worst_b = [], [], []
    for seed in range(4):
        (slave, master, nav, truth), _ = _bent_run(seed)
        plain = transfer_align(slave, master, nav, LEVER, "velocity+attitude", prior,
                               truth=truth)
        bent = transfer_align(slave, master, nav, LEVER, "velocity+attitude", prior,
                              truth=truth, bending=model)
        worst_without.append(np.max(np.abs(plain.mu_error[-1]) / plain.sigma_mu[-1]))
        worst_with.append(np.max(np.abs(bent.mu_error[-1]) / bent.sigma_mu[-1]))
        worst_b.append(np.max(np.abs(bent.bending[-1] - B_TRUE) / bent.sigma_bending[-1]))
        assert bent.summary()["bending_mrad_per_g"][1] == pytest.approx(-3.0, abs=0.6)
    assert min(worst_without) > 3.0, worst_without
    assert max(worst_with) < 3.0, worst_with
    assert max(worst_b) < 3.0, worst_b
