"""Static-base alignment at the physical limit (course notes 7.2): Kalman vs parameter identification.

Navigation grade at L = 34 deg, 300 s, constant biases of either sign plus the grade's
white noise (ARW, VRW). The limit is phi_E = -nabla_N/g, phi_N = nabla_E/g,
phi_U = tan L nabla_E/g - eps_E/(Omega cos L). One record's heading also carries the ARW
noise of a 300 s alignment, 57-72 arcsec (1 sigma): more than 10 % of a 217 arcsec limit,
so the 10 % criterion is applied to the mean over 40 seeds (sigma of the mean: 11 arcsec),
and each seed is checked against the filter's own 3 sigma.
"""

import numpy as np
import pytest

from sinsalign.static import coarse, pi as pi_align
from sinsalign import sensors
from sinsalign.io import ImuRecord
from sinsalign.static.kf import fine_align, physical_limit
from sinsalign.static.priors import AlignmentPriors
from sinsalign.profiles import static_base
from sinsalign.units import ARCMIN, ARCSEC, DPH, UG
from sinsalign.rotations import misalignment
from sinsalign.strapdown import increments_from_trajectory

LAT, LON, H = np.radians(34.0), np.radians(108.0), 400.0
SEEDS = 40
# Bias instability off: the limit is a function of constant biases.
GRADE = sensors.GRADES["navigation"].scaled(gyro_bias_instability_dph=0.0,
                                            accel_bias_instability_ug=0.0)


@pytest.fixture(scope="module")
def record():
    nav = static_base(LAT, LON, H, np.radians([2.0, -3.0, 60.0]), 300.0)
    return nav.C_bn[-1], increments_from_trajectory(nav)


def _monte_carlo(record, sign):
    C, (t, dth, dv) = record
    eps = sign * np.array([0.01, -0.01, 0.01]) * DPH
    nabla = sign * np.array([50.0, -50.0, 30.0]) * UG
    priors = AlignmentPriors.from_grade(GRADE)
    kf, pi, sigma = [], [], []
    for seed in range(SEEDS):
        d, v = sensors.corrupt(t, dth, dv, sensors.ImuErrors.biases_only(eps, nabla), GRADE,
                               np.random.default_rng(seed))
        imu = ImuRecord(t, d, v)
        start = coarse.inertial_frame(imu, LAT, LON, H)
        res = fine_align(imu, LAT, LON, H, start.C_bn0, priors)
        kf.append(misalignment(C, res.C_bn))
        sigma.append(res.sigma_phi_arcmin * ARCMIN)
        pi.append(misalignment(C, pi_align.align(imu, LAT, LON, H, start.C_bn0).C_bn))
    return physical_limit(LAT, C, eps, nabla), np.array(kf), np.array(pi), np.array(sigma)


@pytest.mark.slow
@pytest.mark.parametrize("sign", [1, -1])
def test_kalman_settles_at_the_physical_limit_and_pi_heading_is_within_1_5x(record, sign):
    limit, kf, pi, sigma = _monte_carlo(record, sign)
    # Mean over seeds within 10 % of the limit, or 3 arcsec, whichever is larger (measured:
    # tilt 0.1", heading -10" and -7" against 217").
    tol = np.maximum(0.1 * np.abs(limit), 3 * ARCSEC)
    np.testing.assert_array_less(np.abs(kf.mean(axis=0) - limit), tol)
    # Every axis: at least 95 % of the final errors inside the filter's own 3 sigma.
    inside = np.mean(np.abs(kf) <= 3 * sigma, axis=0)
    assert np.all(inside >= 0.95), inside
    # Parameter identification's heading error within 1.5x the Kalman filter's (rms over
    # seeds; measured 0.99x and 1.03x).
    rms = lambda e: np.sqrt(np.mean(e[:, 2] ** 2))  # noqa: E731
    assert rms(pi) <= 1.5 * rms(kf)
