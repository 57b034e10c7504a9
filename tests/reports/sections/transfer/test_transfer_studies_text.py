"""The sentences of the motion study, from known numbers."""

import numpy as np
import pandas as pd

from reports.sections.transfer.motion import motion_sentences


def test_motion_sentence_names_best_and_worst_scenario():
    ok = pd.DataFrame({"scenario": ["wing-rock", "wing-rock", "s-turn", "s-turn"],
                       "scheme": ["velocity"] * 4, "mu_err_norm_arcmin": [1.0, 1.0, 3.0, 4.0]})
    (text,) = motion_sentences(ok)
    assert text == (f"velocity: best on wing-rock (1 arcmin RMS |μ error|), worst on s-turn "
                    f"({np.sqrt(12.5):.3g} arcmin).")
