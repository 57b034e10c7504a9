"""The static study's findings: verdicts on synthetic indices whose answer is known, the
conservative ratio of two RMS, the times "not within the record", and the page built from a
real quick study."""

from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from scipy.stats import chi2

from reports import figures
from reports.data import load
from reports.sections.static import static_findings, static_sections
from reports.sections.static.findings import (REACH, compare, level_times, reach_verdict,
                                              rms_ratio)
from reports.stats import median_ci

#: Physical-limit scale of the synthetic instruments per axis [arcmin].
LIMIT_ARCMIN = np.array([0.2, 0.15, 1.0])


def _runs(method, limit, dev, **kw):
    """Index rows of one configuration: seeds 0..n-1 with the given limit and deviation."""
    rows = []
    for i in range(len(limit)):
        row = {"method": method, "grade": "navigation", "two_position": False, "sway": False,
               "passes": 1, "seed_index": i, "duration_s": 300.0, "nees_dev": 3.0,
               "t_1arcmin_E_s": 1.0, "t_1arcmin_N_s": 2.0, "t_1arcmin_U_s": np.nan,
               "t_1mrad_E_s": 1.0, "t_1mrad_N_s": 1.0, "t_1mrad_U_s": 100.0 + i,
               "t_2limit_E_s": 5.0, "t_2limit_N_s": np.nan, "t_2limit_U_s": np.nan, **kw}
        for j, a in enumerate("ENU"):
            row.update({f"limit_{a}_arcmin": limit[i, j], f"dev_{a}_arcmin": dev[i, j],
                        f"phi_{a}_arcmin": limit[i, j] + dev[i, j],
                        f"sigma_{a}_arcmin": LIMIT_ARCMIN[j],
                        f"dev_sigma_{a}_arcmin": LIMIT_ARCMIN[j] / 10})
        rows.append(row)
    return rows


def _campaign(rows):
    return SimpleNamespace(kind="static", ok=pd.DataFrame(rows))


@pytest.fixture(scope="module")
def known():
    """20 seeds: the Kalman filter exactly at the limit, PI 5 times the floor off it,
    coarse identical to the Kalman filter."""
    rng = np.random.default_rng(3)
    limit = rng.standard_normal((20, 3)) * LIMIT_ARCMIN
    kf = _runs("kf", limit, np.zeros_like(limit))
    pi = _runs("pi", limit, 5.0 * rng.standard_normal(limit.shape) * LIMIT_ARCMIN)
    coarse = _runs("coarse", limit, np.zeros_like(limit))
    return limit, pd.DataFrame(kf), pd.DataFrame(pi), _campaign(kf + pi + coarse)


def test_errors_exactly_at_the_limit_reach_it_and_a_clearly_worse_method_does_not(known):
    limit, kf, pi, _ = known
    for j, a in enumerate("ENU"):
        dev, ratio, word = reach_verdict(kf[f"dev_{a}_arcmin"], kf[f"limit_{a}_arcmin"])
        assert dev.contains(0.0) and dev.value == 0.0 and ratio.value == 0.0
        assert word == "supported"
        dev, ratio, word = reach_verdict(pi[f"dev_{a}_arcmin"], pi[f"limit_{a}_arcmin"])
        assert word == "refuted" and ratio.lo > REACH
        # The deviation drawn 5 x the floor's scale: the ratio's interval holds the truth.
        assert ratio.contains(5.0)


def test_the_findings_page_says_so_with_the_paired_ratios(known):
    _, kf, pi, campaign = known
    page = static_findings([campaign])
    assert page.kind == "findings" and page.title == "Findings: static-base alignment"
    assert page.paragraphs[0].startswith("Question (course notes 7.2)")
    text = " ".join(page.paragraphs)
    # Every axis: the Kalman filter's deviation is 0 times the limit, PI's about 5 times.
    assert text.count("Kalman 0 (95 % CI 0 to 0), supported") == 3
    for a in "ENU":
        _, ratio, _ = reach_verdict(pi[f"dev_{a}_arcmin"], pi[f"limit_{a}_arcmin"])
        assert f"PI {ratio.text(digits=2)}, refuted" in text
    # PI far worse, paired by seed: the claim "Kalman more accurate" is supported; coarse is
    # identical to the Kalman filter, so "more accurate" is undecided but "the same" holds.
    est = compare(kf, pi, "phi_U_arcmin")
    assert est.hi < 1
    assert f"Kalman more accurate than PI: {est.text(digits=2)}, supported" in text
    assert ("Kalman more accurate than coarse: 1 (95 % CI 1 to 1), inconclusive "
            "(the same within 1.5×)") in text
    assert 2 <= len(page.items) <= 4
    plt.close("all")


def test_rms_ratio_bounds_are_the_crosswise_chi_square_bounds():
    b = np.array([1.0, -2.0, 0.5, 1.5, -1.0, 0.3])
    est = rms_ratio(2.0 * b, b)
    n = len(b)
    lo, hi = chi2.ppf([0.025, 0.975], n)
    assert est.value == pytest.approx(2.0, rel=1e-12) and est.n == n
    # RMS bounds rms sqrt(n / chi2_hi), rms sqrt(n / chi2_lo), divided crosswise.
    assert est.lo == pytest.approx(2.0 * np.sqrt(lo / hi), rel=1e-12)
    assert est.hi == pytest.approx(2.0 * np.sqrt(hi / lo), rel=1e-12)


def test_few_seeds_at_the_margin_are_inconclusive():
    rng = np.random.default_rng(5)
    limit = rng.standard_normal(3)
    _, ratio, word = reach_verdict(REACH * limit[::-1], limit)
    assert ratio.contains(REACH) and word == "inconclusive"


def test_times_not_within_the_record_rank_last_and_propagate_to_the_level(known):
    _, kf, _, campaign = known
    # E within after 5 s, N never: the level (both axes) is not within the record.
    assert np.isnan(level_times(kf, "2limit")).all()
    assert (level_times(kf, "1arcmin") == 2.0).all()
    assert np.isinf(median_ci(kf["t_1arcmin_U_s"]).value)
    text = " ".join(static_findings([campaign]).paragraphs)
    assert ("1′: level 2 s (95 % CI 2 to 2 s) (20/20 within), heading not within the record "
            "(0/20 within)") in text
    # 1 mrad: seeds i at 100 + i s, median 109.5 s; the order-statistic interval of 20.
    assert "heading 110 s (95 % CI 105 to 114 s) (20/20 within)" in text
    plt.close("all")


def test_reached_share_never_counts_a_seed_not_within_the_record():
    fig = figures.reached_share([{"title": "x", "curves": [
        ("a", np.array([10.0, np.nan, 30.0, np.inf]))]}], 100.0)
    line = fig.axes[0].lines[0]
    assert list(line.get_xdata()) == [0.0, 10.0, 30.0, 100.0]
    assert list(line.get_ydata()) == [0.0, 0.25, 0.5, 0.5]
    assert "(2/4)" in line.get_label()
    plt.close(fig)


def test_no_findings_without_kalman_runs(known):
    _, _, pi, _ = known
    assert static_findings([_campaign(pi.to_dict("records"))]) is None


@pytest.mark.slow
def test_findings_and_appendix_of_a_real_quick_study(tmp_path):
    from testbed.campaigns.studies import run_study

    run_study("static", tmp_path, quick=True, progress=False)
    _, _, campaigns = load(tmp_path)
    page = static_findings(campaigns)
    text = " ".join(page.paragraphs)
    ok = campaigns[0].ok
    kf = ok[(ok["method"] == "kf") & (ok["grade"] == "navigation") & ~ok["two_position"]
            & ~ok["sway"] & (ok["passes"] == 1)]
    # Level: every method ends at the limit on a static base; the figures: 2-4, with data.
    dev, ratio, word = reach_verdict(kf["dev_E_arcmin"], kf["limit_E_arcmin"])
    assert word == "supported" and dev.hi < 0.1  # under 0.1' = 6"
    assert f"Kalman {ratio.text(digits=2)}, supported" in text
    assert "static: rank 9 of 12" in text and "two-position: rank 12 of 12" in text
    assert 3 <= len(page.items) <= 4
    assert all(ax.has_data() for item in page.items for ax in item.figure.axes)
    sections = static_sections(campaigns[0])
    appendix = [s for s in sections if s.kind == "appendix"]
    assert len(appendix) == 1 and appendix[0].items[0].data is campaigns[0].index
    plt.close("all")


def test_runs_of_older_code_without_the_times_are_a_one_line_error(known):
    from sinsalign.errors import InputError

    _, kf, _, _ = known
    old = SimpleNamespace(kind="static", path="old/static-alignment",
                          ok=kf.drop(columns=[c for c in kf.columns if c.startswith("t_")]))
    for build in (lambda: static_findings([old]), lambda: static_sections(old)):
        with pytest.raises(InputError, match="predate the time-to-accuracy metrics") as exc:
            build()
        assert "\n" not in str(exc.value)
