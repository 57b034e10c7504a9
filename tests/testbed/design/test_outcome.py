"""The design's outcome on synthetic confirmation runs whose answer is known: the fastest
confirmed candidate wins, the built-in wing rock included."""

import numpy as np
import pandas as pd
import pytest

from testbed.campaigns.storage import RUNS_DIR
from testbed.design.candidate import Candidate
from testbed.design.outcome import summarise
from testbed.design.search import DesignSettings

T = np.arange(0.0, 120.5, 1.0)
REFERENCE = Candidate()                                   # the built-in wing rock's values
OTHERS = [Candidate(pattern="s-turn", bank_deg=b) for b in (20.0, 30.0, 40.0)]


def _confirmation(tmp_path, taus):
    """Runs of every candidate (3 seeds): |μ error| = 10' exp(-t / tau) on every axis, so
    the RMS gets within 1' at tau ln 10 (rounded up to the 1 s step)."""
    rows = []
    for k, (cand, tau) in enumerate(taus.items()):
        for seed in range(3):
            run_id = f"r{k}s{seed}"
            err = 10.0 * np.exp(-T / tau) * (1.0 + 0.01 * seed)
            hist = pd.DataFrame({"t_s": T, **{f"mu_err_{a}_arcmin": err for a in "xyz"}})
            (tmp_path / RUNS_DIR / run_id).mkdir(parents=True)
            hist.to_parquet(tmp_path / RUNS_DIR / run_id / "history.parquet")
            rows.append({**cand.model_dump(mode="json"), "run_id": run_id, "status": "ok",
                         "seed_index": seed, "flyable": True, "peak_load_factor_g": 1.2})
    return pd.DataFrame(rows)


def _summarise(tmp_path, taus):
    index = _confirmation(tmp_path, taus)
    screened = pd.DataFrame({"candidate": [c.text() for c in taus],
                             "objective_s": [10.0 * tau for tau in taus.values()]})
    roles = [("top", c) for c in OTHERS] + [("reference", REFERENCE)]
    return summarise(screened, index, tmp_path, roles, REFERENCE, DesignSettings())


def test_the_fastest_candidate_wins_and_is_judged_against_the_wing_rock(tmp_path):
    out = _summarise(tmp_path, {OTHERS[0]: 8.0, OTHERS[1]: 12.0, OTHERS[2]: 16.0,
                                REFERENCE: 40.0})
    assert out.best == OTHERS[0] and not out.best_is_reference
    best = out.confirmed[out.confirmed["role"] == "best"].iloc[0]
    assert best["mc_rms_s"] == pytest.approx(np.ceil(8.0 * np.log(10.0 * 1.02)), abs=1.0)
    assert best["ratio"] == pytest.approx(8.0 / 40.0, rel=0.1)
    assert out.verdict == "supported"                     # 0.2 is well below 0.7
    assert out.rank_rho == pytest.approx(1.0)


def test_a_wing_rock_that_confirms_first_is_the_answer(tmp_path):
    out = _summarise(tmp_path, {OTHERS[0]: 20.0, OTHERS[1]: 25.0, OTHERS[2]: 30.0,
                                REFERENCE: 10.0})
    assert out.best == REFERENCE and out.best_is_reference
    assert out.verdict == "refuted"                       # never 'sooner' than itself
    assert "best" not in set(out.confirmed["role"])
    assert out.histories["best"] is out.histories["reference"]
