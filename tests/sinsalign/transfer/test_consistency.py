"""The consistency check of transfer alignment: honest runs pass, plainly wrong data fail
with the right diagnosis.

Measured: the 20 s synthetic flights of conftest (every scheme, state model, flexure as
noise or states, filter periods 0.01-2 s, both measurement formings; 248 runs) reach a
window-mean NIS per degree of freedom of at most 1.4 against bounds of 12.7-23.5; JSBSim
fly runs (737 wing rock, s-turn, level, accel-decel, the fighter's wing rock and s-turn;
rigid, light and heavy flexure as noise or states; 864 runs) at most 3.2 against 14-30.
The corrupted runs below are 9-5e9 times the bound wherever the scheme sees the
corruption, and the data checks name the cause on every manoeuvring flight.
"""

import re

import numpy as np
import pytest
from scipy.stats import chi2

from conftest import LEVER, LIGHT_FLEX, WEAVE, align, make_run, priors
from test_latency import bus_nav
from sinsalign.io import ImuRecord
from sinsalign.transfer import NEEDS_MU, SCHEMES, parse_scheme, transfer_align
from sinsalign.transfer.consistency import (NIS_ALPHA, NIS_MODEL_MARGIN, UNKNOWN,
                                            innovation_test)
from sinsalign.transfer.data_checks import Finding, diagnose
from sinsalign.units import DEG

#: Samples of the 0.5 s time offset at the flights' 100 Hz.
OFFSET = 50


def degrees(run):
    slave, master, nav, truth = run
    return ImuRecord(slave.t, slave.dtheta / DEG, slave.dv), master, nav, LEVER


def swapped(run):
    """x and y columns swapped in both slave sensor triads."""
    slave, master, nav, truth = run
    return (ImuRecord(slave.t, slave.dtheta[:, [1, 0, 2]], slave.dv[:, [1, 0, 2]]), master,
            nav, LEVER)


def lever_sign(run):
    slave, master, nav, truth = run
    return slave, master, nav, -LEVER


def late(run):
    """The slave shows at each stamp what it measured 0.5 s earlier."""
    slave, master, nav, truth = run
    return (ImuRecord(slave.t[OFFSET:], slave.dtheta[:-OFFSET], slave.dv[:-OFFSET]),
            ImuRecord(master.t[OFFSET:], master.dtheta[OFFSET:], master.dv[OFFSET:]), nav,
            LEVER)


def early(run):
    slave, master, nav, truth = run
    return (ImuRecord(slave.t[:-OFFSET], slave.dtheta[OFFSET:], slave.dv[OFFSET:]),
            ImuRecord(master.t[:-OFFSET], master.dtheta[:-OFFSET], master.dv[:-OFFSET]), nav,
            LEVER)


CORRUPTIONS = {
    "degrees": (degrees, "slave angle increments in degrees, not radians (slave rates 57.3x"),
    "swapped": (swapped, "swapped or sign-flipped axes: slave x, y, z follow master +y, +x, +z"),
    "lever-sign": (lever_sign, "lever arm of the wrong sign"),
    "late": (late, "time offset: the slave's data lag the master's by 0.50 s"),
    "early": (early, "time offset: the slave's data lead the master's by 0.50 s"),
}


def _model(scheme):
    return "mu" if NEEDS_MU.intersection(parse_scheme(scheme)) else "nav"


def _align_corrupted(run, corruption, scheme):
    slave, master, nav, r = CORRUPTIONS[corruption][0](run)
    return transfer_align(slave, master, nav, r, scheme, priors(), model=_model(scheme))


@pytest.mark.parametrize("scheme", ["velocity+attitude", "velocity", "acceleration",
                                    "position"])
@pytest.mark.parametrize("corruption", list(CORRUPTIONS))
def test_plainly_wrong_data_fail_with_the_named_cause(weave_run, corruption, scheme):
    res = _align_corrupted(weave_run, corruption, scheme)
    c = res.consistency
    assert not c.consistent
    assert c.reason.startswith(CORRUPTIONS[corruption][1]), c.reason
    s = res.summary()
    assert s["consistent"] is False and s["consistency_reason"] == c.reason
    # The innovations alone are far off too (measured: at least 9x the bound with position
    # matching, 8e3x with the others), except where the scheme is blind to the corruption
    # (specific-force matching ignores the slave gyros) or too conservative to see it
    # (position matching with its 1 m master sigma takes the 10 m lever-arm error at a NIS
    # ratio of 1): there the data checks alone fail the run.
    if (corruption, scheme) not in (("degrees", "acceleration"), ("lever-sign", "position")):
        least = 5.0 if scheme == "position" else 1e3
        assert c.nis_window_median > least * c.nis_bound, (c.nis_window_median, c.nis_bound)


def test_a_wrong_lever_arm_does_not_matter_to_rate_matching(weave_run):
    """Rate matching has no lever arm: the result is right and the check says so."""
    slave, master, nav, truth = weave_run
    res = transfer_align(slave, master, nav, -LEVER, "angular-rate", priors(), truth=truth)
    assert res.consistency.consistent
    assert np.all(np.abs(res.mu_error[-1]) < 3 * res.sigma_mu[-1])


def test_master_angle_increments_in_degrees_are_named(weave_run):
    slave, master, nav, truth = weave_run
    bad = ImuRecord(master.t, master.dtheta / DEG, master.dv)
    res = transfer_align(slave, bad, nav, LEVER, "velocity+attitude", priors())
    assert res.consistency.reason == ("master angle increments in degrees, not radians "
                                      "(master rates 57.3x the slave's)")


def test_velocity_increments_in_feet_are_named_without_a_manoeuvre():
    """Level flight excites no rate: the rate checks say nothing, the specific force
    (gravity) still shows the unit."""
    slave, master, nav, truth = make_run(6, roll_amp_deg=0.0)
    feet = ImuRecord(slave.t, slave.dtheta, slave.dv / 0.3048)
    cause, text = diagnose(feet, master, LEVER)
    ratio = float(re.search(r"specific force ([0-9.]+)x the master's", text).group(1))
    assert cause == "units" and text.startswith("velocity increments in another unit")
    assert ratio == pytest.approx(1 / 0.3048, abs=0.01)       # the slave's bias: 1e-3
    # degrees under a rate of 1e-4 rad/s: nothing the rate checks can tell from noise
    assert diagnose(ImuRecord(slave.t, slave.dtheta / DEG, slave.dv), master, LEVER) is None


def test_other_lever_arms_name_the_one_the_data_fit(weave_run):
    slave, master, nav, truth = weave_run
    # the roll axis is y: the lever arm's y component is unobservable, fitted as 0
    fit = Finding("lever-arm", "lever arm does not fit the slave's specific force, which fits "
                               "r = (5.00, 0.00, 0.00) m")
    for r in ([0.0, 5.0, 0.0], [0.0, 0.0, 0.0]):
        assert diagnose(slave, master, np.array(r)) == fit


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("flexure", [None, "noise", "states"])
def test_honest_runs_of_every_scheme_pass(scheme, flexure):
    run = make_run(4, flexure=LIGHT_FLEX, **WEAVE) if flexure else make_run(3, **WEAVE)
    model = {None: _model(scheme), "noise": "mu", "states": "flexure"}[flexure]
    res = align(run, scheme, model=model, flexure=LIGHT_FLEX if flexure else None)
    c = res.consistency
    assert c.consistent, c
    # measured at most 1.4 over the 248 runs of the module docstring
    assert c.nis_window_max < 2.0 and c.nis_converged < 2.0, c
    assert res.summary()["consistent"] is True and "consistency_reason" not in res.summary()
    assert diagnose(*run[:2], LEVER) is None


@pytest.mark.parametrize("period, measurement", [(0.01, "sample"), (0.5, "average"),
                                                 (2.0, "sample")])
def test_honest_runs_pass_at_any_filter_period(weave_run, period, measurement):
    res = align(weave_run, filter_period_s=period, measurement=measurement)
    assert res.consistency.consistent, res.consistency


def test_innovation_test_on_chi_square_draws():
    """An honest filter's NIS (chi-square, p dof) passes over 200 seeds; a conservative one
    (NIS x 0.1) passes; NIS 30x too large fails; a short burst does not (sustained only);
    a diverged (inf / NaN) filter fails."""
    p, m = 6, 200
    bound = NIS_MODEL_MARGIN * chi2.ppf(1 - NIS_ALPHA, 50 * p) / (50 * p)
    for seed in range(200):
        nis = chi2.rvs(p, size=m, random_state=seed)
        passed, stats = innovation_test(nis, p, 0.1)
        assert passed and stats["nis_window_max"] < 1.5, stats
        assert innovation_test(0.1 * nis, p, 0.1)[0]
        assert not innovation_test(30.0 * nis, p, 0.1)[0]
    assert stats["nis_bound"] == pytest.approx(bound) and stats["nis_window_s"] == 5.0
    burst = chi2.rvs(p, size=m, random_state=0)
    burst[20:40] *= 100.0                 # 2 s of a 20 s record
    passed, stats = innovation_test(burst, p, 0.1)
    assert passed and stats["nis_window_max"] > bound
    late_wrong = chi2.rvs(p, size=m, random_state=0)
    late_wrong[120:] *= 100.0             # wrong after convergence
    assert not innovation_test(late_wrong, p, 0.1)[0]
    for bad in (np.inf, np.nan):
        nis = chi2.rvs(p, size=m, random_state=0)
        nis[50:] = bad
        assert not innovation_test(nis, p, 0.1)[0]


def test_unknown_cause_when_the_data_checks_find_nothing(weave_run):
    """A master navigation whose attitude is 0.5 s late against its IMU (a bus latency):
    the IMU records agree, the attitude innovations do not."""
    slave, master, nav, truth = weave_run
    C_late = np.concatenate([np.repeat(nav.C_bn[:1], OFFSET, axis=0), nav.C_bn[:-OFFSET]])
    late_nav = type(nav)(nav.t, nav.lat, nav.lon, nav.h, nav.v_n, C_late)
    res = transfer_align(slave, master, late_nav, LEVER, "velocity+attitude", priors())
    assert not res.consistency.consistent and res.consistency.reason == UNKNOWN
    assert res.consistency.nis_window_median > 100 * res.consistency.nis_bound


def test_swapped_axes_without_rotation_are_told_by_the_specific_force():
    """Level flight accelerating and decelerating (0.5 m/s^2 along y), no rotation: gravity
    and the acceleration fix two axes; the third one's sign is not named."""
    rng = np.random.default_rng(0)
    t = np.arange(1, 6001) * 0.01
    f = np.column_stack([np.zeros_like(t), 0.5 * np.sin(2 * np.pi * t / 30.0),
                         np.full_like(t, 9.8)])
    w = np.broadcast_to([0.0, 5e-5, 5e-5], f.shape)          # Earth rate only
    master = ImuRecord(t, w * 0.01, f * 0.01)
    slave = ImuRecord(t, w * 0.01, (f + rng.normal(0.0, 0.1, f.shape)) * 0.01)
    assert diagnose(slave, master, LEVER) is None
    swapped = ImuRecord(t, slave.dtheta[:, [1, 0, 2]], slave.dv[:, [1, 0, 2]])
    assert diagnose(swapped, master, LEVER) == Finding(
        "axes", "swapped or sign-flipped axes: slave x, y, z follow master +y, +-x, +z")


def test_a_bus_latency_ignored_is_named_as_a_time_offset(weave_run):
    """A 50 Hz bus 20 ms late, no master IMU: with the latency given the run is consistent;
    ignored, the window NIS is ~2e3x its bound and the cause is named with its lag."""
    slave, _, nav, truth = weave_run
    slave = slave.slice_time(0.05, 19.95)           # what the late bus covers
    bus = bus_nav(nav, 50, 0.02)
    given = transfer_align(slave, None, bus, LEVER, "velocity+attitude", priors(),
                           latency_s=0.02)
    assert given.consistency.consistent, given.consistency
    ignored = transfer_align(slave, None, bus, LEVER, "velocity+attitude", priors())
    c = ignored.consistency
    assert c.reason == "time offset: the slave's data lead the master's by 0.02 s"
    assert c.nis_window_median > 1e3 * c.nis_bound
