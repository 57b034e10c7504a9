"""Figures of the motion study's findings: accuracy and time to 1′ against the manoeuvre's
parameters, with level flight and taxi as reference lines, and the key schemes on the
reference flights. Every interval drawn is the 95 % one of :mod:`reports.stats`; a time "not
within the record" is drawn in a band above the record length, never as a fast time."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

from reports.document import Figure  # noqa: E402
from reports.sections.transfer.motion import (ERR, TIME, fixed_text,  # noqa: E402
                                              flight_stats, pct_text)
from reports.stats import median_ci, rms_ci  # noqa: E402
from testbed.campaigns.storage import MU_AXES  # noqa: E402

__all__ = ["accuracy_figure", "time_figure", "reference_figure", "observability_figure"]

#: Figure size [inch]: the A4 text width.
SIZE = (6.5, 4.5)
AXIS_COLORS = dict(zip(MU_AXES, ("tab:blue", "tab:orange", "tab:green")))
#: Reference manoeuvres of the sweep panels: (manoeuvre, label, line style).
REFERENCES = (("level", "level flight", "--"), ("taxi", "taxi", ":"))
#: Height of the "not within the record" band above the record length [record lengths].
BAND = 0.14


def _grid(n):
    rows, cols = (1, n) if n < 3 else (2, 2)
    fig, axes = plt.subplots(rows, cols, figsize=SIZE, squeeze=False)
    # fixed margins: a layout engine costs seconds per figure
    fig.subplots_adjust(left=0.13, right=0.98, top=0.94, bottom=0.2, hspace=0.55, wspace=0.42)
    axes = axes.ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    return fig, axes[:n]




def _references(ok, scheme):
    """(label, style, rows) of level flight and taxi flown with ``scheme``."""
    for manoeuvre, label, style in REFERENCES:
        rows = ok[(ok["manoeuvre"] == manoeuvre) & (ok["scheme"] == scheme)]
        if len(rows):
            yield label, style, rows


def _legend(fig, axes):
    """One legend for the figure, below its panels."""
    handles = {}
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab, h)
    fig.legend(handles.values(), handles.keys(), loc="lower center", ncol=4, fontsize=7,
               frameon=False)


def accuracy_figure(ok, found, scheme):
    """RMS final |μ error| (95 % band) and per axis against each swept parameter.

    Parameters
    ----------
    ok : DataFrame
        Resolved index rows (:func:`~reports.sections.transfer.motion.resolve`).
    found : list of (Sweep, DataFrame)
        The sweeps (:func:`~reports.sections.transfer.motion.sweeps`).
    scheme : str
        Their scheme (the reference lines fly it too).
    """
    if not found:
        return None
    fig, axes = _grid(len(found))
    for ax, (sw, g) in zip(axes, found):
        st = flight_stats(g, sw.param)
        x = st.index.to_numpy(dtype=float)
        err = st["err"]
        ax.fill_between(x, [e.lo for e in err], [e.hi for e in err], color="0.6", alpha=0.35,
                        lw=0, label="|μ| 95 % CI")
        ax.plot(x, [e.value for e in err], "o-", color="k", ms=3, lw=1.4, label="|μ|")
        for a in MU_AXES:
            ax.plot(x, [e.value for e in st[f"err_{a}"]], "-", lw=0.8, color=AXIS_COLORS[a],
                    label=f"μ{a}")
        for label, style, rows in _references(ok, scheme):
            ref = rms_ci(rows[ERR])
            ax.axhline(ref.value, color="0.25", ls=style, lw=1.0, label=f"|μ|, {label}")
            ax.axhspan(ref.lo, ref.hi, color="0.25", alpha=0.07, lw=0)
        ax.set_yscale("log")
        ax.set_xlabel(f"{sw.label} [{sw.unit}]", fontsize=8)
        ax.set_ylabel("RMS final error [arcmin]", fontsize=8)
        ax.set_title(fixed_text(sw, g), fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, which="both", alpha=0.25)
    _legend(fig, axes)
    n = int(found[0][1].groupby(found[0][0].param)["seed_index"].nunique().min())
    return Figure("μ accuracy against the manoeuvre's parameters", fig,
                  f"{scheme}: RMS over {n} seeds of the final |μ error| (black, grey band: "
                  "95 % chi-square interval) and of each axis's error; level flight and taxi "
                  "with the same scheme as reference lines (light bands: their intervals).")


def _times(ax, x, groups, record, color, line=True, label=None):
    """Per-seed times (dots), their median (marker) and its 95 % interval (light bar); a
    time, median or bound beyond the record is drawn in the band above it."""
    top = record * (1 + BAND / 2)
    est = [median_ci(t) for t in groups]
    y = np.array([e.value if np.isfinite(e.value) else top for e in est])
    lo = np.minimum([e.lo for e in est], y)
    hi = np.array([e.hi if np.isfinite(e.hi) else record * (1 + BAND) for e in est])
    ax.vlines(x, lo, np.maximum(hi, y), color=color, alpha=0.3, lw=2.5)
    for xi, t in zip(x, groups):
        t = np.asarray(t, dtype=float)
        ax.plot(np.full(len(t), xi), np.where(np.isfinite(t), t, top), ".", ms=2.5,
                color=color, alpha=0.6)
    ax.plot(x, y, "o-" if line else "o", color=color, ms=4, lw=1.2, label=label)
    never = ~np.isfinite([e.value for e in est])
    ax.plot(np.asarray(x)[never], y[never], "^", ms=8, mfc="none", color=color)


def _band(ax, record):
    """The "not within the record" band above the record length, named on the time axis."""
    ax.axhspan(record, record * (1 + BAND), color="tab:red", alpha=0.12, lw=0)
    ticks = [t for t in matplotlib.ticker.MaxNLocator(5).tick_values(0, record)
             if t <= 0.9 * record]
    ax.set_yticks(ticks + [record * (1 + BAND / 2)],
                  [f"{t:g}" for t in ticks] + ["not within\nthe record"])
    ax.get_yticklabels()[-1].set_color("tab:red")
    ax.get_yticklabels()[-1].set_fontsize(6)
    ax.set_ylim(0, record * (1 + BAND))


def time_figure(ok, found, scheme):
    """Median time to 1′ (95 % interval) against each swept parameter."""
    if not found:
        return None
    record = float(ok["duration_s"].max())
    fig, axes = _grid(len(found))
    for ax, (sw, g) in zip(axes, found):
        values = list(dict.fromkeys(g[sw.param]))
        _times(ax, values, [g.loc[g[sw.param] == v, TIME] for v in values], record, "k",
               label="median (dots: seeds)")
        for label, style, rows in _references(ok, scheme):
            ref = median_ci(rows[TIME])
            y = ref.value if np.isfinite(ref.value) else record * (1 + BAND / 2)
            ax.axhline(y, color="0.25", ls=style, lw=1.0, label=label)
        _band(ax, record)
        ax.set_xlabel(f"{sw.label} [{sw.unit}]", fontsize=8)
        ax.set_ylabel("time to 1′ [s]", fontsize=8)
        ax.set_title(fixed_text(sw, g), fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.25)
    _legend(fig, axes)
    return Figure("Time to 1′ against the manoeuvre's parameters", fig,
                  f"{scheme}: time after which every axis's error stays within 1′ of the "
                  "true μ, per seed (dots) and its median over seeds (black) with the 95 % "
                  "order-statistic interval (light bar; with 5 seeds or fewer it is "
                  f"unbounded); a time, median or bound beyond the {record:g} s record is "
                  "drawn in the red band (triangles: the median seed never gets there); "
                  "the medians of level flight and taxi as reference lines.")


def reference_figure(ok, flights):
    """Every key scheme on the reference flights: RMS |μ error| and median time to 1′."""
    if not flights:
        return None
    rows = ok[ok["flight"].isin(flights)]
    schemes = list(dict.fromkeys(rows["scheme"]))
    record = float(ok["duration_s"].max())
    fig, (acc, fast) = plt.subplots(1, 2, figsize=SIZE)
    fig.subplots_adjust(left=0.1, right=0.98, top=0.95, bottom=0.22, wspace=0.35)
    width = 0.8 / len(schemes)
    x = np.arange(len(flights))
    for i, scheme in enumerate(schemes):
        st = flight_stats(rows[rows["scheme"] == scheme], "flight").reindex(flights)
        pos = x + (i - (len(schemes) - 1) / 2) * width
        have = st["err"].notna().to_numpy()
        err = list(st["err"][have])
        val = np.array([e.value for e in err])
        color = f"C{i}"
        acc.bar(pos[have], val, width, color=color, label=scheme,
                yerr=[val - [e.lo for e in err], np.array([e.hi for e in err]) - val],
                error_kw={"lw": 0.8, "capsize": 1.5})
        mine = rows[rows["scheme"] == scheme]
        _times(fast, pos[have], [mine.loc[mine["flight"] == f, TIME]
                                 for f, h in zip(flights, have) if h], record, color,
               line=False)
    for ax in (acc, fast):
        ax.set_xticks(x, [f.replace(" at ", "\nat ").replace(" every ", "\nevery ")
                          .replace("S-turns ", "S-turns\n")
                          for f in flights], fontsize=6.5)
        ax.tick_params(axis="y", labelsize=7)
        ax.grid(True, axis="y", which="both", alpha=0.25)
    acc.set_yscale("log")
    acc.set_ylabel("RMS final |μ error| [arcmin]", fontsize=8)
    _band(fast, record)
    fast.set_ylabel("median time to 1′ [s]", fontsize=8)
    _legend(fig, [acc])
    return Figure("The key schemes on the reference flights", fig,
                  "RMS over seeds of the final |μ error| with its 95 % interval (left) and "
                  "time to 1′ per seed (dots) and median with its 95 % interval (right; red "
                  "band: not within the record) per scheme on level flight, taxi and the "
                  "reference wing rock and S-turns.")


def observability_figure(obs):
    """The final σ of each μ axis as a share of its prior, scheme x reference flight."""
    if not len(obs):
        return None
    table = obs.pivot_table(index="scheme", columns=["flight", "axis"], values="pct",
                            sort=False)
    flights = list(dict.fromkeys(obs["flight"]))
    table = table.reindex(columns=[(f, a) for f in flights for a in MU_AXES])
    fig, ax = plt.subplots(figsize=(SIZE[0], 0.9 + 0.45 * len(table)))
    fig.subplots_adjust(left=0.2, right=0.9, top=0.78, bottom=0.12)
    image = ax.imshow(table.to_numpy(), aspect="auto", cmap="viridis_r",
                      norm=matplotlib.colors.LogNorm(0.5, 100.0))
    for (i, j), v in np.ndenumerate(table.to_numpy()):
        ax.text(j, i, pct_text(v), ha="center", va="center", fontsize=6.5,
                color="w" if v > 5 else "k")
    ax.set_yticks(range(len(table)), table.index, fontsize=7)
    ax.set_xticks(range(table.shape[1]), [f"μ{a}" for _, a in table.columns], fontsize=7)
    for k, f in enumerate(flights):
        ax.text(3 * k + 1, -0.75, f.replace(" every ", "\nevery ").replace(" at ", "\nat "),
                ha="center", va="bottom", fontsize=6.5)
        if k:
            ax.axvline(3 * k - 0.5, color="w", lw=2)
    fig.colorbar(image, ax=ax, fraction=0.04, pad=0.02).set_label("final σ / prior σ [%]",
                                                                  fontsize=7)
    return Figure("Which motion observes which μ axis", fig,
                  "Final filter σ of each μ axis as a share of its prior σ (mean over seeds): "
                  "about 100 % where the motion leaves the axis unobserved, a few % where the "
                  "record observes it.")
