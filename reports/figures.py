"""Figures of the reports (matplotlib, Agg backend): every axis labelled with its unit.

A figure has no title of its own: the report's numbered figure title
(:class:`reports.document.Figure`) is its one title.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

from testbed.campaigns.storage import MU_AXES  # noqa: E402

COLORS = plt.rcParams["axes.prop_cycle"].by_key()["color"]
#: Size of one figure [inch]: the text width of an A4 page, drawn at its own size, so
#: 8 pt in a figure reads as 8 pt on paper.
FIGSIZE = (6.5, 4.5)
#: Text sizes [pt] for figures drawn at FIGSIZE; lines of a path are merged when they
#: deviate by less than half a pixel (lighter SVG, no visible change).
STYLE = {"font.size": 8.0, "axes.titlesize": 8.5, "axes.labelsize": 8.0,
         "xtick.labelsize": 7.0, "ytick.labelsize": 7.0, "legend.fontsize": 7.0,
         "figure.titlesize": 9.5, "path.simplify": True, "path.simplify_threshold": 0.5}
plt.rcParams.update(STYLE)


def _tall(n_panels):
    """Figure size for n stacked panels: the A4 width, up to 2.1 inch per panel."""
    return (FIGSIZE[0], min(9.0, max(FIGSIZE[1], 0.9 + 2.1 * n_panels)))


#: Bins along a history's time axis: a drawn history keeps each bin's extremes (see
#: :func:`thin_line`), so the figure shows every peak with a few hundred path vertices.
MAX_POINTS = 200


def _blocks(x, n):
    """``x`` (m,) in ``ceil(m / k)`` rows of ``k = ceil(m / n)`` samples (the last row
    padded with its last value)."""
    x = np.asarray(x, dtype=float)
    k = -(-len(x) // n)
    rows = -(-len(x) // k)
    return np.pad(x, (0, rows * k - len(x)), mode="edge").reshape(rows, k)


def thin_line(t, y, n=MAX_POINTS):
    """A curve thinned to each of ``n`` bins' lowest and highest sample, in time order,
    with the first and last samples: drawn, it covers the same extremes as every sample
    (a min/max decimation; a curve of at most ``2 n`` samples is returned as it is).

    Parameters
    ----------
    t, y : ndarray, shape (m,)

    Returns
    -------
    t, y : ndarray, shape (<= 2 n + 2,)
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if len(t) <= 2 * n:
        return t, y
    b = _blocks(y, n)
    start = np.arange(len(b))[:, None] * b.shape[1]
    idx = np.sort(np.c_[b.argmin(axis=1), b.argmax(axis=1)], axis=1) + start
    idx = np.unique(np.r_[0, np.minimum(idx.ravel(), len(t) - 1), len(t) - 1])
    return t[idx], y[idx]


def thin_band(t, lo, hi, n=MAX_POINTS):
    """A band between ``lo`` and ``hi`` on ``n`` bins: per bin the lowest ``lo`` and the
    highest ``hi`` at the bin's mean time (never narrower than the whole band; one of at most
    ``2 n`` samples is returned as it is).

    Returns
    -------
    t, lo, hi : ndarray, shape (<= n,)
    """
    t = np.asarray(t, dtype=float)
    if len(t) <= 2 * n:
        return t, np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    tb = _blocks(t, n).mean(axis=1)
    tb[0], tb[-1] = t[0], t[-1]
    return tb, _blocks(lo, n).min(axis=1), _blocks(hi, n).max(axis=1)


def envelopes(t, panels, xlabel="time since start [s]"):
    """Error vs time across seeds: the seeds' range, mean +- 3 std across seeds, the mean.

    Each history is drawn on :data:`MAX_POINTS` bins that keep its extremes
    (:func:`thin_line`, :func:`thin_band`).

    Parameters
    ----------
    t : ndarray, shape (m,)
        Common time axis.
    panels : list of dict
        One subplot each: ``ylabel``; ``curves``: list of ``(label, Y)`` or
        ``(label, Y, S)`` with Y of shape (n_seeds, m) and S the filter's 1-sigma
        per seed (drawn as +-3 x its mean over seeds, dashed, in the curve's
        colour); optional ``sigma`` (m,): one filter mean 1-sigma for the panel,
        drawn as +-3 sigma around zero; optional ``band``: half-width of a
        tolerance band around zero.
    """
    fig, axes = plt.subplots(len(panels), 1, figsize=_tall(len(panels)), sharex=True,
                             squeeze=False)
    for ax, panel in zip(axes[:, 0], panels):
        for color, (label, Y, *S) in zip(COLORS, panel["curves"]):
            mean, std = Y.mean(axis=0), Y.std(axis=0, ddof=1) if len(Y) > 1 else 0.0 * Y[0]
            ax.fill_between(*thin_band(t, Y.min(axis=0), Y.max(axis=0)), color=color,
                            alpha=0.12, lw=0)
            ax.fill_between(*thin_band(t, mean - 3 * std, mean + 3 * std), color=color,
                            alpha=0.25, lw=0, label=f"{label}: mean ± 3σ over {len(Y)} seeds")
            ax.plot(*thin_line(t, mean), color=color, lw=1.5)
            if S:  # explained by the caption: one legend entry per curve
                tb, lo, hi = thin_band(t, -3 * S[0].mean(axis=0), 3 * S[0].mean(axis=0))
                ax.plot(tb, hi, color=color, ls="--", lw=0.9)
                ax.plot(tb, lo, color=color, ls="--", lw=0.9)
        if panel.get("sigma") is not None:
            tb, lo, hi = thin_band(t, -3 * panel["sigma"], 3 * panel["sigma"])
            ax.plot(tb, hi, "k--", lw=1.0, label="filter ± 3σ (mean over seeds)")
            ax.plot(tb, lo, "k--", lw=1.0)
        if panel.get("band") is not None:
            ax.axhspan(-panel["band"], panel["band"], color="0.5", alpha=0.15,
                       label=f"tolerance ± {panel['band']:g}")
        _robust_ylim(ax, t, [c[1] for c in panel["curves"]], panel)
        ax.set_ylabel(panel["ylabel"])
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="upper right", ncol=2 if len(panel["curves"]) > 2 else 1)
    axes[-1, 0].set_xlabel(xlabel)
    fig.tight_layout()
    return fig


def _robust_ylim(ax, t, arrays, panel, skip=0.05):
    """Scale the y axis to the data after the first ``skip`` of the time span, so the
    start-up transient (the coarse alignment's prior) does not flatten the converged part."""
    late = t >= t[0] + skip * (t[-1] - t[0])
    values = [np.abs(Y[:, late]).max() for Y in arrays]
    for key in ("sigma", "band"):
        if panel.get(key) is not None:
            values.append(3 * np.max(panel[key][late]) if key == "sigma" else panel[key])
    top = 1.15 * max(values)
    if top > 0:
        ax.set_ylim(-top, top)


def histories(panels, xlabel="time since start [s]"):
    """Plain curves vs time: panels of ``ylabel`` and ``curves`` [(label, t, y)]."""
    fig, axes = plt.subplots(len(panels), 1, figsize=FIGSIZE, sharex=True, squeeze=False)
    for ax, panel in zip(axes[:, 0], panels):
        for color, (label, t, y) in zip(COLORS, panel["curves"]):
            ax.plot(t, y, color=color, label=label)
        if panel.get("log"):
            ax.set_yscale("log")
        ax.set_ylabel(panel["ylabel"])
        ax.grid(True, alpha=0.3)
        ax.legend()
    axes[-1, 0].set_xlabel(xlabel)
    fig.tight_layout()
    return fig


def log_norms(panels, xlabel="time since start [s]"):
    """Error and sigma magnitudes vs time on a log axis, one subplot per panel.

    Parameters
    ----------
    panels : list of dict
        ``title``, ``ylabel``; ``curves``: list of ``(label, t, error, sigma)``
        (solid: the error, dashed: the sigma, same colour); ``lines``: dict
        label -> level drawn as a grey horizontal line.
    """
    fig, axes = plt.subplots(len(panels), 1, figsize=_tall(len(panels)), sharex=True,
                             squeeze=False)
    for ax, panel in zip(axes[:, 0], panels):
        for i, (label, t, err, sig) in enumerate(panel["curves"]):
            color = COLORS[i % len(COLORS)]
            ax.plot(*thin_line(t, err), color=color, lw=1.2, label=label)
            ax.plot(*thin_line(t, sig), color=color, lw=0.9, ls="--")
        for j, (label, level) in enumerate(panel.get("lines", {}).items()):
            ax.axhline(level, color="0.4", lw=0.8, ls=(0, (1, 2 + 2 * j)))
            ax.annotate(label, (1.0, level), xycoords=("axes fraction", "data"), fontsize=7,
                        ha="right", va="bottom", color="0.3")
        ax.set_yscale("log")
        ax.set_ylabel(panel["ylabel"])
        ax.set_title(panel["title"])
        ax.grid(True, which="both", alpha=0.25)
    axes[0, 0].legend(fontsize=6.5, ncol=3, loc="upper right")
    axes[-1, 0].set_xlabel(xlabel)
    fig.tight_layout()
    return fig


def flight(table):
    """One flight: ground track, height, pitch and roll, heading, load factor, flexure.

    Parameters
    ----------
    table : DataFrame
        ``t_s, east_km, north_km, h_m, pitch_deg, roll_deg, heading_deg,
        load_factor_g, theta_flex_{x,y,z}_arcmin`` (the ``transfer`` run's
        ``flight`` table).
    """
    fig, ax = plt.subplots(3, 2, figsize=_tall(3))
    t = table["t_s"]
    ax[0, 0].plot(table["east_km"], table["north_km"])
    ax[0, 0].plot(table["east_km"][:1], table["north_km"][:1], "o", label="start")
    ax[0, 0].set(xlabel="east [km]", ylabel="north [km]", title="ground track")
    ax[0, 0].set_aspect("equal", adjustable="datalim")
    ax[0, 0].legend(fontsize=7)
    ax[0, 1].plot(t, table["h_m"])
    ax[0, 1].set(ylabel="height [m]", title="height above the ellipsoid")
    ax[0, 1].ticklabel_format(axis="y", useOffset=False)
    for col in ("pitch_deg", "roll_deg"):
        ax[1, 0].plot(t, table[col], label=col.split("_")[0])
    ax[1, 0].set(ylabel="angle [deg]", title="pitch and roll")
    ax[1, 0].legend(fontsize=7)
    ax[1, 1].plot(t, table["heading_deg"])
    ax[1, 1].set(ylabel="heading [deg]", title="heading (clockwise from north)")
    ax[2, 0].plot(t, table["load_factor_g"])
    ax[2, 0].set(ylabel="load factor [g]", title="load factor")
    for axis in MU_AXES:
        ax[2, 1].plot(t, table[f"theta_flex_{axis}_arcmin"], lw=0.7, label=axis)
    ax[2, 1].set(ylabel="θ flex [arcmin]", title="flexure angle (truth, one seed)")
    ax[2, 1].legend(fontsize=7, ncol=3)
    for a in ax.flat[1:]:
        a.set_xlabel("time since start [s]")
    for a in ax.flat:
        a.grid(True, alpha=0.3)
        a.title.set_fontsize(9)
    fig.tight_layout()
    return fig


#: Width of a figure on the A4 text width [inch].
TEXT_WIDTH_IN = 6.5


def intervals(categories, panels):
    """Estimates with their confidence intervals per category, one subplot per panel.

    Parameters
    ----------
    categories : list of str
        The x-axis labels (e.g. alignment methods).
    panels : list of dict
        ``ylabel``; ``series``: list of ``(label, marker, values)`` with ``values`` an
        array of shape (len(categories), 3) of (estimate, lo, hi), NaN where the
        category has none (lo = hi = estimate: no interval bar); ``lines``: list of
        ``(label, level)`` drawn dashed; optional ``log`` (default True).
    """
    fig, axes = plt.subplots(1, len(panels), figsize=(TEXT_WIDTH_IN, 3.6), squeeze=False)
    x = np.arange(len(categories))
    for ax, panel in zip(axes[0], panels):
        n = len(panel["series"])
        for i, (label, marker, values) in enumerate(panel["series"]):
            v = np.asarray(values, dtype=float).reshape(len(categories), 3)
            dx = (i - (n - 1) / 2) * 0.18
            err = np.abs(v[:, 1:].T - v[:, 0])
            ax.errorbar(x + dx, v[:, 0], yerr=np.where(np.isfinite(err), err, 0.0),
                        fmt=marker, ms=4, capsize=2, lw=0.9, color=COLORS[i % len(COLORS)],
                        label=label)
        for j, (label, level) in enumerate(panel.get("lines", [])):
            ax.axhline(level, color="0.3", lw=0.9, ls=("--", ":")[j % 2], label=label)
        if panel.get("log", True):
            ax.set_yscale("log")
        ax.set_xticks(x, categories, rotation=40, ha="right", fontsize=7)
        ax.set_ylabel(panel["ylabel"], fontsize=8)
        ax.tick_params(axis="y", labelsize=7)
        ax.grid(True, which="both", axis="y", alpha=0.25)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=6.5, ncol=len(labels), loc="upper center",
               bbox_to_anchor=(0.5, 1.0), frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return fig


def reached_share(panels, t_end_s, xlabel="time since start [s]"):
    """Share of seeds that have reached an accuracy and stay within it, against time.

    A seed that never gets there within the record never counts, so a curve that ends
    below 1 shows the seeds "not within the record".

    Parameters
    ----------
    panels : list of dict
        ``title``; ``curves``: list of ``(label, times)`` with ``times`` shape (n_seeds,)
        [s], NaN or inf: not within the record.
    t_end_s : float
        Record length [s]: where the curves end.
    """
    fig, axes = plt.subplots(1, len(panels), figsize=(TEXT_WIDTH_IN, 3.3), sharey=True,
                             squeeze=False)
    for ax, panel in zip(axes[0], panels):
        for i, (label, times) in enumerate(panel["curves"]):
            t = np.asarray(times, dtype=float)
            within = np.sort(t[np.isfinite(t)])
            steps = np.r_[0.0, within, t_end_s]
            share = np.r_[0.0, np.arange(1, len(within) + 1), len(within)] / len(t)
            # Dashes tell apart curves that coincide (e.g. a base with and without sway).
            ax.step(steps, share, where="post", color=COLORS[i % len(COLORS)], lw=1.2,
                    ls=("-", "--", "-.", ":")[i % 4], label=f"{label} ({len(within)}/{len(t)})")
        ax.set_xlim(0.0, t_end_s)
        ax.set_ylim(-0.03, 1.03)
        ax.set_title(panel["title"], fontsize=8)
        ax.set_xlabel(xlabel, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.25)
        ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.25), frameon=False)
        ax.set_ylabel("share of seeds within [-]", fontsize=8)
    fig.tight_layout()
    return fig


def degree_bars(names, panels):
    """Degrees of observability per state, one log-scale subplot per degree.

    Parameters
    ----------
    names : list of str
        State names.
    panels : list of dict
        ``ylabel``; ``series``: dict case -> values (len(names),); NaN, zero or negative
        values (unobservable) are marked with an 'x' at the bottom of the axis.
    """
    fig, axes = plt.subplots(len(panels), 1, figsize=(TEXT_WIDTH_IN, 4.2), sharex=True,
                             squeeze=False)
    x = np.arange(len(names))
    for ax, panel in zip(axes[:, 0], panels):
        width = 0.8 / len(panel["series"])
        for i, (label, values) in enumerate(panel["series"].items()):
            v = np.asarray(values, dtype=float)
            pos = x + (i - (len(panel["series"]) - 1) / 2) * width
            hidden = ~(v > 0)
            ax.bar(pos, np.where(hidden, np.nan, v), width, color=COLORS[i], label=label)
            ax.plot(pos[hidden], np.full(hidden.sum(), 0.04), "x", color=COLORS[i],
                    transform=ax.get_xaxis_transform())
        ax.set_yscale("log")
        ax.set_ylabel(panel["ylabel"], fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, axis="y", which="both", alpha=0.25)
    fig.legend(*axes[0, 0].get_legend_handles_labels(), fontsize=7, ncol=4,
               loc="upper center", bbox_to_anchor=(0.5, 1.0), frameon=False)
    axes[-1, 0].set_xticks(x, names, rotation=45, ha="right")
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return fig
