"""The picture of a fly run (``flight.png``): track, height, attitude, load factor,
flexure, master INS errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from sinsalign import earth
from sinsalign.strapdown import NavSolution
from sinsalign.units import ARCMIN, ARCSEC
from testbed.synth.master_ins import nav_errors

__all__ = ["plot_flight", "PICTURE_POINTS"]

#: Points per curve of the picture (the records are decimated to about this many).
PICTURE_POINTS = 1000


def plot_flight(run_dir, png_path=None):
    """A picture of a fly run: track, height, attitude, load factor, flexure, master INS.

    Parameters
    ----------
    run_dir : str or Path
        A fly run directory (reads the truth and nav tables and the manifest).
    png_path : str or Path, optional
        Default ``run_dir / "flight.png"``.

    Returns
    -------
    Path
        The PNG written.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    run_dir = Path(run_dir)
    png_path = Path(png_path) if png_path is not None else run_dir / "flight.png"
    tm = pd.read_parquet(run_dir / "truth_master.parquet")
    ts = pd.read_parquet(run_dir / "truth_slave.parquet")
    nav = pd.read_parquet(run_dir / "nav_master.parquet")
    name = json.loads((run_dir / "manifest.json").read_text())["inputs"]["scenario"]["name"]
    # About 1000 points a curve: more than the pixels of a panel's width.
    step = max(1, len(tm) // PICTURE_POINTS)
    t = tm["t_s"].to_numpy()[::step]
    truth = NavSolution.from_frame(tm.iloc[::step])
    err = nav_errors(NavSolution.from_frame(nav.iloc[::step]), truth)
    R_M, R_N = earth.radii(truth.lat[0])
    east = (truth.lon - truth.lon[0]) * (R_N + truth.h[0]) * np.cos(truth.lat[0]) / 1e3
    north = (truth.lat - truth.lat[0]) * (R_M + truth.h[0]) / 1e3

    fig = Figure(figsize=(13, 12))
    FigureCanvasAgg(fig)
    ax = fig.subplots(4, 2)
    ax[0, 0].plot(east, north)
    ax[0, 0].plot(east[:1], north[:1], "o", label="start")
    ax[0, 0].set(xlabel="east [km]", ylabel="north [km]", title="ground track (master IMU)")
    # Equal scales by widening the data limits, so a straight track keeps a usable box.
    ax[0, 0].set_aspect("equal", adjustable="datalim")
    ax[0, 0].legend()
    ax[0, 1].plot(t, tm["h_m"].to_numpy()[::step])
    ax[0, 1].set(ylabel="height above ellipsoid [m]", title="height")
    for col in ("pitch_deg", "roll_deg"):
        ax[1, 0].plot(t, tm[col].to_numpy()[::step], label=col.split("_")[0])
    ax[1, 0].set(ylabel="[deg]", title="pitch and roll")
    ax[1, 0].legend()
    heading = np.degrees(np.unwrap(-np.radians(tm["yaw_deg"].to_numpy()[::step])))
    ax[1, 1].plot(t, heading - 360.0 * np.floor(heading[0] / 360.0))
    ax[1, 1].set(ylabel="heading [deg]", title="heading = -yaw (clockwise from North, unwrapped)")
    ax[2, 0].plot(t, tm["load_factor_g"].to_numpy()[::step])
    ax[2, 0].set(ylabel="load factor [g]", title="load factor")
    for axis in "xyz":
        ax[2, 1].plot(t, ts[f"theta_flex_{axis}_rad"].to_numpy()[::step] / ARCMIN, label=axis)
    ax[2, 1].set(ylabel="theta_flex [arcmin]", title="flexure angle slave vs master (without mu)")
    ax[2, 1].legend()
    for i, axis in enumerate("ENU"):
        ax[3, 0].plot(t, err["position_m"][:, i], label=axis)
        ax[3, 1].plot(t, err["phi_rad"][:, i] / ARCSEC, label=f"phi {axis}")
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
    fig.suptitle(f"fly: {name}")
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.05, top=0.94, hspace=0.45, wspace=0.22)
    # Fast zlib level: the default spends a fifth of the picture's time compressing.
    fig.savefig(png_path, dpi=90, pil_kwargs={"compress_level": 1})
    return png_path
