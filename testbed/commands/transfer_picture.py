"""The picture of a transfer run (``transfer.png``): μ per axis with its ±3σ against time.

With a truth (a fly run), each panel shows the error of μ against the true mounting inside
the filter's ±3σ band, so an error that leaves its band shows at a glance; without one, the
estimate itself with its ±3σ band. A last panel shows the NIS per filter step against its
expected value (the rows per step). Drawn from the run's history table
(:func:`testbed.commands.transfer.history_frame`).
"""

from __future__ import annotations

import numpy as np

from testbed.campaigns.storage import MU_AXES

__all__ = ["PICTURE_POINTS", "plot_transfer"]

#: Most points a curve gets (the history is thinned evenly).
PICTURE_POINTS = 2000


def _thinned(history):
    step = max(1, int(np.ceil(len(history) / PICTURE_POINTS)))
    return history.iloc[::step]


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

    h = _thinned(history)
    t = h["t_s"].to_numpy()
    truth = f"mu_error_{MU_AXES[0]}_arcmin" in h
    fig = Figure(figsize=(11, 10))
    FigureCanvasAgg(fig)
    ax = fig.subplots(4, 1, sharex=True)
    for a, axis in zip(ax, MU_AXES):
        sigma = h[f"sigma_mu_{axis}_arcmin"].to_numpy()
        centre = (h[f"mu_error_{axis}_arcmin"] if truth else h[f"mu_{axis}_arcmin"]).to_numpy()
        band = (0.0, 0.0) if truth else (centre, centre)
        a.fill_between(t, band[0] - 3.0 * sigma, band[1] + 3.0 * sigma, alpha=0.25,
                       label="±3σ of the filter")
        a.plot(t, centre, lw=1.0, label="error against the truth" if truth else "estimate")
        a.set_ylabel(f"μ_{axis} {'error ' if truth else ''}[arcmin]")
        if truth:
            # Zoom on the band's end: the start's 3σ (the prior) would hide the rest.
            late = slice(len(t) // 5, None)
            lim = 1.5 * max(np.max(3.0 * sigma[late]), np.max(np.abs(centre[late])))
            a.set_ylim(-lim, lim)
        a.legend(loc="upper right", fontsize=8)
    ax[3].semilogy(t, np.maximum(h["nis"].to_numpy(), 1e-6), lw=0.6, label="NIS")
    ax[3].axhline(rows_per_step, color="k", lw=1.0, ls="--", label=f"expected {rows_per_step}")
    ax[3].set(ylabel="NIS", xlabel="time [s]")
    ax[3].legend(loc="upper right", fontsize=8)
    for a in ax:
        a.grid(True, alpha=0.3)
        a.locator_params(axis="x", nbins=8)
    fig.suptitle(title)
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.06, top=0.94, hspace=0.25)
    fig.savefig(png_path, dpi=90, pil_kwargs={"compress_level": 1})
