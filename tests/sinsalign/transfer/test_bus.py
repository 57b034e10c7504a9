"""The master as a bus delivers it: spline round trips, transfer without a master IMU, the
latency estimated or ignored (issue 9's "Bus data"), the antimeridian and bad input."""

import conftest
import numpy as np
import pytest
from conftest import LEVER, WEAVE, make_run, master_flight, priors
from test_latency import bus_nav

from sinsalign import earth
from sinsalign.errors import InputError
from sinsalign.rotations import dcm_to_rotvec
from sinsalign.strapdown import NavSolution, increments_from_trajectory
from sinsalign.transfer import SCHEMES, transfer_align
from sinsalign.rotations import wrap_pi
from sinsalign.transfer.bus import BusMaster
from sinsalign.transfer.latency import LatencyModel
from sinsalign.units import ARCMIN, ARCSEC

#: Fourth time derivatives of the weave flight: roll 20 deg at 0.5 Hz [rad/s^4] and the
#: velocity's heading weave, 200 m/s turned 10 deg at 0.1 Hz [m/s^5].
ROLL_D4 = np.radians(20.0) * (2 * np.pi * 0.5) ** 4
VEL_D4 = 200.0 * np.radians(10.0) * (2 * np.pi * 0.1) ** 4
G = 9.8


def _bounds(h):
    """Cubic-spline interpolation bounds (Hall and Meyer 1976) for bus interval h [s]:
    values ``5/384 h^4 |f''''|``, first derivatives ``h^3 / 24 |f''''|``."""
    att = 5.0 / 384.0 * h**4 * ROLL_D4
    rate = h**3 / 24.0 * ROLL_D4
    return att, rate, G * att + h**3 / 24.0 * VEL_D4


@pytest.fixture(scope="module")
def weave_truth():
    master, w_nm = master_flight(20.0, **WEAVE)
    C_nb = np.swapaxes(master.C_bn, -1, -2)
    w_in = earth.omega_ie_n(master.lat) + earth.omega_en_n(master.lat, master.h, master.v_n)
    return master, w_nm + np.einsum("kij,kj->ki", C_nb, w_in), increments_from_trajectory(master)


@pytest.mark.parametrize("rate_hz", [10, 50, 100])
def test_round_trip_within_the_spline_bounds(weave_truth, rate_hz):
    """The weave flight's truth sent at 10, 50, 100 Hz and interpolated back onto 100 Hz:
    attitude, body rate, increments and specific force within the cubic spline's bounds
    beyond 5 bus intervals of the ends, and within 1.5x of them at the ends (where the
    padding's fitted quartic rules: 1.27x for the rate at 10 Hz); the estimated
    interpolation sigmas cover the RMS errors and stay inside the bounds. Measured, 10 / 50 Hz: attitude 1.9 / 0.003 arcsec,
    rate 2.7e-4 / 1.4e-6 rad/s, specific force 2.0e-4 / 3.1e-7 m/s^2 (max)."""
    master, w_ib, (_, dth, dv) = weave_truth
    h = 1.0 / rate_hz
    bus = BusMaster(bus_nav(master, rate_hz))
    nav, inc = bus.nav_at(master.t), bus.increments(master.t)
    dt = np.diff(master.t)[:, None]
    errors = {"att": dcm_to_rotvec(np.swapaxes(master.C_bn, -1, -2) @ nav.C_bn),
              "omega": inc.omega - w_ib, "rate": (inc.dtheta - dth) / dt,
              "f": (inc.dv - dv) / dt}
    att_b, rate_b, f_b = _bounds(h)
    floor = 1e-9     # rounding of the 100 Hz round trip, which is exact
    inner = (master.t[1:] > 5 * h) & (master.t[1:] < master.t[-1] - 5 * h)
    for name, bound in (("att", att_b), ("omega", rate_b), ("rate", rate_b), ("f", f_b)):
        e = np.abs(errors[name][-len(inner):])
        assert np.max(e[inner]) <= bound + floor, name
        assert np.max(e) <= 1.5 * bound + floor, name
    s = bus.interpolation_sigmas(master.t)
    rms = {k: np.sqrt(np.mean(e**2)) for k, e in errors.items()}
    assert rms["att"] <= s.att_rad <= att_b + floor
    assert max(rms["omega"], rms["rate"]) <= s.rate_rad_s <= rate_b + floor
    assert rms["f"] <= s.f_mps2 <= f_b + floor


@pytest.mark.parametrize("scheme", SCHEMES)
def test_every_scheme_without_a_master_imu(weave_run, scheme):
    """A 50 Hz bus and no master IMU: every scheme's mu within 3 sigma, as with the IMU."""
    slave, _, nav, truth = weave_run
    r = transfer_align(slave, None, bus_nav(nav, 50), LEVER, scheme, priors(), truth=truth)
    assert np.all(np.abs(r.mu_error[-1]) < 3 * r.sigma_mu[-1]), r.mu_error[-1] / ARCMIN
    assert r.master_latency_s == 0.0 and r.latency_s is None


#: Issue 9's "Bus data": 50 Hz bus, 20 ms latency, no master IMU, wing rock, 8 seeds.
BUS_SCHEMES = ("velocity+attitude", "velocity+angular-rate", "acceleration")
SEEDS = range(100, 108)


@pytest.fixture(scope="module")
def latency_runs():
    out = {}
    for seed in SEEDS:
        slave, _, nav, truth = make_run(seed)
        # The late bus covers [0.02, 20.02] s: align the part it covers when taken as on time.
        slave = slave.slice_time(0.05, 19.95)
        for scheme in BUS_SCHEMES:
            for case, bus, kw in (("zero", bus_nav(nav, 50), {}),
                                  ("estimated", bus_nav(nav, 50, 0.02),
                                   dict(latency=LatencyModel(sigma0_s=0.05))),
                                  ("ignored", bus_nav(nav, 50, 0.02), {})):
                r = transfer_align(slave, None, bus, LEVER, scheme, priors(), truth=truth, **kw)
                out.setdefault((scheme, case), []).append(r)
    return out


def _rms(results):
    return np.sqrt(np.mean([r.mu_error[-1] ** 2 for r in results], axis=0))


@pytest.mark.parametrize("scheme", BUS_SCHEMES)
def test_latency_estimated_as_good_as_none(latency_runs, scheme):
    """With the 20 ms estimated, the RMS |mu| error per axis within 1.2x of the zero-latency
    bus's, and every latency estimate within 3 sigma of 20 ms; ignored, the latency biases mu
    by over 3x the estimated case's RMS on some axis. Measured (RMS arcmin, zero / estimated /
    ignored): velocity+attitude (0.049, 0.107, 0.033) / (0.043, 0.111, 0.035) / (0.209, 1.726,
    0.041); velocity+angular-rate (0.052, 0.296, 0.033) / (0.045, 0.264, 0.035) / (0.283, 72.1,
    0.134); acceleration (0.103, 0.080, 0.278) / (0.085, 0.072, 0.268) / (0.121, 0.290, 0.363);
    latency errors within 2 sigma (sigma 3-5 us)."""
    zero, est, ign = (_rms(latency_runs[scheme, c]) for c in ("zero", "estimated", "ignored"))
    assert np.all(est <= 1.2 * zero), (est / ARCMIN, zero / ARCMIN)
    for r in latency_runs[scheme, "estimated"]:
        assert abs(r.latency_s - 0.02) <= 3 * r.sigma_latency_s, (r.latency_s, r.sigma_latency_s)
        assert r.summary()["latency_s"] == pytest.approx(r.latency_s)
    assert np.max(ign / est) >= 3.0, (ign / ARCMIN, est / ARCMIN)


@pytest.mark.parametrize("scheme", ["position", "velocity"])
def test_flight_across_the_antimeridian(monkeypatch, scheme):
    """The weave flight moved to cross 180 deg (its longitude swings +-1e-5 rad about it)
    aligns as it does at 108 deg E, with a master IMU and from the bus alike: the Earth's
    geometry does not depend on longitude, so mu agrees to 1e-3 arcmin."""
    runs = [make_run(4, **WEAVE)]
    swing = runs[0][2].lon - conftest.LON0
    monkeypatch.setattr(conftest, "LON0", np.pi - 0.5 * (swing.min() + swing.max()))
    slave, master, nav, truth = make_run(4, **WEAVE)
    assert np.ptp(wrap_pi(nav.lon)) > np.pi        # it does cross
    nav = NavSolution(nav.t, nav.lat, wrap_pi(nav.lon), nav.h, nav.v_n, nav.C_bn)
    runs.append((slave, master, nav, truth))
    for master_imu in (True, False):
        mu = [transfer_align(s, m if master_imu else None, bus_nav(n, 50), LEVER, scheme,
                             priors(), truth=t).mu[-1] for s, m, n, t in runs]
        assert np.max(np.abs(mu[1] - mu[0])) <= 1e-3 * ARCMIN, (mu[1] - mu[0]) / ARCSEC


def _with_t(nav, t):
    return NavSolution(t, nav.lat, nav.lon, nav.h, nav.v_n, nav.C_bn)


@pytest.mark.parametrize("case, match", [
    ("negative latency", "latency_s must be within"),
    ("latency over 1 s", "latency_s must be within"),
    ("sparse", "too sparse"),
    ("short", "does not cover|covers"),
    ("unordered", "do not increase"),
    ("latency with master IMU", "leave the master IMU out"),
])
def test_bad_bus_input_is_one_line(weave_run, case, match):
    slave, master_imu, nav, _ = weave_run
    bus, kw, imu = bus_nav(nav, 50), {}, None
    if case == "negative latency":
        kw = dict(latency_s=-0.01)
    elif case == "latency over 1 s":
        kw = dict(latency_s=1.5)
    elif case == "sparse":
        bus = bus_nav(nav, 4)
    elif case == "short":
        bus = bus_nav(NavSolution(nav.t[:1001], nav.lat[:1001], nav.lon[:1001], nav.h[:1001],
                                  nav.v_n[:1001], nav.C_bn[:1001]), 50)
    elif case == "unordered":
        t = bus.t.copy()
        t[[10, 11]] = t[[11, 10]]
        bus = _with_t(bus, t)
    else:
        imu, kw = master_imu, dict(latency=LatencyModel())
    with pytest.raises(InputError, match=match) as info:
        transfer_align(slave, imu, bus, LEVER, "velocity+attitude", priors(), **kw)
    assert "\n" not in str(info.value)
