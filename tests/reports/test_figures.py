"""Figure helpers: histories thinned to a few hundred vertices keep every extreme."""

import matplotlib.pyplot as plt
import numpy as np

from reports import figures
from reports.figures import MAX_POINTS, thin_band, thin_line


def test_thin_line_keeps_the_extremes_of_a_fast_oscillation_and_both_ends():
    """A 0.4 Hz wing-rock-like error sampled at 10 Hz over 600 s: 6000 samples, 240
    periods -- a plain every-k-th-sample thinning would alias it; min/max per bin keeps its
    peaks (within the samples' own resolution) and the first and last sample."""
    t = np.arange(0.0, 600.0, 0.1)
    y = np.exp(-t / 100.0) * np.sin(2 * np.pi * 0.4 * t) + 0.01 * t
    tt, yy = thin_line(t, y)
    assert len(tt) <= 2 * MAX_POINTS + 2
    assert np.all(np.diff(tt) > 0)                       # time order, no duplicates
    assert (tt[0], tt[-1]) == (t[0], t[-1]) and (yy[0], yy[-1]) == (y[0], y[-1])
    assert yy.max() == y.max() and yy.min() == y.min()
    # every bin's (30 samples, 3 s) extremes are kept, so the drawn envelope is the true one
    for start in range(0, len(t), 30):
        sel = slice(start, start + 30)
        kept = (tt >= t[sel][0]) & (tt <= t[sel][-1])
        assert yy[kept].max() == y[sel].max() and yy[kept].min() == y[sel].min()
    assert set(zip(tt, yy)) <= set(zip(t, y))            # only true samples


def test_a_short_history_is_drawn_as_it_is():
    t = np.arange(0.0, 40.0, 0.1)
    y = np.cos(t)
    tt, yy = thin_line(t, y)
    assert np.array_equal(tt, t) and np.array_equal(yy, y)
    tb, lo, hi = thin_band(t, y - 1, y + 1)
    assert np.array_equal(tb, t) and np.array_equal(hi, y + 1)


def test_thin_band_is_never_narrower_than_the_band():
    t = np.arange(0.0, 300.0, 0.05)
    mid = np.sin(2 * np.pi * 0.2 * t)
    half = 0.1 + 0.05 * np.cos(t)
    tb, lo, hi = thin_band(t, mid - half, mid + half)
    assert len(tb) <= MAX_POINTS and (tb[0], tb[-1]) == (t[0], t[-1])
    # at every sample, the thinned band (between the bins it falls into) covers the band
    k = np.searchsorted(tb, t, side="right").clip(1, len(tb) - 1)
    for b in (k - 1, k):
        covered = (lo[b] <= mid - half + 1e-12) | (hi[b] >= mid + half - 1e-12)
        assert covered.all()
    assert lo.min() == (mid - half).min() and hi.max() == (mid + half).max()


def test_envelopes_draw_a_few_hundred_vertices_per_history_and_no_title():
    rng = np.random.default_rng(1)
    t = np.arange(0.0, 600.0, 0.1)
    Y = rng.normal(size=(20, len(t))).cumsum(axis=1) * 0.01
    fig = figures.envelopes(t, [{"ylabel": "μx [arcmin]", "curves": [("a", Y, np.abs(Y))]}])
    ax = fig.axes[0]
    assert len(ax.lines) == 3                             # mean and the filter's ±3σ
    assert all(len(line.get_xdata()) <= 2 * MAX_POINTS + 2 for line in ax.lines)
    assert all(len(p.get_paths()[0].vertices) <= 2 * MAX_POINTS + 3 for p in ax.collections)
    assert fig._suptitle is None
    plt.close(fig)
