"""PSINS-style arrays in a MATLAB ``.mat`` file (format: docs/formats.md).

PSINS keeps an IMU record as an array ``[wm(3) vm(3) t]`` (angle increments [rad], velocity
increments [m/s], body x-right, y-forward, z-up; t the end of each interval [s]) and a
navigation solution as ``[att(3) vn(3) lat lon h t]`` (pitch, roll, yaw [rad] in the project's
Euler convention, velocity ENU [m/s], latitude and longitude [rad], height [m], time [s]).
Arrays are found at the top level of the file and one level down in structs (``trj.imu``);
when a file holds several of a kind the user names one (``--imu-var``, ``--nav-var``).
"""

from __future__ import annotations

import numpy as np

from sinsalign.errors import InputError
from sinsalign.formats.record import Imported, axis_matrix, build_imu
from sinsalign.io import check_increasing
from sinsalign.rotations import euler_to_dcm
from sinsalign.strapdown import NavSolution

#: PSINS's IMU axes (x right, y forward, z up).
AXES = "RFU"
IMU_COLUMNS = 7
NAV_COLUMNS = 10


def _arrays(path):
    """{name: 2-D float array} of the file's numeric arrays, struct fields as ``s.field``."""
    from scipy.io import loadmat

    try:
        data = loadmat(path, struct_as_record=False, squeeze_me=True)
    except NotImplementedError:
        raise InputError(f"{path} is a MATLAB v7.3 (HDF5) file: save it with "
                         f"save(..., '-v7')") from None
    except Exception as exc:  # scipy raises several types for a file that is not a .mat
        raise InputError(f"{path} is not a readable .mat file: {exc}") from None
    out = {}

    def visit(name, value, depth):
        if isinstance(value, np.ndarray) and value.ndim == 2 and value.dtype.kind in "iuf":
            out[name] = value.astype(float)
        elif hasattr(value, "_fieldnames") and depth == 0:
            for f in value._fieldnames:
                visit(f"{name}.{f}", getattr(value, f), depth + 1)

    for name, value in data.items():
        if not name.startswith("__"):
            visit(name, value, 0)
    return out


def _choose(arrays, name, ncol, what, option, path):
    if name is not None:
        if name not in arrays:
            raise InputError(f"{path}: no numeric 2-D array {name!r} ({option}); it holds "
                             f"{', '.join(sorted(arrays)) or 'none'}")
        if arrays[name].shape[1] != ncol:
            raise InputError(f"{path}: {name} has {arrays[name].shape[1]} columns; a PSINS "
                             f"{what} array has {ncol}")
        return name
    found = sorted(k for k, a in arrays.items() if a.shape[1] == ncol and a.shape[0] >= 2)
    if len(found) > 1:
        raise InputError(f"{path} holds several {what} arrays ({', '.join(found)}): name one "
                         f"with {option}")
    return found[0] if found else None


def nav_from_avp(avp, M):
    """A PSINS ``[att vn lat lon h t]`` array (m, 10) as a NavSolution; ``M`` (3, 3) maps the
    file's body axes onto the project's (``C_bn = C_fn M^T``)."""
    C_fn = euler_to_dcm(avp[:, 0], avp[:, 1], avp[:, 2])
    return NavSolution(avp[:, 9], avp[:, 6], avp[:, 7], avp[:, 8], avp[:, 3:6], C_fn @ M.T)


def read_psins_mat(path, options, imu_var=None, nav_var=None):
    """Read PSINS arrays from a ``.mat`` file into an :class:`Imported`.

    Parameters
    ----------
    path : str or Path
    options : sinsalign.formats.record.ImportOptions
    imu_var, nav_var : str, optional
        The IMU (7 columns) and navigation (10 columns) arrays; default: the only one of each
        (no navigation array: none is written).
    """
    arrays = _arrays(path)
    imu_name = _choose(arrays, imu_var, IMU_COLUMNS, "IMU [wm vm t]", "--imu-var", path)
    if imu_name is None:
        raise InputError(f"{path}: no array of {IMU_COLUMNS} columns [wm(3) vm(3) t] (it holds "
                         f"{', '.join(sorted(arrays)) or 'no numeric arrays'}); name one with "
                         f"--imu-var")
    nav_name = _choose(arrays, nav_var, NAV_COLUMNS, "navigation [att vn lat lon h t]",
                       "--nav-var", path)
    a = arrays[imu_name]
    rows = np.arange(1, len(a) + 1)
    imu, actions = build_imu(a[:, 6], a[:, :3], a[:, 3:6], rows, f"{path} {imu_name} row",
                             options, rates=False, default_axes=AXES)
    nav = None
    if nav_name is not None:
        avp = arrays[nav_name]
        if not np.isfinite(avp).all():
            raise InputError(f"{path} {nav_name}: NaN or infinite values")
        check_increasing(avp[:, 9], f"{path} {nav_name} time column")
        if np.any(np.abs(avp[:, 6]) > np.pi / 2):
            raise InputError(f"{path} {nav_name}: latitude beyond +-pi/2 (PSINS keeps it in rad)")
        nav = nav_from_avp(avp, axis_matrix(options.axes or AXES))
    site = None
    if nav is not None:
        site = {"lat_deg": float(np.degrees(nav.lat[0])), "lon_deg": float(np.degrees(nav.lon[0])),
                "h_m": float(nav.h[0])}
    info = {
        "format": "psins-mat", "imu_var": imu_name, "nav_var": nav_name, "site": site,
        "conversions": {
            "imu": "wm [rad], vm [m/s], t [s] as they are (PSINS keeps SI increments)",
            "nav": None if nav_name is None else
            "att [rad] -> pitch/roll/yaw [deg] (the same Euler convention), vn ENU [m/s], "
            "lat/lon [rad] -> [deg], h [m]"},
        "units": {"gyro": "rad", "accel": "m/s", "time": "s"},
        "hygiene": actions,
    }
    return Imported(imu, nav, info)
