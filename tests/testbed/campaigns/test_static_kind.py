"""The static run kind's time-to-accuracy metrics on synthetic histories with known crossings."""

import numpy as np
import pandas as pd
import pytest

from sinsalign.units import ARCMIN, MRAD
from testbed.campaigns.kinds.static import LIMIT_MULTIPLE, accuracy_times

DT = 0.1


def _history(err_E, err_N, err_U, t):
    """A first forward pass and a second pass far off (which must not count)."""
    first = pd.DataFrame({"t_s": t, "pass": 0, "phi_E_arcmin": err_E, "phi_N_arcmin": err_N,
                          "phi_U_arcmin": err_U})
    second = first.assign(**{"pass": 1, "phi_U_arcmin": 100.0})
    return pd.concat([first, second], ignore_index=True)


def test_times_are_the_closed_form_crossings_of_a_decaying_error():
    t = np.arange(0.0, 300.0 + DT / 2, DT)
    tau, e0 = 50.0, 10.0
    heading = -e0 * np.exp(-t / tau)  # the sign must not matter: |phi| counts
    limit = np.array([0.2, -0.2, 0.25])
    out = accuracy_times(_history(np.full_like(t, 0.3), np.full_like(t, 0.3), heading, t), limit)
    # |phi_U| <= a from t = tau ln(e0 / a) on; the metric is the first sample after it.
    for key, bound in (("1arcmin", 1.0), ("1mrad", MRAD / ARCMIN),
                       ("2limit", LIMIT_MULTIPLE * 0.25)):
        assert out[f"t_{key}_U_s"] == pytest.approx(tau * np.log(e0 / bound), abs=DT)
    # Level: 0.3' is within 1' and 1 mrad from the first sample, and within 2 x 0.2' too.
    assert out["t_1arcmin_E_s"] == out["t_1mrad_N_s"] == out["t_2limit_E_s"] == 0.0


def test_an_error_that_settles_early_at_a_poor_level_is_not_within_the_record():
    t = np.arange(0.0, 100.0, DT)
    flat = np.full_like(t, 2.0)  # settled at once, but at 2': never within 1'
    late = np.where(t < 99.0, 5.0, 0.5)  # gets within 1' only at the last second
    out = accuracy_times(_history(flat, flat, late, t), np.array([0.2, 0.2, 0.1]))
    assert np.isnan(out["t_1arcmin_E_s"]) and np.isnan(out["t_2limit_N_s"])
    assert out["t_1mrad_E_s"] == 0.0  # 2' is within 1 mrad = 3.44'
    assert out["t_1arcmin_U_s"] == pytest.approx(99.0, abs=DT / 2)
    assert np.isnan(out["t_2limit_U_s"])  # 0.5' > 2 x 0.1'


def test_leaving_the_band_restarts_the_clock_and_two_position_has_no_floor():
    t = np.arange(6.0)
    err = np.array([5.0, 0.5, 3.0, 0.9, -0.2, 0.1])
    out = accuracy_times(_history(err, err, err, t), np.full(3, np.nan))
    assert out["t_1arcmin_E_s"] == 3.0  # within at 1 s, out at 2 s, in from 3 s to the end
    assert all(np.isnan(out[f"t_2limit_{a}_s"]) for a in "ENU")  # NaN: no static floor


def test_quick_static_study_is_a_subset_of_the_full_one():
    from testbed.campaigns.spec import expand
    from testbed.campaigns.studies import static_campaigns

    quick, full = (static_campaigns(q)[0] for q in (True, False))
    q_runs, f_runs = ({s.run_id: s for s in expand(c)} for c in (quick, full))
    # The same records (600 s) and seeds 0..5: every quick run is a run of the full size, so
    # the quick findings are the full ones on fewer seeds, never another question.
    assert set(q_runs) < set(f_runs)
    assert {s.seed_index for s in q_runs.values()} == set(range(6))
    assert {s.params["duration_s"] for s in f_runs.values()} == {600.0}


def test_editing_a_grade_file_makes_new_runs(tmp_path):
    from sinsalign import sensors
    from sinsalign.sensors.grade_file import write_grade
    from testbed.campaigns.spec import expand, parse_campaign

    grade = tmp_path / "mine.toml"
    write_grade(sensors.GRADES["tactical"], grade)
    data = {"name": "g", "kind": "static", "seeds": 2,
            "fixed": {"duration_s": 60.0, "lat_deg": 34.0, "method": "kf"},
            "grid": {"grade": [str(grade)]}}
    before = [s.run_id for s in expand(parse_campaign(data))]
    assert before == [s.run_id for s in expand(parse_campaign(data))]   # deterministic
    write_grade(sensors.GRADES["navigation"], grade)                     # same path, new grade
    after = [s.run_id for s in expand(parse_campaign(data))]
    assert not set(before) & set(after)
    # A preset name names no file: its runs keep the ids they always had (no "files" key).
    from testbed.campaigns.kinds import get_kind
    from testbed.campaigns.spec import _hash

    spec = expand(parse_campaign({**data, "grid": {"grade": ["tactical"]}}))[0]
    seed = [spec.seed_entropy, list(spec.spawn_key)]
    assert spec.run_id == _hash({"kind": "static", "version": get_kind("static").version,
                                 "params": spec.params, "seed": seed})
