"""The motion study's findings on synthetic indices whose answer is known: a response that
falls with the manoeuvre's parameter -> its claim supported; an identical one ->
inconclusive; a rising one -> refuted."""

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from reports.sections.transfer.motion import (SWEEPS, flight_stats, motion_claims,
                                              motion_findings, motion_sentences, observability,
                                              resolve, sweeps)
from testbed.campaigns.spec import expand
from testbed.campaigns.studies import STUDIES

RECORD_S = 60.0
#: |μ error| [arcmin] of level flight and taxi (level: μz unobserved)
LEVEL, TAXI = 30.0, 1.0


def _scale(p, response):
    """The configuration's error size [arcmin]: falls with every swept parameter
    ("falls"), is the same everywhere ("flat") or rises ("rises")."""
    if p["scenario"] == "level":
        return LEVEL
    if p["scenario"] == "taxi":
        return TAXI
    if response == "flat":
        return 1.0
    if p["scenario"] == "wing-rock":
        x = (p["wing_rock_deg"] / 20.0) * (p["wing_rock_hz"] / 0.2)
    else:
        x = (p["s_turn_bank_deg"] / 30.0) * (30.0 / p["s_turn_half_period_s"])
    return 1.0 / x if response == "falls" else x


def synthetic_index(response, quick=True, jitter=0.05):
    """An index of the motion study's own grid with known errors, times and sigmas.

    Seed i scales every configuration by the same factor (the pairing); each run adds a
    small independent jitter (none: identical configurations give identical values).
    """
    specs = expand(STUDIES["motion"].campaigns(quick)[0])
    n_seeds = 1 + max(s.seed_index for s in specs)
    rng = np.random.default_rng(42)
    seed_factor = np.exp(0.5 * rng.standard_normal(n_seeds))
    direction = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    rows = []
    for s in specs:
        p = s.params
        size = _scale(p, response) * seed_factor[s.seed_index] * np.exp(
            jitter * rng.standard_normal())
        err = size * direction
        t1 = 20.0 * size           # beyond the record: not within it
        sigma = np.full(3, 60.0 if p["scenario"] == "level" else 1.0)
        rows.append({**p, "seed_index": s.seed_index, "status": "ok",
                     **{f"mu_err_{a}_arcmin": e for a, e in zip("xyz", err)},
                     **{f"sigma_mu_{a}_arcmin": v for a, v in zip("xyz", sigma)},
                     "mu_err_norm_arcmin": size,
                     "t_1arcmin_err_s": t1 if t1 <= RECORD_S else np.nan})
    return pd.DataFrame(rows)


def _verdicts(frame):
    claims = motion_claims(resolve(frame))
    sweep = claims[claims["subject"].isin([sw.more for sw in SWEEPS])]
    return claims, sweep


def test_a_falling_response_supports_every_sweep_claim():
    claims, sweep = _verdicts(synthetic_index("falls"))
    assert len(sweep) == 2 * len(SWEEPS)          # accuracy and time per swept parameter
    assert set(sweep["verdict"]) == {"supported"}
    # the amplitude's ratio 20 vs 5 deg is the known 1/4, inside its interval
    amp = sweep[(sweep["subject"] == "a larger rock amplitude")
                & (sweep["metric"] == "mu_err_norm_arcmin")].iloc[0]
    assert (amp["a"], amp["b"]) == (20.0, 5.0)
    assert amp["ratio"].contains(0.25) and amp["ratio"].value == pytest.approx(0.25, rel=0.1)
    # the shorter half period is the claimed better end
    half = sweep[sweep["subject"].str.startswith("more frequent reversals")].iloc[0]
    assert (half["a"], half["b"]) == (15.0, 60.0)
    # every motion against level flight (30' against ~1'): supported for every scheme
    level = claims[~claims["subject"].isin(sweep["subject"])]
    assert len(level) == 3 * 3 and set(level["verdict"]) == {"supported"}


def test_an_identical_response_is_inconclusive():
    _, sweep = _verdicts(synthetic_index("flat", jitter=0.0))
    assert set(sweep["verdict"]) == {"inconclusive"}
    assert all(r.value == pytest.approx(1.0) for r in sweep["ratio"])


def test_a_rising_response_refutes_every_sweep_claim():
    _, sweep = _verdicts(synthetic_index("rises"))
    assert set(sweep["verdict"]) == {"refuted"}


def test_times_not_within_the_record_are_never_ranked_fast():
    # level flight never gets within 1': its median time is infinite, not the record length
    ok = resolve(synthetic_index("falls"))
    stats = flight_stats(ok[ok["scheme"] == "velocity+attitude"], "flight")
    assert np.isinf(stats.loc["level flight", "t1"].value)
    assert np.isfinite(stats.loc["taxi", "t1"].value)


def test_resolve_fills_the_flown_parameters_and_names_the_flights():
    frame = synthetic_index("falls")
    own = frame["s_turn_bank_deg"] == 30.0
    frame.loc[own, "s_turn_bank_deg"] = None      # the built-in's own: 30 deg
    ok = resolve(frame)
    assert set(ok.loc[own, "s_turn_bank_deg"]) == {30.0}
    assert ok.loc[ok["scenario"] == "level", "wing_rock_deg"].isna().all()
    assert set(ok["flight"]) >= {"level flight", "taxi", "wing rock 20° at 0.2 Hz",
                                 "wing rock 10° at 0.4 Hz", "S-turns ±45° every 30 s"}
    found = {sw.param: g for sw, g in sweeps(ok)}
    assert sorted(found["wing_rock_hz"]["wing_rock_hz"].unique()) == [0.1, 0.2, 0.4]
    assert set(found["wing_rock_hz"]["wing_rock_deg"]) == {10.0}


def test_findings_page_on_quick_and_full_grids():
    for quick in (True, False):
        campaign = SimpleNamespace(ok=synthetic_index("falls", quick))
        section = motion_findings([campaign])
        assert section.kind == "findings" and section.title == "Findings: motion"
        assert section.paragraphs[0].startswith("Question (course notes 7.4.3): which motion")
        text = " ".join(section.paragraphs)
        smallest = 5 if quick else 2.5
        assert (f"“A larger rock amplitude” (20 vs {smallest:g} deg) aligns more accurately: "
                "supported") in text
        assert "95 % CI" in text
        assert [f.title for f in section.items] == [
            "μ accuracy against the manoeuvre's parameters",
            "Time to 1′ against the manoeuvre's parameters",
            "The key schemes on the reference flights", "Which motion observes which μ axis"]
        for f in section.items:
            w, h = f.figure.get_size_inches()
            assert w == pytest.approx(6.5) and h <= 4.5


def test_findings_of_the_four_named_flights_only():
    # an index of the former study (four built-in flights x key schemes, no sweep): the
    # reference comparisons and the observability, no parameter curves
    frame = synthetic_index("falls")
    frame = frame[(frame["wing_rock_deg"].isin([20.0]) | frame["wing_rock_deg"].isna())
                  & (frame["s_turn_bank_deg"].isin([30.0]) | frame["s_turn_bank_deg"].isna())
                  & (frame["s_turn_half_period_s"].isin([30.0])
                     | frame["s_turn_half_period_s"].isna())]
    frame = frame.drop(columns=["s_turn_bank_deg", "s_turn_half_period_s"])
    section = motion_findings([SimpleNamespace(ok=frame)])
    assert [f.title for f in section.items] == ["The key schemes on the reference flights",
                                                "Which motion observes which μ axis"]
    assert "level flight: velocity μxyz (100 %)" in section.paragraphs[2]
    assert motion_findings([SimpleNamespace(ok=frame[frame["scenario"] == "taxi"])]) is None


def test_observability_share_of_the_prior():
    ok = resolve(synthetic_index("falls"))
    obs = observability(ok, ["level flight", "taxi"])
    assert set(obs.loc[obs["flight"] == "level flight", "pct"]) == {100.0}
    assert np.allclose(obs.loc[obs["flight"] == "taxi", "pct"], 100 / 60)


def test_motion_sentence_names_best_and_worst_reference_flight():
    ok = pd.DataFrame({"scenario": ["wing-rock", "wing-rock", "s-turn", "s-turn"],
                       "scheme": ["velocity"] * 4, "mu_err_norm_arcmin": [1.0, 1.0, 3.0, 4.0]})
    (text,) = motion_sentences(ok)
    assert text == (f"velocity: best on wing rock 20° at 0.2 Hz (1 arcmin RMS |μ error|), worst "
                    f"on S-turns ±30° every 30 s ({np.sqrt(12.5):.3g} arcmin).")
