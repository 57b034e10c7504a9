"""The design search on a known response (no JSBSim): the optimiser's proposals are
deterministic (a rerun proposes the same candidates: resumable), it respects the flyability
constraint, and the RMS-time and paired bootstrap statistics have their closed-form values."""

import numpy as np
import pandas as pd
import pytest

from testbed.campaigns.spec import expand
from testbed.design.outcome import pareto_front
from testbed.design.search import (DesignSettings, bootstrap_ratio, rms_time, screen,
                                   screening_index)


class _Result:
    def __init__(self, index):
        self.index = index


def _fake_run(log):
    """A campaign runner whose screening time is a known function of the candidate: fastest
    S-turns at 30 deg bank; banks above 38 deg leave the limits."""

    def run(campaign, out):
        rows = []
        for spec in expand(campaign):
            p = spec.params
            t = 20.0 + abs(p["bank_deg"] - 30.0) * 3.0 + (0.0 if p["pattern"] == "s-turn" else 80.0)
            log.append(spec.run_id)
            rows.append({**p, "status": "ok", "seed_index": spec.seed_index,
                         "t_target_sigma_s": t, "flyable": p["bank_deg"] <= 38.0,
                         **{f"sigma_mu_{a}_arcmin": 0.5 for a in "xyz"}})
        return _Result(pd.DataFrame(rows))

    return run


def test_screening_finds_the_known_optimum_and_is_repeatable():
    settings = DesignSettings(budget=48, duration_s=300.0)
    log1, log2 = [], []
    seen1 = screen(settings, "/unused", workers=2, run=_fake_run(log1))
    seen2 = screen(settings, "/unused", workers=2, run=_fake_run(log2))
    assert seen1 == seen2 and log1 == log2          # same proposals: a rerun resumes
    index = screening_index(settings, seen1, "/unused", 2, run=_fake_run([]))
    best = index[index["flyable"]].iloc[0]
    assert best["pattern"] == "s-turn"
    assert abs(best["bank_deg"] - 30.0) < 4.0       # within 4 deg of the optimum
    assert (index["objective_s"].diff().dropna() >= 0).all()


def test_screening_batches_follow_the_parallel_runs():
    """Four candidates per run that can go at once: 3 local workers -> batches of 12."""
    batches = []

    def run(campaign, out):
        batches.append(len(campaign.grid))
        return _fake_run([])(campaign, out)

    screen(DesignSettings(budget=30, duration_s=300.0), "/unused", workers=3, run=run)
    assert batches == [12, 12, 6]


def test_a_dask_cluster_counts_its_worker_threads():
    distributed = pytest.importorskip("dask.distributed")
    from testbed.campaigns.runner import cluster_threads

    with distributed.LocalCluster(n_workers=2, threads_per_worker=3, processes=False,
                                  dashboard_address=None) as cluster:
        assert cluster_threads(cluster.scheduler_address) == 6


def _hist(err_xyz, t):
    return pd.DataFrame({"t_s": t, **{f"mu_err_{a}_arcmin": e for a, e in zip("xyz", err_xyz)}})


def test_rms_time_closed_form():
    """Errors +-e(t) on two seeds with e = 10 exp(-t/10) arcmin: RMS = e, within 1 arcmin
    from t = 10 ln 10 = 23.03 s (first sample after it on a 0.1 s grid)."""
    t = np.arange(0.0, 60.0, 0.1)
    e = 10.0 * np.exp(-t / 10.0)
    hist = [_hist([e, 0.5 * e, 0.2 * e], t), _hist([-e, -0.5 * e, 0.2 * e], t)]
    assert rms_time(hist, 1.0) == pytest.approx(10 * np.log(10.0), abs=0.1)
    assert np.isnan(rms_time([_hist([e + 2.0, e, e], t)] * 2, 1.0))


def test_bootstrap_ratio_of_a_known_speed_up():
    """Candidate A's error decays twice as fast as B's on every seed: ratio 0.5."""
    t = np.arange(0.0, 100.0, 0.1)
    rng = np.random.default_rng(0)
    a, b = [], []
    for _ in range(8):
        s = rng.choice([-1.0, 1.0], 3) * rng.uniform(0.8, 1.2, 3)
        a.append(_hist([si * 10 * np.exp(-t / 5.0) for si in s], t))
        b.append(_hist([si * 10 * np.exp(-t / 10.0) for si in s], t))
    est = bootstrap_ratio(a, b, 1.0)
    assert est.value == pytest.approx(0.5, abs=0.01)
    assert est.lo <= 0.5 <= est.hi and est.hi - est.lo < 0.05


def test_pareto_front():
    screened = pd.DataFrame({"flyable": [True, True, True, False, True],
                             "peak_load_factor_g": [1.0, 1.2, 1.4, 1.1, 1.3],
                             "objective_s": [100.0, 50.0, 30.0, 10.0, 60.0]})
    front = pareto_front(screened)
    assert front["objective_s"].tolist() == [100.0, 50.0, 30.0]
