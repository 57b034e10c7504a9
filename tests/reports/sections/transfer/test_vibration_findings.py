"""The vibration study's paired ratios and findings page on synthetic indices."""

import pytest

from reports.sections.transfer.vibration import (vibration_effects, vibration_findings,
                                                 vibration_sentences, window_effects)
from reports.stats import paired, ratio_ci
from transfer_synthetic import FakeCampaign, synthetic_index

SCHEMES = {"angular-rate": 2.5, "velocity": 1.0, "velocity+attitude": 1.0}


def _configs(sampled=1.0):
    """angular-rate's error 2.5 times larger with strong vibration, the others unchanged;
    sampling multiplies the strong-vibration error by ``sampled``."""
    out = {}
    for level in ("none", "nominal", "strong"):
        for window in ("average", "sample"):
            for s, k in SCHEMES.items():
                err = 3.0 * (k if level == "strong" else 1.0)
                err *= sampled if (window, level) == ("sample", "strong") else 1.0
                out[(s, level, window)] = (err, 30.0)
    return out


def test_strong_over_none_per_scheme():
    ok = synthetic_index(_configs())
    effects = vibration_effects(ok)
    assert effects["angular-rate"].value == pytest.approx(2.5, rel=0.08)
    assert effects["angular-rate"].lo > 1.0
    assert effects["velocity"].contains(1.0) and effects["velocity+attitude"].contains(1.0)
    # the reference window (averaged) unless told; paired by seed
    rows = ok[(ok["scheme"] == "velocity") & (ok["measurement"] == "sample")]
    assert vibration_effects(ok, measurement="sample")["velocity"] == ratio_ci(
        *paired(rows, "vibration", "strong", "none", "mu_err_norm_arcmin"))
    (text,) = vibration_sentences(ok)
    assert text.startswith("Strong against no vibration, the final |μ error|, paired by seed: "
                           f"it grows for angular-rate by a factor "
                           f"{effects['angular-rate'].text()}")
    assert "the seeds cannot tell for the other 2 schemes (velocity, velocity+attitude)" in text


def test_no_effect_without_both_levels():
    ok = synthetic_index(_configs())
    assert vibration_effects(ok[ok["vibration"] != "none"]) == {}


@pytest.mark.parametrize("sampled, words", [(2.0, "sampling makes it larger"),
                                            (0.5, "sampling makes it smaller")])
def test_window_effect_at_strong_vibration(sampled, words):
    ok = synthetic_index(_configs(sampled))
    strong = window_effects(ok, "strong")
    assert all(e.value == pytest.approx(sampled, rel=0.08) for e in strong.values())
    assert all(e.contains(1.0) for e in window_effects(ok, "none").values())
    text = " ".join(vibration_findings([FakeCampaign(ok)]).paragraphs)
    assert (f"Sampled against averaged measurements with strong vibration, the final "
            f"|μ error|, paired by seed: {words}") in text


def test_vibration_findings_page():
    section = vibration_findings([FakeCampaign(synthetic_index(_configs(2.0)))])
    assert section.kind == "findings" and section.title == "Findings: vibration"
    assert section.paragraphs[0].startswith("Question (course notes 7.4.4):")
    text = " ".join(section.paragraphs)
    assert "with strong vibration, the final |μ error|, paired by seed: sampling makes it " \
           "larger (averaging helps) for angular-rate" in text
    assert 2 <= len(section.items) <= 4
    for item in section.items:
        w, h = item.figure.get_size_inches()
        assert w == pytest.approx(6.5) and h <= 4.5
    assert vibration_findings([FakeCampaign(synthetic_index({("velocity", "none", "average"): (1, 2),
                                               ("attitude", "none", "average"): (1, 2)}))]) \
        is None
