"""IMU synthesis: error-free increments of a truth trajectory, then one instrument's errors.

The error-free increments are :func:`sinsalign.strapdown.increments_from_trajectory` of the
truth (the exact inverse of the project's strapdown, J2 gravity like JSBSim), so they
integrate back to the truth at rounding level; :func:`sinsalign.sensors.corrupt` then adds
the constant errors drawn from the grade and its random processes.

Random streams: :func:`sensor_rngs` spawns one independent generator per consumer from the
scenario's ``sensors.seed`` (``numpy.random.SeedSequence(seed).spawn``) in the fixed order of
:data:`STREAMS`, so each IMU's errors are reproducible bit for bit and do not change when an
other consumer draws more or fewer numbers.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from sinsalign.sensors import ImuErrors, corrupt, get_grade
from sinsalign.strapdown import increments_from_trajectory

__all__ = ["IMU_COLUMNS", "STREAMS", "sensor_rngs", "SyntheticImu", "synthesize_imu",
           "imu_to_frame", "imu_from_frame"]

#: IMU table columns (docs/conventions.md).
IMU_COLUMNS = ("t_s", "dtheta_x_rad", "dtheta_y_rad", "dtheta_z_rad",
               "dv_x_mps", "dv_y_mps", "dv_z_mps")

#: Consumers of random numbers, in spawn order (never reorder: it would change every run; a
#: new consumer is appended, which leaves the earlier streams' numbers as they were).
STREAMS = ("master_imu", "slave_imu", "flexure", "vibration", "master_ins", "engine_vibration")


def sensor_rngs(seed):
    """One ``numpy.random.Generator`` per name of :data:`STREAMS`, from ``seed`` (int >= 0)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"sensors.seed: must be an integer >= 0, got {seed!r}")
    children = np.random.SeedSequence(int(seed)).spawn(len(STREAMS))
    return {name: np.random.default_rng(child) for name, child in zip(STREAMS, children)}


@dataclass
class SyntheticImu:
    """One IMU's record.

    Attributes
    ----------
    t : ndarray, shape (n,)
        End time of each increment interval [s].
    dtheta, dv : ndarray, shape (n, 3)
        Measured angle [rad] and velocity [m/s] increments, b-frame (RFU).
    errors : ImuErrors or None
        The instrument's constant errors (None for an ideal IMU).
    grade : str
        Grade name.
    """

    t: np.ndarray
    dtheta: np.ndarray
    dv: np.ndarray
    errors: ImuErrors | None
    grade: str

    def errors_dict(self):
        """The constant errors as JSON-ready lists (SI), or None."""
        if self.errors is None:
            return None
        return {k: np.asarray(v).tolist() for k, v in asdict(self.errors).items()}


def synthesize_imu(truth, grade, rng, imu_errors=True, gravity="j2"):
    """Increments an IMU riding on ``truth`` measures.

    Parameters
    ----------
    truth : NavSolution
        The IMU's truth trajectory (n + 1 samples).
    grade : str
        IMU grade name (``navigation``, ``tactical``, ``mems``).
    rng : numpy.random.Generator
        This IMU's stream: draws the constant errors, then the random processes.
    imu_errors : bool
        False gives the error-free increments (rng unused).
    gravity : {"j2", "somigliana"}
        Gravity model of the truth.

    Returns
    -------
    SyntheticImu
        n increments.
    """
    g = get_grade(grade)
    t, dtheta, dv = increments_from_trajectory(truth, gravity=gravity)
    if not imu_errors:
        return SyntheticImu(t, dtheta, dv, None, grade)
    errors = g.draw(rng)
    dtheta, dv = corrupt(t, dtheta, dv, errors, g, rng, noise=True, t0=truth.t[0])
    return SyntheticImu(t, dtheta, dv, errors, grade)


def imu_to_frame(imu):
    """The IMU table (docs/conventions.md) of a :class:`SyntheticImu` (or any object with
    t, dtheta, dv)."""
    data = np.column_stack([imu.t, imu.dtheta, imu.dv])
    return pd.DataFrame(data, columns=list(IMU_COLUMNS))


def imu_from_frame(df):
    """(t, dtheta, dv) of an IMU table (docs/conventions.md); ValueError naming a missing column."""
    missing = [c for c in IMU_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"IMU table: missing column(s) {', '.join(missing)}")
    a = df[list(IMU_COLUMNS)].to_numpy(dtype=float)
    return a[:, 0].copy(), a[:, 1:4].copy(), a[:, 4:7].copy()
