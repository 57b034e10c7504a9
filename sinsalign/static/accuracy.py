"""What a static alignment can claim: the bias limit's covariance, the coarse methods'
first-order accuracy, and where heading cannot be found at all.

Public names
------------
HEADING_SIGMA_MAX_RAD
    Above this heading sigma the small-angle error models no longer hold.
limit_covariance
    Covariance of the physical limit (constant biases of known sigma), shape (3, 3).
coarse_covariance
    First-order covariance of a TRIAD or inertial-frame coarse attitude, shape (3, 3).
heading_determinable
    Whether a covariance's heading sigma is inside the linear regime.
without_heading
    A covariance whose heading row says "no bound" (inf variance, no correlations).

Notes
-----
The static limit (:func:`sinsalign.static.kf.physical_limit`) is ``phi = L [eps_b,
nabla_b]``; with isotropic biases of sigma ``s_eps``, ``s_nabla`` its covariance is
``L diag(s_eps^2 I, s_nabla^2 I) L^T``, whatever the attitude. Its heading part
``s_eps / (Omega cos L)`` is 2.8 arcmin for a 0.01 deg/h gyro at 34 deg, but 46 deg for a
10 deg/h tactical gyro: a tactical IMU cannot find north from the Earth rate, and a
filter whose error model is linear in phi_U must not report a heading sigma then.
The coarse methods average the record, so white sensor noise adds to the biases as
``arw / sqrt(T)`` and ``vrw / sqrt(T)`` (the mean of white noise over T).
"""

from __future__ import annotations

import numpy as np

from sinsalign.static.kf import limit_matrix
from sinsalign.units import DEG

#: Heading sigma [rad] beyond which phi_U is no longer small: at 1 deg the dropped
#: second-order terms (phi_U^2 / 2) are 1.5e-4 of the modelled ones, at 3 sigma 1.4e-3.
HEADING_SIGMA_MAX_RAD = 1.0 * DEG


def limit_covariance(lat, C_bn, sigma_eps, sigma_nabla, g):
    """Covariance of the static limit for isotropic constant biases.

    Parameters
    ----------
    lat : float
        Latitude [rad].
    C_bn : ndarray, shape (3, 3)
        Attitude.
    sigma_eps, sigma_nabla : float
        Gyro [rad/s] and accelerometer [m/s^2] bias sigma per axis.
    g : float
        Gravity [m/s^2].

    Returns
    -------
    ndarray, shape (3, 3) [rad^2]
    """
    L = limit_matrix(lat, np.asarray(C_bn, dtype=float), g)
    w = np.repeat([sigma_eps**2, sigma_nabla**2], 3)
    return (L * w) @ L.T


def coarse_covariance(lat, C_bn, sigma_eps, sigma_nabla, arw, vrw, duration_s, g):
    """First-order covariance of a TRIAD / inertial-frame coarse attitude [rad^2], (3, 3).

    The limit of :func:`limit_covariance` with the biases' variances raised by the mean
    of the white noise over the record, ``arw^2 / T`` [rad^2/s^2] and ``vrw^2 / T``.
    """
    return limit_covariance(lat, C_bn, np.hypot(sigma_eps, arw / np.sqrt(duration_s)),
                            np.hypot(sigma_nabla, vrw / np.sqrt(duration_s)), g)


def heading_determinable(cov):
    """True if the heading sigma of ``cov`` (3, 3) [rad^2] is within HEADING_SIGMA_MAX_RAD."""
    return bool(np.sqrt(cov[2, 2]) <= HEADING_SIGMA_MAX_RAD)


def without_heading(cov):
    """``cov`` (3, 3) with heading variance inf and its correlations dropped: no bound."""
    out = np.array(cov, dtype=float)
    out[2, :] = out[:, 2] = 0.0
    out[2, 2] = np.inf
    return out
