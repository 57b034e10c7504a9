"""Panels shared by the single-run pictures (``transfer.png``, ``align.png``).

Public names
------------
PICTURE_POINTS
    Most points a curve gets.
thinned
    A history thinned evenly to at most PICTURE_POINTS rows.
band_panel
    One estimate (or its error against the truth) inside the filter's +-3 sigma band.
nis_panel
    The NIS per filter step against its expected value.
finish
    Grids, time axis, title, layout, and the PNG written.
"""

from __future__ import annotations

import numpy as np

__all__ = ["PICTURE_POINTS", "band_panel", "finish", "nis_panel", "thinned"]

#: Most points a curve gets (the history is thinned evenly).
PICTURE_POINTS = 2000


def thinned(history):
    """Every k-th row of a history (pandas.DataFrame) so that at most PICTURE_POINTS remain."""
    step = max(1, int(np.ceil(len(history) / PICTURE_POINTS)))
    return history.iloc[::step]


def band_panel(ax, t, centre, sigma, truth, ylabel):
    """Draw ``centre`` (m,) against ``t`` (m,) with the +-3 ``sigma`` (m,) band.

    With ``truth`` the centre is an error against the truth and the band is centred on 0,
    and the axis zooms on the band's end (the prior's 3 sigma at the start would hide the
    rest); otherwise the band is centred on the estimate. A sigma that is inf (no bound)
    draws no band and says so.
    """
    finite = np.isfinite(sigma)
    if finite.any():
        lo, hi = (np.zeros_like(centre), np.zeros_like(centre)) if truth else (centre, centre)
        ax.fill_between(t, lo - 3.0 * sigma, hi + 3.0 * sigma, where=finite, alpha=0.25,
                        label="±3σ claimed")
    else:
        ax.plot([], [], " ", label="no σ: not determinable")
    ax.plot(t, centre, lw=1.0, label="error against the truth" if truth else "estimate")
    ax.set_ylabel(ylabel)
    if truth:
        late = slice(len(t) // 5, None)
        s = sigma[late][np.isfinite(sigma[late])]
        lim = 1.5 * max(np.max(3.0 * s) if s.size else 0.0, np.max(np.abs(centre[late])))
        if lim > 0:
            ax.set_ylim(-lim, lim)
    ax.legend(loc="upper right", fontsize=8)


def nis_panel(ax, t, nis, expected):
    """The NIS (m,) per filter step on a log axis, with its expected value ``expected``."""
    ax.semilogy(t, np.maximum(nis, 1e-6), lw=0.6, label="NIS")
    ax.axhline(expected, color="k", lw=1.0, ls="--", label=f"expected {expected:g}")
    ax.set(ylabel="NIS")
    ax.legend(loc="upper right", fontsize=8)


def finish(fig, ax, title, png_path):
    """Grid and time axis on every panel, the title, the layout; write ``png_path``."""
    ax[-1].set(xlabel="time [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.locator_params(axis="x", nbins=8)
    fig.suptitle(title)
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.06, top=0.94, hspace=0.25)
    fig.savefig(png_path, dpi=90, pil_kwargs={"compress_level": 1})
