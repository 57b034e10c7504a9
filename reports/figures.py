"""Figures of the reports (matplotlib, Agg backend): every axis labelled with its unit."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

COLORS = plt.rcParams["axes.prop_cycle"].by_key()["color"]
#: Size of one figure [inch]: fits an A4 page with margins.
FIGSIZE = (8.0, 6.0)


def envelopes(title, t, panels, xlabel="time since start [s]"):
    """Error vs time across seeds: each seed thin, the mean, and mean +- 3 std across seeds.

    Parameters
    ----------
    title : str
    t : ndarray, shape (m,)
        Common time axis.
    panels : list of dict
        One subplot each: ``ylabel``; ``curves``: list of ``(label, Y)`` with
        Y of shape (n_seeds, m); optional ``sigma`` (m,): the filter's mean
        1-sigma, drawn as +-3 sigma around zero; optional ``band``: half-width
        of a tolerance band around zero.
    """
    fig, axes = plt.subplots(len(panels), 1, figsize=FIGSIZE, sharex=True, squeeze=False)
    for ax, panel in zip(axes[:, 0], panels):
        for color, (label, Y) in zip(COLORS, panel["curves"]):
            mean, std = Y.mean(axis=0), Y.std(axis=0, ddof=1) if len(Y) > 1 else 0.0 * Y[0]
            ax.plot(t, Y.T, color=color, lw=0.5, alpha=0.3)
            ax.fill_between(t, mean - 3 * std, mean + 3 * std, color=color, alpha=0.2,
                            label=f"{label}: mean ± 3σ over {len(Y)} seeds")
            ax.plot(t, mean, color=color, lw=1.5)
        if panel.get("sigma") is not None:
            s = 3 * panel["sigma"]
            ax.plot(t, s, "k--", lw=1.0, label="filter ± 3σ (mean over seeds)")
            ax.plot(t, -s, "k--", lw=1.0)
        if panel.get("band") is not None:
            ax.axhspan(-panel["band"], panel["band"], color="0.5", alpha=0.15,
                       label=f"tolerance ± {panel['band']:g}")
        _robust_ylim(ax, t, [Y for _, Y in panel["curves"]], panel)
        ax.set_ylabel(panel["ylabel"])
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel(xlabel)
    fig.suptitle(title, fontsize=11)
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


def boxes(title, panels):
    """Box plots of final errors, one subplot per panel.

    Parameters
    ----------
    panels : list of dict
        ``title``, ``ylabel``, ``groups``: dict label -> values (seeds).
    """
    fig, axes = plt.subplots(1, len(panels), figsize=FIGSIZE, squeeze=False)
    for ax, panel in zip(axes[0], panels):
        labels = list(panel["groups"])
        data = [np.asarray(panel["groups"][k], dtype=float) for k in labels]
        ax.boxplot(data, whis=(5, 95))
        ax.set_xticks(range(1, len(labels) + 1), labels, rotation=30, ha="right", fontsize=8)
        for i, values in enumerate(data, start=1):
            ax.plot(np.full(len(values), i), values, ".", color=COLORS[0], alpha=0.5, ms=3)
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_ylabel(panel["ylabel"])
        ax.set_title(panel["title"], fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig


def grouped_bars(title, names, series, ylabel, log=True):
    """Bars per state name for each series (dict label -> values), log scale by default."""
    fig, ax = plt.subplots(figsize=FIGSIZE)
    x = np.arange(len(names))
    width = 0.8 / len(series)
    for i, (label, values) in enumerate(series.items()):
        values = np.asarray(values, dtype=float)
        # Zero or negative degrees cannot be drawn on a log axis; show them at the floor.
        shown = np.where(values > 0, values, np.nan) if log else values
        ax.bar(x + (i - (len(series) - 1) / 2) * width, shown, width, label=label,
               color=COLORS[i])
    if log:
        ax.set_yscale("log")
    ax.set_xticks(x, names, rotation=45, ha="right")
    ax.set_ylabel(ylabel)
    ax.set_xlabel("state")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig


def histories(title, panels, xlabel="time since start [s]"):
    """Plain curves vs time: panels of ``ylabel`` and ``curves`` [(label, t, y)]."""
    fig, axes = plt.subplots(len(panels), 1, figsize=FIGSIZE, sharex=True, squeeze=False)
    for ax, panel in zip(axes[:, 0], panels):
        for color, (label, t, y) in zip(COLORS, panel["curves"]):
            ax.plot(t, y, color=color, label=label)
        if panel.get("log"):
            ax.set_yscale("log")
        ax.set_ylabel(panel["ylabel"])
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel(xlabel)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return fig
