"""Synthetic transfer-campaign indices whose answers are known, and a stand-in for
:class:`reports.data.CampaignData` holding them (imported by the transfer section tests)."""

from __future__ import annotations

import numpy as np
import pandas as pd

#: Record length of the synthetic runs [s].
RECORD_S = 60.0


class FakeCampaign:
    """A stand-in for CampaignData: an index, each run's ``info`` and a spec."""

    def __init__(self, ok, aircraft="737", lever_arm_m=(5.0, 0.0, 0.0), name="synthetic"):
        self.ok = ok
        self.spec = {"name": name, "seeds": int(ok["seed_index"].nunique())}
        self._info = {"scenario": {"aircraft": aircraft}, "lever_arm_m": list(lever_arm_m)}

    def result(self, run_id):
        return {"info": self._info}


def synthetic_index(configs, seeds=8, noise=0.05, seed=1):
    """Index rows of known configurations, paired by seed.

    Parameters
    ----------
    configs : dict
        ``(scheme, vibration, measurement) -> (error [arcmin], time to 1′ [s] or None)``:
        each seed's final |μ error| is the error times a factor shared by every
        configuration of that seed (the same instruments) and a small factor of its own
        (``noise``, log-normal); the time likewise (None: never within the record, NaN);
        the time to 1 mrad is half the time to 1′.
    """
    rng = np.random.default_rng(seed)
    shared = np.exp(rng.normal(0.0, 0.4, seeds))
    rows = []
    for (scheme, vibration, measurement), (err, t) in configs.items():
        own = np.exp(rng.normal(0.0, noise, (2, seeds)))
        for i in range(seeds):
            t1 = np.nan if t is None else min(t * shared[i] * own[1, i], RECORD_S)
            rows.append({"run_id": f"{scheme}-{vibration}-{measurement}-{i}", "seed_index": i,
                         "scheme": scheme, "vibration": vibration, "measurement": measurement,
                         "scenario": "wing-rock", "duration_s": RECORD_S,
                         "mu_err_norm_arcmin": err * shared[i] * own[0, i],
                         "t_1arcmin_err_s": t1, "t_1mrad_err_s": 0.5 * t1})
    return pd.DataFrame(rows)
