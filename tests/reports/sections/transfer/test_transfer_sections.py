"""Setup texts from the parameters run, error histories never an empty heading, and the
per-configuration tables as an appendix with their raw data."""

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from reports.sections.transfer.histories import history_section
from reports.sections.transfer.results import results_section, summary
from reports.sections.transfer.setup import scenario_text
from testbed.campaigns.storage import MU_AXES
from test_transfer_common import Histories


def test_scenario_text_is_the_flown_parameters_not_the_builtin_description():
    # the filter-period study's override of the built-in 737 wing rock (20 deg at 0.2 Hz)
    info = {"scenario": {"aircraft": "737", "manoeuvre": "wing-rock", "speed_mps": 200.0,
                         "alt_m": 3000.0, "duration_s": 60.0,
                         "description": "roll = 20 deg sin(2 pi 0.2 Hz t)"},
            "phases": ["wing rock 10 deg at 0.4 Hz for 60 s"]}
    assert scenario_text(info) == "737, wing rock 10 deg at 0.4 Hz for 60 s, 200 m/s, 3000 m"
    ground = {"scenario": {"aircraft": "C172", "manoeuvre": "taxi", "speed_mps": 8.0,
                           "alt_m": 0.0, "duration_s": 120.0, "description": "x"},
              "phases": []}
    assert scenario_text(ground) == "C172, taxi for 120 s, 8 m/s, 0 m"


def _runs():
    t = np.arange(0.0, 60.0 + 1e-9, 0.5)
    rows, hist = [], {}
    for i, scheme in enumerate(["velocity", "velocity", "attitude", "attitude"]):
        run = f"r{i}"
        cols = {f"mu_err_{a}_arcmin": (10.0 + i) * np.exp(-t / 10.0) for a in MU_AXES}
        cols |= {f"sigma_mu_{a}_arcmin": 60.0 * np.exp(-t / 10.0) + 0.5 for a in MU_AXES}
        hist[run] = pd.DataFrame({"t_s": t, **cols})
        rows.append({"run_id": run, "scheme": scheme, "seed_index": i % 2, "duration_s": 60.0})
    return Histories(hist), pd.DataFrame(rows)


def test_error_histories_are_never_an_empty_heading():
    data, ok = _runs()
    section = history_section(data, ok)
    assert section.title == "Error histories" and len(section.paragraphs) == 1
    assert section.paragraphs[0].startswith("The μ error of 4 runs against time over the 60 s "
                                            "record, per axis, in 1 figure (all runs), one "
                                            "curve per scheme")
    assert len(section.items) == 2
    for item in section.items:
        plt.close(item.figure)
    assert history_section(data, ok.iloc[:0]) is None


def _index(n=3):
    """Two configurations: one reaching 1′ in 2 of 3 seeds, one never."""
    rows = []
    for config, t in (("a", [10.0, 20.0, np.nan]), ("b", [np.nan] * 3)):
        for i in range(n):
            rows.append({"configuration": config, "run_id": f"{config}{i}", "seed_index": i,
                         "mu_err_norm_arcmin": 2.0, "nees_mu": 3.0, "nis_mean": 1.0,
                         "t_1arcmin_err_s": t[i], "t_1mrad_err_s": 5.0,
                         # the slowest axis sets the all-axes time: y here, x 1 s sooner
                         "t_1arcmin_err_x_s": t[i] - 1.0, "t_1arcmin_err_y_s": t[i],
                         "t_1arcmin_err_z_s": 1.0, **{f"t_1mrad_err_{a}_s": 5.0 for a in MU_AXES},
                         **{f"mu_err_{a}_arcmin": 1.0 for a in MU_AXES},
                         **{f"sigma_mu_{a}_arcmin": 1.0 for a in MU_AXES},
                         **{f"nerr_{a}": 1.0 for a in MU_AXES}})
    return pd.DataFrame(rows)


def test_summary_times_to_fixed_accuracies():
    s = summary(_index()).set_index("configuration")
    assert s.loc["a", "t_1arcmin"] == 20.0 and s.loc["a", "reached_1arcmin"] == 2
    assert np.isinf(s.loc["b", "t_1arcmin"]) and s.loc["b", "reached_1arcmin"] == 0
    assert s.loc["b", "t_1mrad"] == 5.0 and s.loc["a", "err_norm"] == pytest.approx(2.0)
    assert (s.loc["a", "t_1arcmin_x"], s.loc["a", "t_1arcmin_z"]) == (19.0, 1.0)
    assert np.isinf(s.loc["b", "t_1arcmin_y"])


def test_results_are_an_appendix_of_compact_tables_with_the_raw_frames():
    """One row per configuration in each table: the final errors (per-axis values in one
    ``x / y / z`` cell), the times with their reached count, and the spread across seeds,
    whose data file carries every run."""
    class Spec:
        spec = {"name": "c"}

    ok = _index()
    section = results_section(Spec(), ok)
    assert section.kind == "appendix" and section.title.startswith("Appendix: c")
    assert len(section.items) == 3 and all(t.data is not None for t in section.items)
    accuracy, times, spread = (t.frame for t in section.items)
    assert accuracy.shape == (2, 8) and times.shape == (2, 5) and spread.shape == (2, 7)
    assert list(accuracy["RMS error μx / μy / μz [arcmin]"]) == ["1 / 1 / 1"] * 2
    assert list(times["median t to 1′ [s] (reached)"]) == ["20 (2/3)", "never (0/3)"]
    assert list(times["μx / μy / μz to 1′ [s]"]) == ["19 / 20 / 1", "never / never / 1"]
    # each table's data: its own columns of the summary; the spread's: every run
    assert "t_1arcmin" not in section.items[0].data and "err_x" not in section.items[1].data
    assert len(section.items[1].data) == 2 and len(section.items[2].data) == len(ok)
    # seeds that never get there are left out of the time statistics, and counted
    assert list(spread["t to 1′ [s]: n"]) == ["2", "0"]
    assert list(spread["t to 1′ [s]: mean ± std"]) == ["15 ± 7.07", "-"]
    assert list(spread["t to 1′ [s]: p5 / p50 / p95"])[0] == "10.5 / 15 / 19.5"
    assert list(spread["|μ error| [arcmin]: mean ± std"]) == ["2 ± 0", "2 ± 0"]
