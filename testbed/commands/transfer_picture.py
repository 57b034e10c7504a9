"""The picture of a transfer run (``transfer.png``): μ per axis with its ±3σ against time.

With a truth (a fly run), each panel shows the error of μ against the true mounting inside
the filter's ±3σ band, so an error that leaves its band shows at a glance; without one, the
estimate itself with its ±3σ band. A last panel shows the NIS per filter step against its
expected value (the rows per step). Drawn from the run's history table
(:func:`testbed.commands.transfer.history_frame`).
"""

from __future__ import annotations

from testbed.campaigns.storage import MU_AXES
from testbed.commands.picture_bands import (PICTURE_POINTS, band_panel, finish, nis_panel,
                                              thinned)

__all__ = ["PICTURE_POINTS", "plot_transfer"]


def plot_transfer(history, png_path, title, rows_per_step):
    """Draw a transfer run's picture.

    Parameters
    ----------
    history : pandas.DataFrame
        The run's history table (``t_s``, ``mu_{x,y,z}_arcmin``, ``sigma_mu_*``, ``nis`` and,
        with a truth, ``mu_error_*``).
    png_path : str or Path
        The PNG to write.
    title : str
        The figure's title (scheme, model, where the data came from).
    rows_per_step : int
        Measurement rows per filter step: the NIS's expected value.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    h = thinned(history)
    t = h["t_s"].to_numpy()
    truth = f"mu_error_{MU_AXES[0]}_arcmin" in h
    fig = Figure(figsize=(11, 10))
    FigureCanvasAgg(fig)
    ax = fig.subplots(4, 1, sharex=True)
    for a, axis in zip(ax, MU_AXES):
        centre = h[f"mu_error_{axis}_arcmin"] if truth else h[f"mu_{axis}_arcmin"]
        band_panel(a, t, centre.to_numpy(), h[f"sigma_mu_{axis}_arcmin"].to_numpy(), truth,
                   f"μ_{axis} {'error ' if truth else ''}[arcmin]")
    nis_panel(ax[3], t, h["nis"].to_numpy(), rows_per_step)
    finish(fig, ax, title, png_path)
