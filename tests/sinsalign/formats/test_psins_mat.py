"""PSINS arrays in .mat files (scipy.io.savemat): IMU [wm vm t], nav [att vn lat lon h t]."""

import numpy as np
import pytest
from scipy.io import savemat

from sinsalign.errors import InputError
from sinsalign.formats import ImportOptions, read_record
from sinsalign.rotations import dcm_to_euler


@pytest.fixture
def arrays(static_increments):
    dtheta, dv = static_increments(n=500)
    t = 10.0 + 0.01 * np.arange(1, 501)
    imu = np.column_stack([dtheta, dv, t])
    m = 51
    tn = 10.0 + 0.1 * np.arange(m)
    att = np.column_stack([np.full(m, 0.02), np.full(m, -0.01), np.linspace(-0.5, -0.4, m)])
    vn = np.column_stack([np.full(m, 0.1), np.full(m, -0.2), np.zeros(m)])
    pos = np.column_stack([np.full(m, np.radians(34.2)), np.full(m, np.radians(108.9)),
                           np.full(m, 380.0)])
    return imu, np.column_stack([att, vn, pos, tn])


def test_imu_and_nav_round_trip_exactly(tmp_path, arrays):
    imu, avp = arrays
    savemat(tmp_path / "a.mat", {"imu": imu, "avp": avp})
    rec = read_record(tmp_path / "a.mat", "psins-mat")
    assert np.array_equal(rec.imu.dtheta, imu[:, :3]) and np.array_equal(rec.imu.dv, imu[:, 3:6])
    assert np.allclose(rec.imu.t, imu[:, 6], atol=1e-12)
    nav = rec.nav
    assert np.allclose(np.column_stack(dcm_to_euler(nav.C_bn)), avp[:, :3], atol=1e-12)
    assert np.array_equal(nav.v_n, avp[:, 3:6])
    assert np.array_equal(nav.lat, avp[:, 6]) and np.array_equal(nav.h, avp[:, 8])
    assert rec.info["site"]["lat_deg"] == pytest.approx(34.2)
    assert (rec.info["imu_var"], rec.info["nav_var"]) == ("imu", "avp")


def test_struct_fields_and_several_arrays(tmp_path, arrays):
    imu, avp = arrays
    savemat(tmp_path / "s.mat", {"trj": {"imu": imu, "avp": avp}, "imu2": imu[:100]})
    with pytest.raises(InputError, match=r"several IMU .*\(imu2, trj\.imu\): name one with"):
        read_record(tmp_path / "s.mat", "psins-mat")
    rec = read_record(tmp_path / "s.mat", "psins-mat", imu_var="trj.imu")
    assert len(rec.imu) == 500 and rec.info["nav_var"] == "trj.avp"
    rec = read_record(tmp_path / "s.mat", "psins-mat", imu_var="imu2")
    assert len(rec.imu) == 100
    with pytest.raises(InputError, match="no numeric 2-D array 'wm'"):
        read_record(tmp_path / "s.mat", "psins-mat", imu_var="wm")
    with pytest.raises(InputError, match="has 7 columns; a PSINS navigation"):
        read_record(tmp_path / "s.mat", "psins-mat", imu_var="imu2", nav_var="imu2")


def test_axis_map_turns_the_attitude_with_the_increments(tmp_path, arrays):
    imu, avp = arrays
    savemat(tmp_path / "a.mat", {"imu": imu, "avp": avp})
    plain = read_record(tmp_path / "a.mat", "psins-mat")
    flu = read_record(tmp_path / "a.mat", "psins-mat", ImportOptions(axes="FLU"))
    # The same physical vector in n from either body: C_bn (RFU) dtheta_b.
    k = 0
    w_n_plain = plain.nav.C_bn[k] @ plain.imu.dtheta[k]
    w_n_flu = flu.nav.C_bn[k] @ flu.imu.dtheta[k]
    assert np.allclose(w_n_plain, w_n_flu, rtol=0, atol=1e-18)
    assert np.allclose(flu.imu.dtheta[:, 0], -imu[:, 1])
    assert np.allclose(flu.imu.dtheta[:, 1], imu[:, 0])


def test_not_a_mat_file_and_no_imu_array(tmp_path):
    (tmp_path / "x.mat").write_text("not a mat file")
    with pytest.raises(InputError, match="not a readable .mat file"):
        read_record(tmp_path / "x.mat", "psins-mat")
    savemat(tmp_path / "y.mat", {"a": np.zeros((5, 3))})
    with pytest.raises(InputError, match="no array of 7 columns"):
        read_record(tmp_path / "y.mat", "psins-mat")


def test_a_nan_stamp_is_refused_naming_the_row_even_with_a_window(tmp_path, arrays):
    imu, _ = arrays
    imu = imu.copy()
    imu[20, 6] = np.nan
    savemat(tmp_path / "n.mat", {"imu": imu})
    with pytest.raises(InputError, match=r"n\.mat imu row 21: a non-numeric or non-finite stamp"):
        read_record(tmp_path / "n.mat", "psins-mat", ImportOptions(start_s=12.0))
