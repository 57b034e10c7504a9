"""`align` on a real record: PSINS's laser-gyro van file (tests/data/lasergyro.imu, 1847 s at
100 Hz, counts of 0.1" and 125 ug s), imported and aligned with every static method.

Measured (closing note): --segment auto takes 530 to 989 s, the quiet part between people
boarding (before) and tilt steps of a few arcminutes (after); the Kalman filter gives
pitch 0.9325 deg, roll 0.3559 deg, heading 90.586 deg with sigma 0.19', 0.19', 2.94' and a
mean NIS of 2.79 on the step's mean velocity (3.8 to 4.0 sampled with an isotropic R, 4.4
for the whole record before); coarse and PI agree with it within 0.2' of heading.
"""

import json
from pathlib import Path

import pytest

from testbed.cli import main

RECORD = Path(__file__).resolve().parents[2] / "data" / "lasergyro.imu"
SITE = ["--lat-deg", "34.246048", "--lon-deg", "108.909664", "--h-m", "380"]


@pytest.fixture(scope="module")
def aligned(tmp_path_factory):
    d = tmp_path_factory.mktemp("real")
    assert main(["import", str(RECORD), "--format", "psins-imu", "--out", str(d / "imu")]) == 0
    assert main(["align", str(d / "imu" / "imu.parquet"), *SITE, "--gravity", "somigliana",
                 "--method", "kf", "--segment", "auto", "--report", "--out",
                 str(d / "align")]) == 0
    return json.loads((d / "align" / "summary.json").read_text()), d / "align"


def test_the_quiet_part_is_found(aligned):
    seg = aligned[0]["segment"]
    assert 500.0 <= seg["t_start_s"] and seg["t_end_s"] <= 1000.0 and seg["duration_s"] > 400.0


def test_heading_agrees_with_the_file_and_the_methods_with_each_other(aligned):
    s, out = aligned
    # The header's heading (90.6 deg, one decimal, "maybe inaccurate") within 3 sigma
    # plus its rounding.
    assert abs(s["heading_deg"] - 90.6) * 60 < 3 * s["sigma_phi_arcmin"][2] + 3.0
    for pair in ("coarse-pi", "coarse-kf", "pi-kf"):
        assert all(s["agreement"][pair]["agree"]), (pair, s["agreement"][pair])
    assert (out / "align_report.pdf").exists() and (out / "align.png").exists()


def test_the_filter_is_consistent_on_the_real_record(aligned):
    # A van's disturbance is not white: within 10 % of 3.
    s = aligned[0]
    assert s["measurement"] == "average"
    assert s["mean_nis"] == pytest.approx(3.0, rel=0.10)
