"""The slave's reference from the master INS: navigation at the IMU samples, the master's
sample rates and the lever-arm-compensated position, velocity and attitude
(:class:`MasterSource`: from a master IMU or from the bus navigation alone).

With the lever arm r (master-body axes):

* position  ``p_s = p_m + C_mn r`` (converted to latitude / longitude offsets);
* velocity  ``v_s = v_m + C_mn (omega_em^m x r)`` with
  ``omega_em^m = omega_im^m - C_nm omega_ie^n`` (the time derivative of the
  Earth-fixed offset ``C_me r``; the transport rate is part of omega_em);
* attitude  ``C_mn`` (the matching models apply ``C_sm_hat``).
"""

from __future__ import annotations

import numpy as np

from sinsalign import earth
from sinsalign.errors import InputError
from sinsalign.rotations import rotvec_to_dcm
from sinsalign.rotations import wrap_pi
from sinsalign.transfer.bus import BusMaster


def nav_at(nav, ts):
    """Master navigation at times ts: the nav itself on the same stamps, else its splines
    (:class:`sinsalign.transfer.bus.BusMaster`: attitude on SO(3), longitude unwrapped)."""
    t = np.asarray(nav.t, dtype=float)
    if len(t) == len(ts) and np.allclose(t, ts, rtol=0.0, atol=1e-9):
        return nav
    bus = BusMaster(nav)
    bus.check_covers(ts)
    return bus.nav_at(ts)


def sample_rates(dtheta, dt):
    """Angular rate at the samples 0..n from the interval-mean rates.

    Inside, the fourth-order interface value of cell averages
    ``(-r[k-2] + 7 r[k-1] + 7 r[k] - r[k+1]) / 12`` (exact for cubics on a
    uniform grid; the plain mean of the two neighbours is off by
    ``(omega dt)^2 / 6``, a 3e-3 m/s^2 lever-arm error in 0.5 Hz wing rock),
    and the one-sided stencils of the same order at and next to the ends
    (a low-order end value spoils the last sampled specific-force measurement).
    """
    r = dtheta / dt[:, None]
    if len(r) < 4:
        raise InputError("IMU records need at least 4 samples")
    w = np.empty((len(r) + 1, 3))
    w[2:-2] = (-r[:-3] + 7.0 * r[1:-2] + 7.0 * r[2:-1] - r[3:]) / 12.0
    w[:2] = _END_STENCIL @ r[:4]
    w[-2:] = (_END_STENCIL @ r[::-1][:4])[::-1]
    return w


#: One-sided fourth-order values at the first two cell interfaces from four cell averages.
_END_STENCIL = np.array([[25.0, -23.0, 13.0, -3.0], [3.0, 13.0, -5.0, 1.0]]) / 12.0


def slave_reference(nav_m, omega_m, r):
    """The slave's position, velocity and master attitude in the slave's n-frame, at the samples.

    Returns lat, lon, h, v_n (n+1, 3) and C_mn (n+1, 3, 3). The slave's local
    ENU frame is turned against the master's by ``theta_n = omega_en(d_n)``
    (the transport-rate formula with the offset ``d_n = C_mn r`` for the
    velocity), so vectors are re-expressed by ``exp(-[theta_n x])``: 1e-4 m/s
    at 200 m/s with a 5 m lever arm.
    """
    d_n = nav_m.C_bn @ r
    R_M, R_N = earth.radii(nav_m.lat)
    lat = nav_m.lat + d_n[:, 1] / (R_M + nav_m.h)
    lon = wrap_pi(nav_m.lon + d_n[:, 0] / ((R_N + nav_m.h) * np.cos(nav_m.lat)))
    h = nav_m.h + d_n[:, 2]
    C_nm = np.swapaxes(nav_m.C_bn, -1, -2)
    omega_em = omega_m - np.einsum("kij,kj->ki", C_nm, earth.omega_ie_n(nav_m.lat))
    v = nav_m.v_n + np.einsum("kij,kj->ki", nav_m.C_bn, np.cross(omega_em, r))
    C_ns_nm = rotvec_to_dcm(-earth.omega_en_n(nav_m.lat, nav_m.h, d_n))
    return lat, lon, h, np.einsum("kij,kj->ki", C_ns_nm, v), C_ns_nm @ nav_m.C_bn


class MasterSource:
    """The master's data on the slave's samples ts (n+1,), from its IMU or from the bus.

    With ``master_imu`` (on the slave's stamps) the navigation is interpolated onto ts
    and the rates come from the IMU (:func:`sinsalign.transfer.reference.sample_rates`);
    without it everything comes from the bus navigation evaluated at ``ts + latency``
    (:class:`BusMaster`), and :meth:`at` can shift it further by the filter's latency
    estimate.
    """

    def __init__(self, master_imu, master_nav, ts, lever_arm_m, gravity="j2", latency_s=0.0):
        self.ts, self.r, self.latency_s = ts, lever_arm_m, latency_s
        if master_imu is None:
            self.bus = BusMaster(master_nav, gravity)
            self.bus.check_covers(ts + latency_s)
            nav_m, inc = self.bus.nav_at(ts + latency_s), self.bus.increments(ts + latency_s)
            omega, self.dtheta, self.dv = inc
        else:
            self.bus = None
            nav_m = nav_at(master_nav, ts)
            omega = sample_rates(master_imu.dtheta, np.diff(ts))
            self.dtheta, self.dv = master_imu.dtheta, master_imu.dv
        self.omega = omega
        self.ref = slave_reference(nav_m, omega, lever_arm_m)

    def at(self, a, b, shift_s=0.0):
        """Reference (lat, lon, h, v_n, C_mn), rates (samples a..b), increments (a..b-1).

        ``shift_s`` [s] moves the bus data by a further latency (the filter's estimate);
        the coning / sculling inversion sees one interval before ``a`` as it did over the
        whole record.
        """
        if shift_s == 0.0 or self.bus is None:
            s = slice(a, b + 1)
            return (tuple(q[s] for q in self.ref), self.omega[s], self.dtheta[a:b],
                    self.dv[a:b])
        lead = min(a, 1)
        t = self.ts[a - lead:b + 1] + self.latency_s + shift_s
        omega, dtheta, dv = self.bus.increments(t)
        ref = slave_reference(self.bus.nav_at(t[lead:]), omega[lead:], self.r)
        return ref, omega[lead:], dtheta[lead:], dv[lead:]
