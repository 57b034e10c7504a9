"""The picture of a fly run (``flight.png``): track, height, attitude, load factor,
flexure, master INS errors.

:func:`picture_series` decimates a run's tables to the few points a curve needs (cheap, in
the caller's process); :func:`plot_flight` draws them (matplotlib: its import and the
drawing are most of the cost, so ``fly`` runs it in a child process while it writes the
tables, :mod:`testbed.commands.fly`).
"""

from __future__ import annotations

import numpy as np

from sinsalign import earth
from sinsalign.rotations import wrap_pi
from sinsalign.strapdown import NavSolution
from sinsalign.units import ARCMIN, ARCSEC
from testbed.synth.master_ins import nav_errors

__all__ = ["PICTURE_POINTS", "picture_series", "plot_flight"]

#: Points per curve of the picture (the records are decimated to about this many).
PICTURE_POINTS = 1000


def picture_series(tables, name):
    """The curves of a fly run's picture, decimated to about :data:`PICTURE_POINTS` points.

    Parameters
    ----------
    tables : dict of str -> DataFrame
        The run's tables (:func:`testbed.commands.fly.run_tables`): ``truth_master``,
        ``truth_slave``, ``nav_master``.
    name : str
        The scenario's name (the picture's title).

    Returns
    -------
    dict
        ``name`` and arrays of shape (m,) or (m, 3): ``t`` [s], ``east``, ``north`` [km],
        ``h`` [m], ``pitch``, ``roll``, ``yaw`` [deg], ``load_factor`` [g], ``theta_flex``
        [rad], ``position_error`` [m], ``phi`` [rad].
    """
    tm, ts, nav = tables["truth_master"], tables["truth_slave"], tables["nav_master"]
    # About 1000 points a curve: more than the pixels of a panel's width.
    step = max(1, len(tm) // PICTURE_POINTS)
    truth = NavSolution.from_frame(tm.iloc[::step])
    err = nav_errors(NavSolution.from_frame(nav.iloc[::step]), truth)
    R_M, R_N = earth.radii(truth.lat[0])

    def col(df, c):
        return df[c].to_numpy()[::step]
    return {
        "name": name, "t": col(tm, "t_s"),
        "east": wrap_pi(truth.lon - truth.lon[0]) * (R_N + truth.h[0]) * np.cos(truth.lat[0]) / 1e3,
        "north": (truth.lat - truth.lat[0]) * (R_M + truth.h[0]) / 1e3,
        "h": col(tm, "h_m"), "pitch": col(tm, "pitch_deg"), "roll": col(tm, "roll_deg"),
        "yaw": col(tm, "yaw_deg"), "load_factor": col(tm, "load_factor_g"),
        "theta_flex": np.column_stack([col(ts, f"theta_flex_{a}_rad") for a in "xyz"]),
        "position_error": err["position_m"], "phi": err["phi_rad"],
    }


def plot_flight(series, png_path):
    """Draw a fly run's picture.

    Parameters
    ----------
    series : dict
        :func:`picture_series`.
    png_path : str or Path
        The PNG to write.
    """
    from matplotlib import rc_context
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    t, east, north = series["t"], series["east"], series["north"]
    fig = Figure(figsize=(13, 12))
    FigureCanvasAgg(fig)
    # Titles at a fixed height: placing them automatically measures every axis's ticks a
    # second time (a third of the drawing), for panels that have nothing above them.
    with rc_context({"axes.titley": 1.0}):
        ax = fig.subplots(4, 2)
    ax[0, 0].plot(east, north)
    ax[0, 0].plot(east[:1], north[:1], "o", label="start")
    ax[0, 0].set(xlabel="east [km]", ylabel="north [km]", title="ground track (master IMU)")
    # Equal scales by widening the data limits, so a straight track keeps a usable box.
    ax[0, 0].set_aspect("equal", adjustable="datalim")
    ax[0, 0].legend()
    ax[0, 1].plot(t, series["h"])
    ax[0, 1].set(ylabel="height above ellipsoid [m]", title="height")
    for angle in ("pitch", "roll"):
        ax[1, 0].plot(t, series[angle], label=angle)
    ax[1, 0].set(ylabel="[deg]", title="pitch and roll")
    ax[1, 0].legend()
    heading = np.degrees(np.unwrap(-np.radians(series["yaw"])))
    ax[1, 1].plot(t, heading - 360.0 * np.floor(heading[0] / 360.0))
    ax[1, 1].set(ylabel="heading [deg]", title="heading = -yaw (clockwise from North, unwrapped)")
    ax[2, 0].plot(t, series["load_factor"])
    ax[2, 0].set(ylabel="load factor [g]", title="load factor")
    for i, axis in enumerate("xyz"):
        ax[2, 1].plot(t, series["theta_flex"][:, i] / ARCMIN, label=axis)
    ax[2, 1].set(ylabel="theta_flex [arcmin]", title="flexure angle slave vs master (without mu)")
    ax[2, 1].legend()
    for i, axis in enumerate("ENU"):
        ax[3, 0].plot(t, series["position_error"][:, i], label=axis)
        ax[3, 1].plot(t, series["phi"][:, i] / ARCSEC, label=f"phi {axis}")
    ax[3, 0].set(ylabel="position error [m]", title="master INS position error")
    ax[3, 1].set(ylabel="misalignment [arcsec]", title="master INS attitude error")
    ax[3, 0].legend()
    ax[3, 1].legend()
    for a in ax.flat:
        # Five ticks an axis are plenty; each tick is an artist the drawing pays for.
        a.locator_params(nbins=5)
    for a in ax.flat[1:]:
        a.set_xlabel("time [s]")
        a.grid(True, alpha=0.3)
    ax[0, 0].grid(True, alpha=0.3)
    fig.suptitle(f"fly: {series['name']}")
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.05, top=0.94, hspace=0.45, wspace=0.22)
    # Fast zlib level: the default spends a fifth of the picture's time compressing.
    fig.savefig(png_path, dpi=90, pil_kwargs={"compress_level": 1})

