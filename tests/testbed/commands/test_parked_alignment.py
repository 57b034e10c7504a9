"""Static alignment on the parked JSBSim record, with the engine vibration on the master.

The c172p is parked 300 s with its engine at idle (built-in ``parked``: 1P 12.8 Hz and 2P
25.7 Hz airframe vibration, 0.05 / 0.1 m/s^2, 1" / 2", 0.02 m/s^2 broadband). The master
IMU record of the ``fly`` run directory is aligned as ``sins-testbed align
RUN/imu_master.parquet --lat-deg 45 --lon-deg 10 --h-m <master height> --method kf`` does
(:func:`testbed.align.run_align`), and the attitude at the last sample is compared with the
last row of ``truth_master.parquet``.

The vibration puts about 0.7 mm/s rms per axis on the truth velocity. ``align`` estimates
that base motion from the record (``base_motion_mps`` in the summary: 0.65 mm/s here) and
adds it to the filter's velocity-measurement noise; without it the mean NIS was ~4000
instead of 3 (the attitude, bias-limited, stayed honest: phi = [-0.204, -0.071, -2.67]'
against sigma [0.173, 0.173, 3.51]'); with it the NIS is 3.2.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from aircraft_scenarios import apply_overrides, load_scenario
from sinsalign.units import ARCMIN, ARCSEC
from sinsalign.rotations import dcm_to_rotvec, euler_to_dcm
from testbed.commands.align import run_align
from testbed.commands.run_dir import run_tables
from testbed.synth.run import synthesize_run

pytestmark = pytest.mark.slow

DURATION = ["duration_s=300"]
SEEDS = range(1, 6)


def _phi_arcmin(summary, truth_row):
    """Misalignment [E, N, U] of the aligned attitude against the truth, arcmin."""
    C = euler_to_dcm(*np.radians([truth_row.pitch_deg, truth_row.roll_deg,
                                  truth_row.yaw_deg]))
    C_hat = euler_to_dcm(*np.radians([summary["pitch_deg"], summary["roll_deg"],
                                      summary["yaw_deg"]]))
    return dcm_to_rotvec(C @ C_hat.T) / ARCMIN


def _align(run_dir, spec, truth):
    return run_align(run_dir / "imu_master.parquet", spec.lat_deg, "kf", run_dir / "align",
                     lon_deg=spec.lon_deg, h_m=float(truth["h_m"].iloc[0]))


def _inside_3sigma(phi, summary):
    sigma = np.asarray(summary["sigma_phi_arcmin"])
    assert np.all(np.abs(phi) <= 3.0 * sigma), (phi, sigma)
    # The estimated base motion makes the innovations consistent (3 dof: 2 to 4).
    assert 0.3e-3 < summary["base_motion_mps"] < 1.5e-3
    assert 2.0 < summary["mean_nis"] < 4.0


@pytest.fixture(scope="module")
def parked():
    from testbed.flight.simulate import fly_truth
    spec = apply_overrides(load_scenario("parked"), DURATION)
    return spec, fly_truth(spec)


def test_kf_alignment_of_the_fly_run_directory_is_honest(tmp_path):
    from testbed.commands.fly import run_fly
    spec = apply_overrides(load_scenario("parked"), DURATION)
    run_fly(spec, tmp_path / "run")
    truth = pd.read_parquet(tmp_path / "run" / "truth_master.parquet")
    alpha = truth[["alpha_vib_x_rad", "alpha_vib_y_rad", "alpha_vib_z_rad"]].to_numpy()
    assert 2.5 * ARCSEC < np.abs(alpha).max() <= 3.0 * ARCSEC   # the idle modes: 1" + 2"
    summary = _align(tmp_path / "run", spec, truth)
    _inside_3sigma(_phi_arcmin(summary, truth.iloc[-1]), summary)


def test_kf_alignment_is_honest_over_sensor_seeds(tmp_path, parked):
    """Same flight, other IMU errors and vibration phases: every axis inside 3 sigma."""
    spec0, flight = parked
    for seed in SEEDS:
        spec = apply_overrides(spec0, [f"sensors.seed={seed}"])
        tables = run_tables(synthesize_run(spec, flight))
        run_dir = tmp_path / f"seed{seed}"
        run_dir.mkdir()
        tables["imu_master"].to_parquet(run_dir / "imu_master.parquet", index=False)
        truth = tables["truth_master"]
        summary = _align(run_dir, spec, truth)
        _inside_3sigma(_phi_arcmin(summary, truth.iloc[-1]), summary)
