"""The master as an aircraft data bus delivers it: a navigation solution, no raw IMU.

The master INS sends its navigation solution (attitude, velocity, position) at 10-100 Hz,
stamped when it is received, ``latency`` seconds after it was valid. :class:`BusMaster`
interpolates it onto any times -- attitude on SO(3) by a C2 cubic rotation spline
(:class:`scipy.spatial.transform.RotationSpline`, not per Euler angle), velocity and
position (longitude unwrapped across +-180 deg) by not-a-knot cubic splines, the ends
padded by a quartic fitted to the last five samples -- and derives what a master IMU would
have given:

* the inertial body rate ``omega_ib^b = omega_nb^b + C_nb (omega_ie^n + omega_en^n)``,
  ``omega_nb^b`` the attitude spline's derivative;
* their angle and velocity increments over the slave's sample intervals: those that the
  slave's strapdown integrates back into the interpolated navigation
  (:func:`sinsalign.strapdown.increments_from_trajectory`, the testbed's IMU convention,
  coning and sculling included). The specific force so derived is the velocity's
  derivative less gravity and the Coriolis and transport terms
  (``f^b = C_nb (v_dot + (2 omega_ie^n + omega_en^n) x v - g^n)``, J2 or Somigliana
  gravity of :mod:`sinsalign.earth`), differenced over each interval in the inertial frame.

A cubic spline's values are in error by O(h^4), its derivative by O(h^3) (h the bus
interval), so the derived rates and specific force are the weaker part: at 50 Hz under
a 0.5 Hz, 20 deg wing rock 1.4e-6 rad/s and 3e-7 m/s^2 at most, 10 Hz 2.7e-4 rad/s and
2e-4 m/s^2 (tests/sinsalign/transfer/test_bus.py). Their error is the interpolation's,
not a master IMU's white noise:
:meth:`BusMaster.interpolation_sigmas` estimates it from the data by comparing the splines
of the whole record with those of every second sample (the error of an order-p
interpolant grows by 2^p when h doubles), and :func:`bus_noise` puts it into the
filter's R (:class:`sinsalign.transfer.reference.MasterSource` hands the filter the
master's data on the slave's samples, from a master IMU or from the bus, shifted by the
latency).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

from sinsalign import earth
from sinsalign.errors import InputError
from sinsalign.rotations import dcm_to_rotvec, rotvec_to_dcm, wrap_pi
from sinsalign.strapdown import NavSolution, increments_from_trajectory

#: Largest bus interval the master's rates are interpolated over [s] (5 Hz).
MAX_BUS_INTERVAL_S = 0.2
#: Fewest bus samples a spline (and its half-rate check) is built from.
MIN_BUS_SAMPLES = 8


def check_nav_stamps(t, what="master navigation"):
    """Raise a one-line InputError unless the stamps t (n,) are finite and increasing."""
    t = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(t)):
        raise InputError(f"{what}: time stamps are not finite")
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        k = bad[0] + 1
        raise InputError(f"{what}: time stamps do not increase at sample {k} "
                         f"({t[k - 1]:.9g} then {t[k]:.9g} s)")


#: Samples added beyond each end of the bus record, and the end samples they are fitted to.
_PAD, _FIT = 8, 5


def _pad_times(t):
    """The offsets [s] of the padding before t[0] and after t[-1]: whole end intervals."""
    k = np.arange(1, _PAD + 1)
    return -(t[1] - t[0]) * k[::-1], (t[-1] - t[-2]) * k


def _padded(t, q):
    """Samples q (n, k) extended at both ends by a quartic fitted to its 5 end samples.

    A spline's end conditions spoil its derivative over the first and last few intervals
    (1e-3 rad/s of a rotation spline's rate at 50 Hz); fitted padding moves that
    spoiling out of the record (to 1e-7 rad/s, measured).
    """
    before, after = _pad_times(t)
    fit = np.polynomial.polynomial
    head = fit.polyval(before, fit.polyfit(t[:_FIT] - t[0], q[:_FIT], _FIT - 1)).T
    tail = fit.polyval(after, fit.polyfit(t[-_FIT:] - t[-1], q[-_FIT:], _FIT - 1)).T
    return np.concatenate([head, q, tail])


def _padded_rotations(t, C):
    """Stamps and rotations C (n, 3, 3) padded as :func:`_padded`, in rotation vectors
    relative to each end sample."""
    before, after = _pad_times(t)
    head = C[0] @ rotvec_to_dcm(_padded(t[:_FIT], dcm_to_rotvec(C[0].T @ C[:_FIT]))[:_PAD])
    tail = C[-1] @ rotvec_to_dcm(_padded(t[-_FIT:], dcm_to_rotvec(C[-1].T @ C[-_FIT:]))[-_PAD:])
    return (np.concatenate([t[0] + before, t, t[-1] + after]),
            np.concatenate([head, C, tail]))


class MasterIncrements(NamedTuple):
    """What a master IMU would give on the slave's stamps, derived from the bus nav.

    Attributes
    ----------
    omega : ndarray, shape (n+1, 3)
        Inertial body rate ``omega_ib^b`` at the samples [rad/s].
    dtheta, dv : ndarray, shape (n, 3)
        Angle [rad] and velocity [m/s] increments over the intervals ending at samples 1..n.
    """

    omega: np.ndarray
    dtheta: np.ndarray
    dv: np.ndarray


class InterpolationSigmas(NamedTuple):
    """Estimated RMS interpolation error of the bus-derived quantities (1 sigma, SI).

    Attributes
    ----------
    att_rad, v_mps, pos_m, rate_rad_s, f_mps2 : float
        Attitude [rad], velocity [m/s], position [m], body rate [rad/s] and specific
        force (interval means) [m/s^2], per axis.
    """

    att_rad: float
    v_mps: float
    pos_m: float
    rate_rad_s: float
    f_mps2: float


class BusMaster:
    """Spline interpolation of a master navigation solution and the rates derived from it.

    Parameters
    ----------
    nav : NavSolution
        Master navigation at its own stamps (at least 8, increasing).
    gravity : {"j2", "somigliana"}
        Gravity model removed from the velocity derivative.
    """

    def __init__(self, nav, gravity="j2"):
        t = np.asarray(nav.t, dtype=float)
        check_nav_stamps(t)
        if len(t) < MIN_BUS_SAMPLES:
            raise InputError(f"master navigation has {len(t)} samples; at least "
                             f"{MIN_BUS_SAMPLES} are needed to interpolate it")
        self.t, self.gravity, self._nav = t, gravity, nav
        lon = np.unwrap(np.asarray(nav.lon, dtype=float))
        t_pad, C_bn = _padded_rotations(t, nav.C_bn)
        self.att = RotationSpline(t_pad, Rotation.from_matrix(C_bn))
        self.pos = CubicSpline(t_pad, _padded(t, np.column_stack([nav.lat, lon, nav.h])))
        self.vel = CubicSpline(t_pad, _padded(t, nav.v_n))

    def check_covers(self, ts, what="the slave record"):
        """InputError unless the bus covers ts densely enough (no gap over 0.2 s)."""
        t = self.t
        if t[0] > ts[0] + 1e-9 or t[-1] < ts[-1] - 1e-9:
            raise InputError(f"master navigation covers [{t[0]:g}, {t[-1]:g}] s, "
                             f"not {what} [{ts[0]:g}, {ts[-1]:g}] s")
        inside = slice(max(np.searchsorted(t, ts[0]) - 1, 0), np.searchsorted(t, ts[-1]) + 1)
        gap = float(np.max(np.diff(t[inside])))
        if gap > MAX_BUS_INTERVAL_S + 1e-9:
            raise InputError(f"master navigation too sparse for {what}: a gap of {gap:g} s "
                             f"(at most {MAX_BUS_INTERVAL_S:g} s, i.e. >= 5 Hz)")

    def nav_at(self, ts):
        """Navigation at times ts (n,): a NavSolution, longitude wrapped into [-pi, pi)."""
        ts = np.asarray(ts, dtype=float)
        lat, lon, h = self.pos(ts).T
        return NavSolution(ts, lat, wrap_pi(lon), h, self.vel(ts), self.att(ts).as_matrix())

    def rates(self, ts):
        """Inertial body rate ``omega_ib^b`` at times ts (n,) [rad/s], shape (n, 3)."""
        lat, _, h = self.pos(ts).T
        C_nb = self.att(ts).inv().as_matrix()
        w_in = earth.omega_ie_n(lat) + earth.omega_en_n(lat, h, self.vel(ts))
        return self.att(ts, 1) + np.einsum("kij,kj->ki", C_nb, w_in)

    def increments(self, ts):
        """Master rates at the samples ts (n+1,) and increments over their intervals.

        The increments are those the slave's strapdown integrates back into the
        interpolated navigation (:func:`sinsalign.strapdown.increments_from_trajectory`,
        the testbed's IMU convention, coning and sculling included), so the master and
        slave increments share the strapdown's conventions.
        """
        ts = np.asarray(ts, dtype=float)
        _, dtheta, dv = increments_from_trajectory(self.nav_at(ts), self.gravity)
        return MasterIncrements(self.rates(ts), dtheta, dv)

    def interpolation_sigmas(self, ts):
        """Estimated interpolation errors at the samples ts (n+1,): :class:`InterpolationSigmas`.

        The splines of every second bus sample against these: an interpolant of error
        order p (4 for values, 3 for the derivatives) is ``2^p - 1`` times better than
        their difference; the spline's order drops near the record's ends, so the
        difference is divided by ``2^(p-1) - 1`` (measured to cover the error at 10, 50
        and 100 Hz). Any noise on the bus data shows up in the difference too.
        """
        n = self._nav
        if len(n.t) < 2 * MIN_BUS_SAMPLES:
            raise InputError(f"master navigation has {len(n.t)} samples; at least "
                             f"{2 * MIN_BUS_SAMPLES} are needed to check its interpolation")
        half = BusMaster(NavSolution(n.t[::2], n.lat[::2], n.lon[::2], n.h[::2],
                                     n.v_n[::2], n.C_bn[::2]), self.gravity)
        ts = np.asarray(ts, dtype=float)
        ts = ts[(ts >= half.t[0]) & (ts <= half.t[-1])]
        if len(ts) < 4:
            raise InputError("master navigation too sparse for the slave record: fewer "
                             "than 4 slave samples inside its every-second-sample span")
        full_nav, half_nav = self.nav_at(ts), half.nav_at(ts)
        att = dcm_to_rotvec(np.swapaxes(full_nav.C_bn, -1, -2) @ half_nav.C_bn)
        R_M, R_N = earth.radii(full_nav.lat)
        d_pos = np.column_stack([(half_nav.lat - full_nav.lat) * R_M,
                                 wrap_pi(half_nav.lon - full_nav.lon) * R_N
                                 * np.cos(full_nav.lat), half_nav.h - full_nav.h])
        full, coarse = self.increments(ts), half.increments(ts)
        dt = np.diff(ts)[:, None]

        def rms(d, order):
            return float(np.sqrt(np.mean(np.square(d)))) / (2.0**(order - 1) - 1.0)

        return InterpolationSigmas(
            rms(att, 4), rms(half_nav.v_n - full_nav.v_n, 4), rms(d_pos, 4),
            rms(coarse.omega - full.omega, 3), rms((coarse.dv - full.dv) / dt, 3))


def master_from_nav(nav, ts, gravity="j2"):
    """The master navigation and its would-be IMU on the slave's samples ts (n+1,).

    Returns
    -------
    nav_at_ts : NavSolution
    increments : MasterIncrements
    """
    bus = BusMaster(nav, gravity)
    bus.check_covers(ts)
    return bus.nav_at(ts), bus.increments(ts)


def bus_noise(noise, priors, sigmas, lever_arm_m, T):
    """The filter's MatchNoise for a master known only by its bus navigation.

    No master IMU noise (``arw``, ``vrw`` the slave's alone, ``master_arw`` 0); the
    interpolation errors (:class:`InterpolationSigmas`) added to the master's: attitude
    and position as they are, velocity also through the lever-arm term
    ``C_mn (omega x r)``, the rate rows by the rate error, the specific-force rows by the
    specific-force error and the window's ``(omega_end - omega_start) x r / T`` (two
    independent rate errors; T the filter period [s]). The errors are smooth and
    correlated over a window, so they enter as per-window variances, not white densities.
    """
    r = float(np.linalg.norm(lever_arm_m))
    s = sigmas
    return noise._replace(
        sigma_pos_m=float(np.hypot(noise.sigma_pos_m, s.pos_m)),
        sigma_v_mps=float(np.sqrt(noise.sigma_v_mps**2 + s.v_mps**2 + (s.rate_rad_s * r)**2)),
        sigma_att_rad=float(np.hypot(noise.sigma_att_rad, s.att_rad)),
        sigma_rate_rad_s=float(np.hypot(noise.sigma_rate_rad_s, s.rate_rad_s)),
        sigma_f_mps2=float(np.sqrt(noise.sigma_f_mps2**2 + s.f_mps2**2
                                   + 2.0 * (s.rate_rad_s * r / T)**2)),
        arw=float(priors.arw), vrw=float(priors.vrw), master_arw=0.0)

