"""The parameter identification's sigma is honest: seeded Monte-Carlo on static records.

Its old sigma was the RLS covariance ``Lambda (H^T H)^-1``: white residuals, no east gyro
bias. On a recorded laser-gyro file it said 0.06 arcmin of heading after 300 s where the
Kalman filter said 3 arcmin and the methods disagreed by about 1 arcmin. The sigma now
carries the static limit of the grade's biases and the sandwich covariance of the fit
under the noise measured in the record (:mod:`sinsalign.static.pi`).
"""

import numpy as np
import pytest
from scipy.stats import chi2

from sinsalign import sensors
from sinsalign.io import ImuRecord
from sinsalign.profiles import static_base
from sinsalign.rotations import misalignment
from sinsalign.static import coarse, pi as pi_align
from sinsalign.static.accuracy import HEADING_SIGMA_MAX_RAD
from sinsalign.strapdown import increments_from_trajectory
from sinsalign.units import ARCMIN

LAT, LON, H = np.radians(34.0), np.radians(108.0), 400.0
SEEDS = 20
#: 95 % band of a per-axis NEES averaged over SEEDS honest draws: chi2(SEEDS) / SEEDS.
NEES_BAND = chi2.ppf([0.025, 0.975], SEEDS) / SEEDS


@pytest.fixture(scope="module")
def static_300s():
    nav = static_base(LAT, LON, H, np.radians([2.0, -3.0, 60.0]), 300.0)
    return nav, increments_from_trajectory(nav)


def _monte_carlo(static_300s, grade):
    """Per seed: PI's error against the truth [rad] and its result (instrument drawn from
    the grade, every random process on, i0 coarse start)."""
    nav, (t, dth, dv) = static_300s
    out = []
    for seed in range(SEEDS):
        rng = np.random.default_rng(seed)
        d, v = sensors.corrupt(t, dth, dv, grade.draw(rng), grade, rng)
        imu = ImuRecord(t, d, v)
        start = coarse.inertial_frame(imu, LAT, LON, H)
        res = pi_align.align(imu, LAT, LON, H, start.C_bn0, grade=grade)
        out.append((misalignment(nav.C_bn[-1], res.C_bn), res))
    return out


def test_navigation_grade_errors_sit_inside_their_sigma(static_300s):
    # Measured: NEES per axis 1.14, 1.40, 1.54 over these 20 seeds (1.03, 1.02, 1.08 over
    # 60); the heading sigma is 3.2 arcmin (2.8 of it the east gyro bias limit, 1.6 the
    # noise), not 0.06.
    runs = _monte_carlo(static_300s, sensors.GRADES["navigation"])
    z = np.array([err / np.sqrt(np.diag(res.cov_phi)) for err, res in runs])
    nees = np.mean(z**2, axis=0)
    assert np.all((NEES_BAND[0] <= nees) & (nees <= NEES_BAND[1])), nees
    sigma_u = np.array([np.sqrt(res.cov_phi[2, 2]) for _, res in runs]) / ARCMIN
    assert np.all((2.8 < sigma_u) & (sigma_u < 4.0))
    assert all(res.heading_determinable for _, res in runs)


def test_tactical_grade_has_honest_tilts_and_no_heading(static_300s):
    # A 10 deg/h gyro puts the heading limit at 46 deg: no bound, not a number. The tilts
    # (re-linearised identification) stay inside their sigma. Measured NEES 1.43, 1.04.
    runs = _monte_carlo(static_300s, sensors.GRADES["tactical"])
    assert not any(res.heading_determinable for _, res in runs)
    assert all(np.isinf(res.cov_phi[2, 2]) for _, res in runs)
    z = np.array([err[:2] / np.sqrt(np.diag(res.cov_phi)[:2]) for err, res in runs])
    nees = np.mean(z**2, axis=0)
    assert np.all((NEES_BAND[0] <= nees) & (nees <= NEES_BAND[1])), nees
    # ... while the heading errors are indeed far beyond the small-angle regime.
    assert np.max(np.abs([err[2] for err, _ in runs])) > 3 * HEADING_SIGMA_MAX_RAD
