"""Attitude conventions (conventions: docs/conventions.md), built on scipy's Rotation.

The one home of the Euler convention and of the misalignment ``phi``.

Public names
------------
euler_to_dcm, dcm_to_euler
    ``C_bn`` from pitch, roll, yaw and back.
misalignment, apply_misalignment
    ``phi`` of an estimated attitude, and the attitude a given ``phi`` makes.
rotvec_to_dcm, dcm_to_rotvec, skew, orthonormalize
    Rotation-vector exponential and logarithm, ``[v x]``, the nearest rotation.
wrap_pi
    Angles (and angle differences: longitudes across +-180 deg, Euler angles) into [-pi, pi).

Notes
-----
b-frame: Right-Forward-Up; n-frame: East-North-Up; ``C_bn`` maps b to n.
``C_bn = Rz(yaw) @ Rx(pitch) @ Ry(roll)`` (intrinsic z-x-y), so with ``T = C_bn``::

    pitch = asin(T32),   roll = atan2(-T31, T33),   yaw = atan2(-T12, T22)

Pitch is positive nose up, roll positive right wing down, yaw positive
counter-clockwise from North (towards West). The misalignment ``phi`` [E, N, U]
is the rotation vector of ``C_bn @ C_bn_est.T``, i.e.
``C_bn_est = exp(-[phi x]) @ C_bn`` (to first order ``(I - [phi x]) C_bn``): an
estimated yaw larger than the truth by ``d`` gives ``phi_U = -d``.
All angles in radians; functions broadcast over leading axes.
scipy's Rotation is imported by the functions that use it: it loads all of
scipy.spatial (0.2 s), which the JSBSim flight (:func:`dcm_to_euler`) does not need.
"""

from __future__ import annotations

import numpy as np


def wrap_pi(angle):
    """Angles [rad] wrapped into [-pi, pi), any shape."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi


def skew(v):
    """Cross-product matrix [v x], shape (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    z = np.zeros_like(v[..., 0])
    return np.stack(
        [
            np.stack([z, -v[..., 2], v[..., 1]], axis=-1),
            np.stack([v[..., 2], z, -v[..., 0]], axis=-1),
            np.stack([-v[..., 1], v[..., 0], z], axis=-1),
        ],
        axis=-2,
    )


def euler_to_dcm(pitch, roll, yaw):
    """C_bn from pitch (about x), roll (about y), yaw (about z) [rad], shape (..., 3, 3)."""
    from scipy.spatial.transform import Rotation

    angles = np.stack(np.broadcast_arrays(yaw, pitch, roll), axis=-1)
    shape = angles.shape[:-1]
    C = Rotation.from_euler("ZXY", angles.reshape(-1, 3)).as_matrix()
    return C.reshape(shape + (3, 3))


def dcm_to_euler(C_bn):
    """Pitch, roll, yaw [rad] of C_bn.

    pitch = asin(T32) in [-pi/2, pi/2], roll = atan2(-T31, T33) and
    yaw = atan2(-T12, T22) in (-pi, pi].
    """
    C = np.asarray(C_bn, dtype=float)
    pitch = np.arcsin(np.clip(C[..., 2, 1], -1.0, 1.0))
    roll = np.arctan2(-C[..., 2, 0], C[..., 2, 2])
    yaw = np.arctan2(-C[..., 0, 1], C[..., 1, 1])
    return pitch, roll, yaw


def rotvec_to_dcm(rotvec):
    """exp([rotvec x]), shape (..., 3, 3)."""
    from scipy.spatial.transform import Rotation

    rotvec = np.asarray(rotvec, dtype=float)
    shape = rotvec.shape[:-1]
    return Rotation.from_rotvec(rotvec.reshape(-1, 3)).as_matrix().reshape(shape + (3, 3))


def dcm_to_rotvec(C):
    """log of a DCM as a rotation vector, shape (..., 3)."""
    from scipy.spatial.transform import Rotation

    C = np.asarray(C, dtype=float)
    shape = C.shape[:-2]
    return Rotation.from_matrix(C.reshape(-1, 3, 3)).as_rotvec().reshape(shape + (3,))


def misalignment(C_bn_true, C_bn_est):
    """phi [E, N, U] of an estimated attitude: log(C_bn_true @ C_bn_est.T) [rad]."""
    C_true = np.asarray(C_bn_true, dtype=float)
    C_est = np.asarray(C_bn_est, dtype=float)
    return dcm_to_rotvec(C_true @ np.swapaxes(C_est, -1, -2))


def apply_misalignment(C_bn, phi):
    """The attitude an INS with misalignment phi computes: exp(-[phi x]) @ C_bn."""
    return rotvec_to_dcm(-np.asarray(phi, dtype=float)) @ C_bn


def orthonormalize(C):
    """Nearest rotation matrix in the Frobenius sense (polar decomposition via SVD)."""
    U, _, Vt = np.linalg.svd(np.asarray(C, dtype=float))
    R = U @ Vt
    # A reflection would mean the input was not close to a rotation; flip the weakest axis.
    d = np.sign(np.linalg.det(R))
    U[..., :, -1] *= d[..., None]
    return U @ Vt
