"""Issue 4's "Must show" items for transfer alignment, on real JSBSim flights.

Every flight is flown once per module (a fixture; ~0.3 s per 60 s of JSBSim); the
Monte-Carlo runs vary only the sensor seed (IMU errors, master INS initial errors,
flexure and vibration draws) through :func:`testbed.synth.run.synthesize_run`. The true
mounting misalignment is the scenario's fixed mu = [10', 20', 30'] (not drawn from the
filter's 60' prior), so a seed average of the error need not be zero while the filter
is still converging; honesty is judged per seed against the filter's own sigma.

Measured numbers (20 seeds, velocity+attitude matching at 0.1 s, tactical slave with
its scale-factor / non-orthogonality states, wing rock 20 deg at 0.2 Hz, 737, 200 m/s):

(a) rigid wing, nominal vibration: mu_x, mu_z rms error 0.32' / 0.33' at 20 s, sigma
    0.36' / 0.37', and the same at 60 s (sigma 0.33' / 0.35'): a floor set by the
    slave's gyro non-orthogonality (20" = 0.33' prior per element; with that sigma set to
    zero in the filter the mu_x, mu_z sigma falls to 0.09' at 60 s while the truth's
    non-orthogonality leaves 0.25' of error -- i.e. the 0.33' floor is real and must be
    carried). mu_y (roll axis) rms error 1.25' at 20 s, sigma 1.88'; 0.91' / 1.24' at
    60 s: the roll-axis mounting angle is tied to the lateral accelerometer bias
    (1000 ug = 3.4') through the tilt ambiguity, which a +-20 deg roll separates only
    slowly (its final correlation with nabla_x is asserted below). So the issue's
    "every axis within 0.5' after 20 s" is refuted for mu_y on this flight (true for mu_x
    and mu_z at the 1-sigma level only, 0.36' sigma); 100 % of errors are inside 3 sigma.
    Manoeuvres within the 737 envelope that do better on mu_y (sigma at 20 s / 60 s):
    wing rock 20 deg 0.23 Hz 1.81' / 1.19'; 30 deg 0.15 Hz 1.39' / 0.89';
    45 deg 0.1 Hz 0.89' / 0.56'; s-turn +-45 deg, 10 s half period, 30 deg/s roll
    0.70' / 0.44' (the only one with every sigma < 0.5' -- at 60 s, not at 20 s).
(b) light flexure sigma [2, 3, 2]', tau 0.5 s, flexure states: rms error ~1.4/1.9/1.3'
    at 20 s, ~0.8/1.1/1.0' at 60 s; sigma 1.4/2.4/1.5' -> 0.9/1.7/0.9'.
(c) heavy flexure sigma 8', tau 10 s (40 seeds): only mu + the run-mean of theta is
    observable; rms error 4.8/1.9/4.1' at 60 s (states; 6.2/2.0/5.3' as noise), sigma
    3.95/4.22/3.95' (4.9/4.2/4.8'), 97.5-100 % inside 3 sigma, rms(err/sigma) 1.2/0.4/1.0;
    the x, z errors follow the run-mean flexure (correlation 0.8-0.95).
Level flight: mu_z sigma stays ~46' (prior 60'), error ~35', mu_x, mu_y ~3.5' (accel bias).
Filter period beating with the manoeuvre (wing rock 0.25 Hz, 19 deg; period 2.0 s,
measurements sampled at the roll zero crossings): mu_x, mu_z sigma 2.7' / 5.5' at 60 s
against 0.47' at a 1.5 s period; averaged measurements over the 2.0 s period instead keep
mu_x, mu_z but leave mu_y at 3.3' (1.2' at 0.1 s).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chi2

from aircraft_scenarios import apply_overrides, load_scenario
from sinsalign.sensors import GRADES
from sinsalign.units import ARCMIN, G0, UG
from sinsalign.transfer.states import MU, NABLA
from testbed.flight.simulate import fly_truth
from testbed.synth.run import synthesize_run
from testbed.commands.transfer import run_transfer
from testbed.commands.transfer_inputs import inputs_from_products

pytestmark = pytest.mark.slow          # every test here flies JSBSim

SCHEME = "velocity+attitude"
N_SEEDS = 20
RIGID = ["sensors.flexure.sigma_arcmin=[0,0,0]", "sensors.flexure.bending_rad_per_g=[0,0,0]"]
LIGHT = ["sensors.flexure.bending_rad_per_g=[0,0,0]", "sensors.flexure.sigma_arcmin=[2,3,2]",
         "sensors.flexure.tau_s=[0.5,0.5,0.5]"]
HEAVY = ["sensors.flexure.bending_rad_per_g=[0,0,0]", "sensors.flexure.sigma_arcmin=[8,8,8]",
         "sensors.flexure.tau_s=[10,10,10]"]
#: Heavy flexure (tau 10 s over 60 s) gives about one independent draw of the run-mean
#: flexure per seed; 20 seeds leave the sample rms of err / sigma +-16 % uncertain (seeds
#: 0-19 give 1.5 on mu_x, seeds 20-79 give 1.14), so this case uses 40.
N_SEEDS_HEAVY = 40
#: Fraction of seeds whose error must lie inside the filter's 3 sigma, per axis.
INSIDE_3SIGMA = 0.95
#: The tactical slave's accelerometer bias over g: the tilt the bias imitates [arcmin]
#: (1000 ug: 3.44').
TILT_AMBIGUITY_ARCMIN = GRADES["tactical"].accel_bias_ug * UG / G0 / ARCMIN

_FLIGHTS = {}


def _flight(name, *overrides):
    key = (name, overrides)
    if key not in _FLIGHTS:
        spec = apply_overrides(load_scenario(name), list(overrides))
        _FLIGHTS[key] = (spec, fly_truth(spec))
    return _FLIGHTS[key]


class MonteCarlo:
    """Errors and sigmas [arcmin] of mu over seeds, at chosen times after the start."""

    def __init__(self, flight, sensors, seeds, times, *, period=0.1, flexure="noise",
                 measurement="average"):
        spec, df = flight
        self.times = tuple(times)
        err, sig, flex_mean, corr_y = [], [], [], []
        for seed in seeds:
            s = apply_overrides(spec, list(sensors) + [f"sensors.seed={seed}"])
            p = synthesize_run(s, df)
            r = run_transfer(inputs_from_products(p, s), SCHEME, period,
                             flexure_handling=flexure, measurement=measurement)
            k = [min(np.searchsorted(r.t, r.t[0] + t - 1e-9), len(r.t) - 1) for t in times]
            err.append(r.mu_error[k] / ARCMIN)
            sig.append(r.sigma_mu[k] / ARCMIN)
            flex_mean.append(p.flex.theta.mean(axis=0) / ARCMIN)
            P = r.P
            corr_y.append(P[MU.start + 1, NABLA.start] / np.sqrt(
                P[MU.start + 1, MU.start + 1] * P[NABLA.start, NABLA.start]))
            self.end = r.t[-1] - r.t[0]
        self.err = np.array(err)            # (seeds, times, 3)
        self.sig = np.array(sig)
        self.flex_mean = np.array(flex_mean)  # run-mean truth flexure (seeds, 3)
        self.corr_mu_y_nabla_x = np.array(corr_y)

    def at(self, t):
        return self.times.index(t)

    def rms(self, t):
        return np.sqrt(np.mean(self.err[:, self.at(t)] ** 2, axis=0))

    def sigma(self, t):
        return np.mean(self.sig[:, self.at(t)], axis=0)

    def inside(self, t, n_sigma=3.0):
        i = self.at(t)
        return np.mean(np.abs(self.err[:, i]) <= n_sigma * self.sig[:, i], axis=0)

    def table(self):
        return "\n".join(f"t={t:5.1f}s rms err {np.round(self.rms(t), 2)} sigma "
                         f"{np.round(self.sigma(t), 2)} inside 3s {self.inside(t)}"
                         for t in self.times)


def _assert_honest(mc, t):
    assert np.all(mc.inside(t) >= INSIDE_3SIGMA), mc.table()


def _assert_not_overconfident(mc):
    """Few seeds (5-8): the normalised errors z = err / sigma of each axis, at each time,
    sum (z^2 over the seeds) to at most the top of the chi-square 95 % band of that many
    degrees of freedom. Only the top: the true mu is fixed, not drawn from the filter's
    prior, so an axis still converging is below the band's bottom (module docstring)."""
    z = mc.err / mc.sig                                  # (seeds, times, 3)
    top = chi2.ppf(0.975, len(z))
    assert np.all(np.sum(z**2, axis=0) <= top), (np.sum(z**2, axis=0), top, mc.table())


# --- flights (one JSBSim run each per module) -------------------------------------------

@pytest.fixture(scope="module")
def wing_rock():
    return _flight("wing-rock", "duration_s=60")


# --- (a) rigid wing ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def rigid_mc(wing_rock):
    return MonteCarlo(wing_rock, RIGID, range(N_SEEDS), (5, 10, 20, 40, 60))


def test_rigid_wing_rock_is_honest_over_seeds(rigid_mc):
    for t in (20, 60):
        _assert_honest(rigid_mc, t)
    # the normalised errors are not inflated either: an honest filter's sum of z^2 over
    # N seeds is chi-square with N degrees of freedom; it stays under the 95 % band's top
    # (the roll axis is conservative, below the band's bottom: see the module docstring)
    z = rigid_mc.err[:, -1] / rigid_mc.sig[:, -1]
    n = len(z)
    assert np.all(np.sum(z**2, axis=0) <= chi2.ppf(0.975, n)), rigid_mc.table()


def test_rigid_wing_rock_half_arcmin_at_20s_holds_for_pitch_and_yaw_axes_only(rigid_mc):
    """Issue claim: every mu axis within 0.5' after 20 s. Measured: x, z yes (1 sigma), y no."""
    s20, e20, s60 = rigid_mc.sigma(20), rigid_mc.rms(20), rigid_mc.sigma(60)
    # mu_x, mu_z: reached by 20 s (0.36' sigma, 0.33' rms error) ...
    assert np.all(s20[[0, 2]] < 0.5) and np.all(e20[[0, 2]] < 0.5), rigid_mc.table()
    # ... and floored there (gyro non-orthogonality, 20" = 0.33'): no gain by 60 s
    assert np.all(s60[[0, 2]] > 0.25) and np.all(s60[[0, 2]] > 0.8 * s20[[0, 2]])
    # mu_y (roll axis): NOT 0.5' at 20 s -- sigma ~1.9', error ~1.2'; ~1.2' sigma at 60 s.
    # Neither the sigma nor the error (20 seeds) is within the claim, the error stays
    # inside the sigma (the fixed mu, see the module docstring), and the sigma is bounded
    # by the tilt ambiguity: mu_y is known at least as well as the lateral accelerometer
    # bias, sigma_nabla / g (1000 ug = 3.44').
    assert 2 * 0.5 < s20[1] < TILT_AMBIGUITY_ARCMIN and 0.5 < e20[1] < s20[1], rigid_mc.table()
    # still converging, slowly, by 60 s: still above the claim
    assert 0.5 < s60[1] < 0.8 * s20[1], rigid_mc.table()


def test_rigid_roll_axis_mu_is_tied_to_lateral_accelerometer_bias(rigid_mc):
    """The filter says why mu_y is slow: mu_y and nabla_x stay strongly correlated."""
    assert np.all(np.abs(rigid_mc.corr_mu_y_nabla_x) > 0.7), rigid_mc.corr_mu_y_nabla_x


@pytest.mark.parametrize("name, overrides, sigma_y_20s, sigma_max_60s", [
    ("wing-rock", ("wing_rock.amplitude_deg=45", "wing_rock.frequency_hz=0.1"), 1.1, 0.7),
    ("s-turn", ("s_turn.bank_deg=45", "s_turn.half_period_s=10", "s_turn.roll_rate_dps=30"),
     0.9, 0.5),
])
def test_larger_manoeuvres_in_the_envelope_observe_the_roll_axis_better(
        name, overrides, sigma_y_20s, sigma_max_60s):
    """Baseline sigma_y at 20 s is 1.9': a 45 deg wing rock gets 0.9', a 45 deg s-turn 0.7'
    (and every axis below 0.5' 1-sigma at 60 s); not overconfident over 5 seeds."""
    mc = MonteCarlo(_flight(name, "duration_s=60", *overrides), RIGID, range(5), (20, 60))
    assert mc.sigma(20)[1] < sigma_y_20s, mc.table()
    assert np.all(mc.sigma(60) < sigma_max_60s), mc.table()
    _assert_not_overconfident(mc)


# --- (b) light random flexure -----------------------------------------------------------

@pytest.mark.parametrize("handling", ["noise", "states"])
def test_light_flexure_every_axis_within_3_arcmin(wing_rock, handling):
    mc = MonteCarlo(wing_rock, LIGHT, range(N_SEEDS), (20, 60), flexure=handling)
    _assert_honest(mc, 60)
    _assert_honest(mc, 20)
    # rms error and the filter's sigma within 3' on every axis, at 20 s and at the end
    for t in (20, 60):
        assert np.all(mc.rms(t) < 3.0) and np.all(mc.sigma(t) < 3.0), mc.table()
    # at the end, >= 90 % of the seeds have every axis within 3'
    assert np.mean(np.all(np.abs(mc.err[:, -1]) < 3.0, axis=1)) >= 0.9, mc.table()


# --- (c) heavy flexure ------------------------------------------------------------------

@pytest.mark.parametrize("handling", ["noise", "states"])
def test_heavy_flexure_is_honest_and_shows_its_floor(wing_rock, handling):
    times = (5, 10, 20, 40, 60)
    mc = MonteCarlo(wing_rock, HEAVY, range(N_SEEDS_HEAVY), times, flexure=handling)
    for t in (20, 60):
        _assert_honest(mc, t)
    # the floor: with tau = 10 s over 60 s, mu_x and mu_z stay several arc-minutes off
    # (rms 4-7') and the filter says so (sigma > 2'), while mu_y benefits from the roll
    assert np.all(mc.rms(60)[[0, 2]] > 2.0) and np.all(mc.sigma(60) > 2.0), mc.table()
    # sigma falls with time, slowly (a floor, not convergence)
    s = np.array([mc.sigma(t) for t in times])
    assert np.all(np.diff(s, axis=0) <= 1e-6) and np.all(s[-1] > 0.3 * s[2]), mc.table()
    # what is observed is mu + the run-mean of the flexure: the error follows it
    for i in (0, 2):
        c = np.corrcoef(mc.err[:, -1, i], mc.flex_mean[:, i])[0, 1]
        assert c > 0.7, (i, c)


# --- level flight: the yaw axis ---------------------------------------------------------

def test_level_flight_leaves_the_yaw_axis_unobservable_and_says_so():
    mc = MonteCarlo(_flight("level", "duration_s=60"), RIGID, range(8), (20, 60))
    # mu_z (yaw): sigma stays near its 60' prior, error tens of arc-minutes, covered
    assert np.all(mc.sig[:, :, 2] > 30.0), mc.table()
    # the tilt axes are known to the accelerometer-bias level (1000 ug = 3.4'), no better:
    # without a manoeuvre a bias looks exactly like a tilt (tolerance: 25 % of it)
    np.testing.assert_allclose(mc.sigma(60)[:2], TILT_AMBIGUITY_ARCMIN, rtol=0.25,
                               err_msg=mc.table())
    _assert_not_overconfident(mc)
    # ... while the wing rock pins the yaw axis below 0.5' (see the rigid case)


# --- filter period beating with the manoeuvre -------------------------------------------

@pytest.fixture(scope="module")
def rock_025():
    # 0.25 Hz at 19 deg: 29.8 deg/s roll rate, inside the 737's 30 deg/s
    return _flight("wing-rock", "duration_s=60", "wing_rock.frequency_hz=0.25",
                   "wing_rock.amplitude_deg=19")


def test_filter_period_beating_with_the_wing_rock_is_visible_in_sigma(rock_025):
    """Samples every 2.0 s = 1/(2f) land on the roll zero crossings: mu_x, mu_z stay
    unobservable (sigma 2.7' / 5.5' at 60 s) while 1.5 s gets them to ~0.5'."""
    seeds = range(8)
    beat = MonteCarlo(rock_025, RIGID, seeds, (20, 60), period=2.0, measurement="sample")
    clean = MonteCarlo(rock_025, RIGID, seeds, (20, 60), period=1.5, measurement="sample")
    for mc in (beat, clean):
        _assert_not_overconfident(mc)
    assert np.all(beat.sigma(60)[[0, 2]] > 2.0), beat.table()
    assert np.all(clean.sigma(60)[[0, 2]] < 0.7), clean.table()
    assert np.all(beat.rms(60)[[0, 2]] > 3.0 * clean.rms(60)[[0, 2]]), (beat.table(),
                                                                       clean.table())


def test_averaging_over_a_half_cycle_washes_out_the_roll_axis(rock_025):
    """Averaged measurements over 2.0 s (half a rock cycle) keep mu_x, mu_z but the
    roll-axis mu_y stays at ~3.3' (1.2' with a 0.1 s period), and sigma says so."""
    seeds = range(8)
    slow = MonteCarlo(rock_025, RIGID, seeds, (60,), period=2.0, measurement="average")
    fast = MonteCarlo(rock_025, RIGID, seeds, (60,), period=0.1, measurement="average")
    for mc in (slow, fast):
        _assert_not_overconfident(mc)
    assert slow.sigma(60)[1] > 2.0 * fast.sigma(60)[1], (slow.table(), fast.table())
    assert np.all(slow.sigma(60)[[0, 2]] < 0.7), slow.table()


@pytest.mark.parametrize("scheme", ["acceleration", "angular-rate", "velocity+attitude"])
def test_error_free_rigid_wing_lever_arm_terms_are_consistent(scheme):
    # Error-free IMUs, no flexure or vibration: what is left is the consistency of the
    # truth's lever-arm kinematics with the filter's compensation (omega_dot x r and
    # omega x (omega x r) reach 7 m/s^2 here). With JSBSim's logged body rates taken at
    # face value (they belong to the step after each sample) acceleration matching was
    # off by 2' against a 0.4' sigma; with rates at the samples it is within 0.1'.
    spec, flight = _flight("wing-rock", "duration_s=60", "sensors.imu_errors=false",
                           "sensors.vibration.modes=[]",
                           "sensors.vibration.broadband_accel_rms_mps2=0", *RIGID)
    result = run_transfer(inputs_from_products(synthesize_run(spec, flight), spec), scheme, 0.1)
    err, sigma = np.abs(result.mu_error[-1]), result.sigma_mu[-1]
    observed = sigma < 0.5 * ARCMIN
    # Axes the manoeuvre observes (sigma < 0.5'): within 0.1'; the others (the yaw axis of
    # rate/acceleration matching, sigma 1.2') still well inside their sigma.
    assert np.all(err[observed] < 0.1 * ARCMIN), err / ARCMIN
    assert np.all(err[~observed] < sigma[~observed]), err / ARCMIN
