"""When an error history settles: the one definition every filter, run kind and report uses."""

import numpy as np


def time_within(t, ok):
    """First time after which ``ok`` holds to the end of the record.

    Parameters
    ----------
    t : array_like, shape (m,)
        Increasing times [s].
    ok : array_like of bool, shape (m,) or (m, k)
        Whether the error is within its bound at each time (per column).

    Returns
    -------
    float or ndarray, shape (k,)
        ``t[j]`` of the first sample ``j`` from which ``ok`` stays true; NaN where ``ok`` is
        false at the last sample (not within the record). A scalar for 1-D ``ok``.
    """
    t = np.asarray(t, dtype=float)
    ok = np.asarray(ok, dtype=bool)
    flat = ok.ndim == 1
    ok2 = ok[:, None] if flat else ok
    m = len(t)
    bad = ~ok2
    last_bad = np.where(bad.any(axis=0), m - 1 - np.argmax(bad[::-1], axis=0), -1)
    out = np.full(ok2.shape[1], np.nan)
    good = last_bad < m - 1
    out[good] = t[last_bad[good] + 1]
    return float(out[0]) if flat else out
