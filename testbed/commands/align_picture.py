"""The picture of an align run (``align.png``): the attitude per axis with its ±3σ.

Each panel shows, per misalignment axis [E, N, U] (heading is −φ_U), the estimate's
history against its final value inside the method's ±3σ band or, with a truth (a
trajectory of the same record), its error against the truth inside a band centred on
zero: an error leaving its band shows at a glance. The Kalman filter's picture adds its
NIS per step against the expected 3. Coarse and PI histories are the method run on
growing prefixes of the record (:mod:`testbed.commands.align_methods`).
"""

from __future__ import annotations

import numpy as np

from sinsalign.errors import InputError
from sinsalign.rotations import euler_to_dcm, misalignment
from sinsalign.units import ARCMIN
from testbed.commands.picture_bands import band_panel, finish, nis_panel, thinned

__all__ = ["plot_align", "truth_errors"]


def _attitudes(h):
    return euler_to_dcm(*np.radians(h[["pitch_deg", "roll_deg", "yaw_deg"]].to_numpy().T))


def truth_errors(history, truth):
    """Misalignment [E, N, U] [arcmin], (m, 3), of a history's attitudes against a truth.

    Parameters
    ----------
    history : pandas.DataFrame
        ``t_s``, ``pitch_deg``, ``roll_deg``, ``yaw_deg``.
    truth : NavSolution
        The true trajectory; sampled at the nearest time.

    Raises
    ------
    InputError
        The truth does not cover the history's times (to half a truth interval).
    """
    t = history["t_s"].to_numpy()
    half = 0.5 * float(np.median(np.diff(truth.t))) if len(truth) > 1 else 0.0
    if t[0] < truth.t[0] - half or t[-1] > truth.t[-1] + half:
        raise InputError(f"the truth covers {truth.t[0]:g} to {truth.t[-1]:g} s, the record "
                         f"{t[0]:g} to {t[-1]:g} s")
    k = np.clip(np.searchsorted(truth.t, t), 1, len(truth) - 1)
    k -= (t - truth.t[k - 1]) < (truth.t[k] - t)
    return misalignment(truth.C_bn[k], _attitudes(history)) / ARCMIN


def plot_align(estimate, png_path, title, truth=None):
    """Draw an align run's picture.

    Parameters
    ----------
    estimate : testbed.commands.align_methods.Estimate
        The method's result with its history.
    png_path : str or Path
    title : str
    truth : NavSolution, optional
        The record's true trajectory.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    h = thinned(estimate.history)
    t = h["t_s"].to_numpy()
    if truth is not None:
        centre = truth_errors(h, truth)
    else:
        centre = misalignment(estimate.C_bn, _attitudes(h)) / ARCMIN
    kf = "nis" in h
    fig = Figure(figsize=(11, 10 if kf else 8))
    FigureCanvasAgg(fig)
    ax = fig.subplots(4 if kf else 3, 1, sharex=True)
    what = "error" if truth is not None else "− final"
    for i, (a, axis) in enumerate(zip(ax, "ENU")):
        band_panel(a, t, centre[:, i], h[f"sigma_{axis}_arcmin"].to_numpy(), truth is not None,
                   f"φ_{axis} {what} [′]")
    if kf:
        nis_panel(ax[3], t, h["nis"].to_numpy(), 3.0)
    finish(fig, ax, title, png_path)
