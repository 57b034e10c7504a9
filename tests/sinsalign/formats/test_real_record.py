"""The vendored real record (tests/data/lasergyro.imu, PSINS) through the PSINS reader."""

import hashlib
from pathlib import Path

import numpy as np

from sinsalign.earth import OMEGA_IE
from sinsalign.formats import read_record
from sinsalign.units import ARCSEC, DPH

DATA = Path(__file__).resolve().parents[2] / "data"
RECORD = DATA / "lasergyro.imu"
SHA256 = "5de921e75f690c91ce6b7d3e811e547e050c4f1d000f648f537a59521206ba4d"


def test_vendored_file_is_the_documented_copy():
    assert hashlib.sha256(RECORD.read_bytes()).hexdigest() == SHA256


def test_lasergyro_reads_as_a_static_record_at_its_site():
    rec = read_record(RECORD, "psins-imu")
    imu = rec.imu
    assert len(imu) == 184718
    assert np.allclose(np.diff(imu.t), 0.01, atol=1e-9)
    assert imu.t[0] == 0.01 and abs(imu.t[-1] - 1847.18) < 1e-9
    # First data line "0 0 2 0 0 80": counts times the header's scales.
    assert np.allclose(imu.dtheta[0], [0, 0, 0.2 * ARCSEC], rtol=1e-12, atol=0)
    assert np.allclose(imu.dv[0], [0, 0, 80 * 125e-6 * 9.780327], rtol=1e-12)
    # Static: the mean rate is the Earth rate (15.04 deg/h; measured 0.19 deg/h less: the
    # gyro biases and the base's slow motion, which the record does not separate), the mean
    # specific force g at the site, and the angle between them 90 deg - latitude.
    T = imu.t[-1] - imu.t0
    w = imu.dtheta.sum(axis=0) / T
    f = imu.dv.sum(axis=0) / T
    assert abs(np.linalg.norm(w) - OMEGA_IE) < 0.5 * DPH
    assert abs(np.linalg.norm(f) - 9.7966) < 0.01
    lat = np.arcsin(np.dot(w, f) / (np.linalg.norm(w) * np.linalg.norm(f)))
    assert abs(np.degrees(lat) - 34.246) < 0.5
    assert rec.info["site"] == {"lat_deg": 34.246048, "lon_deg": 108.909664, "h_m": 380.0}
