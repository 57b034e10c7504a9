"""The ``static`` run kind: self-alignment on a static, swaying or two-position base.

Static-base self-alignment (course notes 7.2) on simulated data: a (swaying, or
two-position) base, a drawn instrument of an IMU grade, then coarse (inertial-frame),
parameter identification or the Kalman filter; errors against the truth and the physical
limit (conventions: docs/conventions.md).
"""

from __future__ import annotations

from dataclasses import asdict
from typing import Literal

import numpy as np
import pandas as pd
from pydantic import Field, model_validator

from sinsalign.convergence import time_within
from sinsalign.units import ARCMIN, MRAD
from aircraft_scenarios.base import GradeName
from testbed.campaigns.kinds.base import KindParams, RunOutput
from testbed.campaigns.storage import PHI_AXES

#: Sway of a parked vehicle in wind: pitch, roll, yaw amplitude [deg] and period [s].
SWAY_AMPLITUDE_DEG = (0.1, 0.1, 0.02)
SWAY_PERIOD_S = (7.0, 5.0, 11.0)
#: Length of the 180 deg heading turn of a two-position alignment, centred mid-record [s].
TURN_S = 20.0
#: Fixed accuracies of the time-to-accuracy metrics (:func:`accuracy_times`) [arcmin].
ACCURACIES_ARCMIN = {"1arcmin": 1.0, "1mrad": MRAD / ARCMIN}
#: The floor accuracy of :func:`accuracy_times`: this multiple of the run's physical limit.
LIMIT_MULTIPLE = 2.0


class StaticParams(KindParams):
    """Parameters of a ``static`` run (angles in degrees, times in seconds)."""

    method: Literal["coarse", "pi", "kf"]
    grade: GradeName = "navigation"
    duration_s: float = Field(300.0, gt=0.0, le=86400.0)
    rate_hz: float = Field(100.0, gt=0.0, le=2000.0)
    lat_deg: float = Field(34.0, gt=-89.0, lt=89.0)
    lon_deg: float = Field(108.0, ge=-180.0, le=360.0)
    h_m: float = Field(400.0, ge=-500.0, le=20000.0)
    attitude_deg: tuple[float, float, float] = (1.0, -2.0, 30.0)
    sway: bool = False
    two_position: bool = False
    passes: int = Field(1, ge=1, le=9)
    filter_period_s: float | None = Field(None, gt=0.0, le=10.0)

    @model_validator(mode="after")
    def _consistent(self):
        if self.method != "kf":
            for name, default in (("passes", 1), ("filter_period_s", None),
                                  ("two_position", False)):
                if getattr(self, name) != default:
                    raise ValueError(f"{name} applies to method 'kf' only "
                                     f"(got method {self.method!r})")
        if self.passes % 2 == 0:
            raise ValueError(f"passes must be odd (forward, backward, forward, ...), "
                             f"got {self.passes}")
        if self.two_position and self.duration_s < 3.0 * TURN_S:
            raise ValueError(f"two_position needs duration_s >= {3 * TURN_S:g} s")
        if self.filter_period_s is not None and self.filter_period_s * self.rate_hz < 0.999:
            raise ValueError("filter_period_s is shorter than the IMU interval 1/rate_hz")
        if self.duration_s * self.rate_hz < 100:
            raise ValueError("duration_s * rate_hz must give at least 100 IMU samples")
        return self


def _static_truth(p):
    from sinsalign.profiles import swaying_base

    lat, lon = np.radians(p.lat_deg), np.radians(p.lon_deg)
    turn = None
    if p.two_position:
        t1 = 0.5 * (p.duration_s - TURN_S)
        turn = (t1, t1 + TURN_S, np.pi)
    amp = np.radians(SWAY_AMPLITUDE_DEG) if p.sway else np.zeros(3)
    return swaying_base(lat, lon, p.h_m, np.radians(p.attitude_deg), p.duration_s, p.rate_hz,
                        sway_amplitude=amp, sway_period_s=SWAY_PERIOD_S, heading_change=turn)


def _limit(p, errors, C_bn):
    """Physical limit [rad] of a single-position alignment at attitude C_bn, and the
    effective biases (scale factor and misalignment acting on Earth rate and gravity)."""
    from sinsalign import earth
    from sinsalign.static.kf import physical_limit

    lat = np.radians(p.lat_deg)
    g = float(earth.gravity_somigliana(lat, 0.0))
    omega_b = C_bn.T @ earth.omega_ie_n(lat)
    f_b = C_bn.T @ np.array([0.0, 0.0, g])
    eps_b, nabla_b = errors.effective_bias(omega_b, f_b)
    return physical_limit(lat, C_bn, eps_b, nabla_b, g=g), C_bn @ eps_b, C_bn @ nabla_b


def _kf_history(p, truth, res):
    """Attitude error and filter sigma at every filter step [arcmin], as a table."""
    from sinsalign.static.kf import PHI
    from sinsalign.rotations import misalignment

    k = np.rint((res.t - truth.t[0]) * p.rate_hz).astype(int)
    phi = misalignment(truth.C_bn[k], res.C_bn_history) / ARCMIN
    sigma = res.sigma[:, PHI] / ARCMIN
    table = pd.DataFrame({"t_s": res.t - truth.t[0], "pass": res.pass_index})
    for i, a in enumerate(PHI_AXES):
        table[f"phi_{a}_arcmin"] = phi[:, i]
        table[f"sigma_{a}_arcmin"] = sigma[:, i]
    return table


def run_static(p, rng):
    """One static-base alignment: simulate, align with ``p.method``, compare with truth."""
    from sinsalign.io import ImuRecord
    from sinsalign.static import coarse, pi as pi_align
    from sinsalign.static.kf import fine_align, limit_deviation_sigma
    from sinsalign.static.priors import AlignmentPriors
    from sinsalign.units import DPH
    from sinsalign.rotations import euler_to_dcm, misalignment
    from sinsalign.sensors import corrupt, get_grade
    from sinsalign.units import UG
    from sinsalign.strapdown import increments_from_trajectory

    truth = _static_truth(p)
    t, dtheta, dv = increments_from_trajectory(truth)
    grade = get_grade(p.grade)
    errors = grade.draw(rng)
    dtheta, dv = corrupt(t, dtheta, dv, errors, grade, rng)
    site = (np.radians(p.lat_deg), np.radians(p.lon_deg), p.h_m)
    # i0 tolerates sway and the turn; every method starts from it.
    imu = ImuRecord(t, dtheta, dv)
    start = coarse.inertial_frame(imu, *site)
    tables, sigma, dev_sigma = {}, np.full(3, np.nan), np.full(3, np.nan)
    if p.method == "coarse":
        C_end = start.C_bn
    elif p.method == "pi":
        res = pi_align.align(imu, *site, start.C_bn0)
        C_end, sigma = res.C_bn, np.sqrt(np.diag(res.cov_phi)) / ARCMIN
    else:
        res = fine_align(imu, *site, start.C_bn0, AlignmentPriors.from_grade(grade),
                         filter_period_s=p.filter_period_s or 0.1, passes=p.passes)
        C_end, sigma = res.C_bn, res.sigma_phi_arcmin
        if not p.two_position:
            dev_sigma = limit_deviation_sigma(res.P, site[0], C_end) / ARCMIN
        tables["history"] = _kf_history(p, truth, res)
    phi = misalignment(truth.C_bn[-1], C_end) / ARCMIN
    limit, eps_n, nabla_n = _limit(p, errors, euler_to_dcm(*np.radians(p.attitude_deg)))
    # A two-position record makes the biases observable: there is no static floor.
    limit = limit / ARCMIN if not p.two_position else np.full(3, np.nan)
    metrics = {}
    for i, a in enumerate(PHI_AXES):
        metrics[f"phi_{a}_arcmin"] = float(phi[i])
        metrics[f"sigma_{a}_arcmin"] = float(sigma[i])
        metrics[f"limit_{a}_arcmin"] = float(limit[i])
        metrics[f"dev_{a}_arcmin"] = float(phi[i] - limit[i])
        metrics[f"dev_sigma_{a}_arcmin"] = float(dev_sigma[i])
        metrics[f"eps_{a}_dph"] = float(eps_n[i] / DPH)
        metrics[f"nabla_{a}_ug"] = float(nabla_n[i] / UG)
    if "history" in tables:
        metrics.update(accuracy_times(tables["history"], limit))
    dev = phi - limit
    metrics["nees_dev"] = float(np.sum((dev / dev_sigma) ** 2))
    info = {"grade": asdict(grade),
            "sway": {"amplitude_deg": SWAY_AMPLITUDE_DEG, "period_s": SWAY_PERIOD_S},
            "turn_s": TURN_S if p.two_position else None}
    return RunOutput(metrics, info, tables)


def accuracy_times(history, limit_arcmin):
    """Times to reach and stay within fixed accuracies, per axis, in the first forward pass.

    A fixed accuracy cannot flatter: a run that settles early at a poor level is not
    within it at all. ``t_1arcmin_{a}_s`` and ``t_1mrad_{a}_s``: from when ``|phi_a|`` stays
    within 1 arcmin, 1 mrad; ``t_2limit_{a}_s``: within :data:`LIMIT_MULTIPLE` times the
    run's own physical limit ``|limit_a|`` (single position; NaN for two-position, which
    has no static floor). NaN also means "not within the record".

    Parameters
    ----------
    history : DataFrame
        :func:`_kf_history` of the run: ``t_s`` [s], ``pass``, ``phi_{E,N,U}_arcmin``.
    limit_arcmin : array_like, shape (3,)
        The run's physical limit [arcmin]; NaN for two-position.

    Returns
    -------
    dict of str -> float
        The times [s] since the record's start.
    """
    first = history[history["pass"] == 0]
    t = first["t_s"].to_numpy()
    err = np.abs(first[[f"phi_{a}_arcmin" for a in PHI_AXES]].to_numpy())
    limit = np.asarray(limit_arcmin, dtype=float)
    bounds = {name: np.full(3, value) for name, value in ACCURACIES_ARCMIN.items()}
    bounds["2limit"] = LIMIT_MULTIPLE * np.abs(limit)
    out = {}
    for name, bound in bounds.items():
        times = time_within(t, err <= bound)
        times[~np.isfinite(bound)] = np.nan
        out.update({f"t_{name}_{a}_s": float(v) for a, v in zip(PHI_AXES, times)})
    return out
