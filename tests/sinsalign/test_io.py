"""The IMU and trajectory file formats (docs/conventions.md): round trips and one-line errors."""

import numpy as np
import pytest

from sinsalign.io import ImuRecord, read_imu, read_nav, write_table
from sinsalign.errors import InputError
from sinsalign.profiles import static_base
from sinsalign.strapdown import increments_from_trajectory


@pytest.fixture
def imu():
    truth = static_base(0.6, 1.9, 100.0, (0.01, 0.02, 0.3), 2.0, 100.0)
    return ImuRecord(*increments_from_trajectory(truth))


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_imu_round_trip_is_exact(tmp_path, imu, suffix):
    path = tmp_path / f"imu{suffix}"
    write_table(imu.to_frame(), path)
    back = read_imu(path)
    np.testing.assert_array_equal(back.t, imu.t)
    np.testing.assert_array_equal(back.dtheta, imu.dtheta)
    np.testing.assert_array_equal(back.dv, imu.dv)
    assert back.t0 == pytest.approx(0.0, abs=1e-12)


def test_trajectory_round_trip(tmp_path):
    truth = static_base(0.6, 1.9, 100.0, (0.01, 0.02, 0.3), 1.0, 10.0)
    write_table(truth.to_frame(), tmp_path / "nav.parquet")
    back = read_nav(tmp_path / "nav.parquet")
    np.testing.assert_allclose(back.C_bn, truth.C_bn, atol=1e-15)
    np.testing.assert_allclose(back.lat, truth.lat, atol=1e-15)


def _write(tmp_path, df, name="imu.csv"):
    path = tmp_path / name
    df.to_csv(path, index=False)
    return path


@pytest.mark.parametrize("mutate, message", [
    (lambda df: df.drop(columns="dv_z_mps"), "lacks column(s) dv_z_mps"),
    (lambda df: df.assign(dv_x_mps=np.where(df.index == 7, np.nan, df.dv_x_mps)),
     "column dv_x_mps has NaN or infinite values (1 rows, first at row 7)"),
    (lambda df: df.assign(t_s=df.t_s.where(df.index != 5, df.t_s[3])),
     "t_s does not increase at row 5 (0.05 then 0.04)"),
    (lambda df: df.iloc[:0], "has no rows"),
    (lambda df: df.assign(dtheta_x_rad="abc"), "column dtheta_x_rad is not numeric"),
])
def test_bad_imu_files_give_one_line_errors(tmp_path, imu, mutate, message):
    path = _write(tmp_path, mutate(imu.to_frame()))
    with pytest.raises(InputError) as err:
        read_imu(path)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_missing_unreadable_and_wrong_type_files(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        read_imu(tmp_path / "none.csv")
    (tmp_path / "bad.parquet").write_bytes(b"not parquet at all")
    with pytest.raises(InputError, match="unreadable"):
        read_imu(tmp_path / "bad.parquet")
    with pytest.raises(InputError, match="unsupported type '.txt'"):
        read_imu(tmp_path / "imu.txt")


@pytest.mark.parametrize("t, dtheta, message", [
    (np.array([0.0, 0.1, 0.1]), np.zeros((3, 3)), "t_s does not increase at row 2 (0.1 then 0.1)"),
    (np.array([0.0, 0.1, 0.2]), np.zeros((3, 2)), "dtheta needs shape (3, 3), got (3, 2)"),
    (np.array([0.0, 0.1, np.nan]), np.zeros((3, 3)), "t has NaN or infinite values (1 rows, first at row 2)"),
    (np.array([0.0]), np.zeros((1, 3)), "t needs shape (n,) with n >= 2"),
])
def test_imu_record_is_validated_once_on_construction(t, dtheta, message):
    with pytest.raises(InputError) as err:
        ImuRecord(t, dtheta, np.zeros((len(t), 3)))
    assert str(err.value).startswith("IMU record: ") and message in str(err.value)
    assert "np.float64" not in str(err.value) and "\n" not in str(err.value)
