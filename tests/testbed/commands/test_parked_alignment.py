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
from scipy.stats import chi2

from aircraft_scenarios import apply_overrides, load_scenario
from sinsalign.units import ARCMIN, ARCSEC
from sinsalign.rotations import dcm_to_rotvec, euler_to_dcm
from testbed.commands.align import run_align
from testbed.commands.run_dir import run_tables
from testbed.synth.run import synthesize_run

pytestmark = pytest.mark.slow

DURATION = ["duration_s=300"]
#: The scenario's own seed (0, what `fly` uses) and five more.
SEEDS = range(0, 6)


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


def _consistent(summary):
    """The estimated base motion makes the innovations consistent (3 dof: 2 to 4).

    Not the chi-square band of the m epochs: the engine tones alias at the 10 Hz filter
    rate (12.8 Hz -> 2.8 Hz), so the innovations are coloured (NIS autocorrelation -0.34
    at lag 2) and the white-noise band (2.91 to 3.09 for 3000 epochs) does not apply; the
    mean NIS is 3.24 with the estimated 0.65 mm/s, 2.80 with 0.70 mm/s.
    """
    assert 0.3e-3 < summary["base_motion_mps"] < 1.5e-3
    assert 2.0 < summary["mean_nis"] < 4.0


@pytest.fixture(scope="module")
def parked():
    from testbed.flight.simulate import fly_truth
    spec = apply_overrides(load_scenario("parked"), DURATION)
    return spec, fly_truth(spec)


@pytest.fixture(scope="module")
def aligned(tmp_path_factory, parked):
    """Per sensor seed: (run directory, summary, phi [arcmin]) of the same flight."""
    spec0, flight = parked
    out = {}
    for seed in SEEDS:
        spec = apply_overrides(spec0, [f"sensors.seed={seed}"])
        tables = run_tables(synthesize_run(spec, flight))
        run_dir = tmp_path_factory.mktemp(f"seed{seed}")
        tables["imu_master"].to_parquet(run_dir / "imu_master.parquet", index=False)
        truth = tables["truth_master"]
        summary = _align(run_dir, spec, truth)
        out[seed] = (run_dir, summary, _phi_arcmin(summary, truth.iloc[-1]))
    return out


def test_kf_alignment_of_the_fly_run_directory_is_the_seed_run(tmp_path, aligned):
    """`fly` then `align` on its run directory gives what the seed runs below give for the
    scenario's own seed (0), to rounding: their statistics cover it."""
    from testbed.commands.fly import run_fly
    spec = apply_overrides(load_scenario("parked"), DURATION)
    run_fly(spec, tmp_path / "run")
    truth = pd.read_parquet(tmp_path / "run" / "truth_master.parquet")
    alpha = truth[["alpha_vib_x_rad", "alpha_vib_y_rad", "alpha_vib_z_rad"]].to_numpy()
    assert 2.5 * ARCSEC < np.abs(alpha).max() <= 3.0 * ARCSEC   # the idle modes: 1" + 2"
    summary = _align(tmp_path / "run", spec, truth)
    _, seed_summary, _ = aligned[spec.sensors.seed]
    for key in ("pitch_deg", "roll_deg", "yaw_deg", "mean_nis", "base_motion_mps"):
        assert summary[key] == pytest.approx(seed_summary[key], rel=1e-9, abs=1e-12), key
    _consistent(summary)


def test_kf_alignment_is_honest_over_sensor_seeds(aligned):
    """Same flight, other IMU errors and vibration phases: the normalised attitude errors
    z = phi / sigma of each axis sum (z^2 over the seeds) to a value inside the chi-square
    95 % band of that many degrees of freedom; every seed's innovations are consistent."""
    z = np.array([phi / np.asarray(s["sigma_phi_arcmin"]) for _, s, phi in aligned.values()])
    lo, hi = chi2.ppf([0.025, 0.975], len(z))
    assert np.all((lo <= np.sum(z**2, axis=0)) & (np.sum(z**2, axis=0) <= hi)), (z, lo, hi)
    for _, summary, _ in aligned.values():
        _consistent(summary)
