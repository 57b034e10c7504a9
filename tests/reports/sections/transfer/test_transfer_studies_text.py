"""The sentences of the filter-period and flexure studies, from known numbers."""

import numpy as np
import pandas as pd
import pytest

from reports.sections.transfer.flexure import flexure_floor, flexure_sentences
from reports.sections.transfer.period import period_sentences
from sinsalign.gauss_markov import BETA_PER_TAU


def test_flexure_floor_closed_form():
    """sigma sqrt(4 tau / (BETA_PER_TAU T)) for a record many tau long; sigma when short."""
    sigma, tau = np.array([1.0, 2.0, 1.0]), np.array([0.5, 0.5, 2.0])
    long = flexure_floor(sigma, tau, 600.0)
    assert long == pytest.approx(sigma * np.sqrt(4.0 * tau / (BETA_PER_TAU * 600.0)), rel=1e-12)
    assert flexure_floor(sigma, tau, 0.1) == pytest.approx(sigma, rel=1e-12)


def test_period_sentence_gives_the_error_range_over_periods():
    ok = pd.DataFrame({"filter_period_s": [0.1, 0.5, 1.0], "scheme": ["velocity"] * 3,
                       "measurement": ["average"] * 3, "mu_err_norm_arcmin": [2.0, 0.5, 7.0]})
    assert period_sentences(ok) == ["velocity, averaged: RMS |μ error| from 0.5 arcmin "
                                    "(T = 0.5 s) to 7 arcmin (T = 1 s)."]


def test_flexure_sentence_counts_errors_inside_three_sigma():
    ok = pd.DataFrame({"flexure": ["light", "light", "heavy"],
                       "flexure_handling": ["noise"] * 3, "mu_err_norm_arcmin": [3.0, 4.0, 1.0],
                       "nerr_x": [0.5, 4.0, 0.0], "nerr_y": [0.0, 0.0, 0.0],
                       "nerr_z": [-3.5, 1.0, 0.0], "nees_mu": [2.0, 4.0, 3.0]})
    light, heavy = flexure_sentences(ok)
    assert light == (f"light flexure, flexure as noise: RMS |μ error| {np.sqrt(12.5):.3g} "
                     "arcmin, 66.7 % of axis errors inside ± 3σ, mean NEES 3.")
    assert heavy.startswith("heavy flexure, flexure as noise: RMS |μ error| 1 arcmin, 100 %")
