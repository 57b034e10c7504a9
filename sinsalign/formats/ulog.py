"""A PX4 ULog (``.ulg``) through pyulog (format: docs/formats.md).

IMU: ``vehicle_imu`` (the delta angles [rad] and delta velocities [m/s] PX4 integrates, stamped
with ``timestamp_sample``; its ``delta_*_clipping`` flags mark saturation), or, when it is not
logged at a rate as high as sensor_combined (PX4's default logger keeps it at 2 Hz) or
``--topic sensor_combined`` is asked for, ``sensor_combined``'s mean rates
``gyro_rad`` [rad/s] and specific forces ``accelerometer_m_s2`` [m/s^2] times their
``*_integral_dt`` [us]. Stamps are microseconds of the flight controller's clock.

Navigation (written when ``vehicle_attitude``, ``vehicle_local_position`` and
``vehicle_global_position`` are all logged): at the attitude's stamps within the span of the
other two, the attitude quaternion ``q`` (FRD body to NED), the NED velocity ``vx, vy, vz`` and
``lat``, ``lon`` [deg] with ``alt_ellipsoid`` [m] (``alt``, above mean sea level, where the log
has no ellipsoid height: said in the manifest), interpolated linearly.

PX4's body axes are FRD and its navigation frame NED; the project's are RFU and ENU
(docs/conventions.md): ``v_rfu = P v_frd``, ``C_bn = P C_frd^ned M^T`` with ``M`` the body axis
map (``P`` for FRD).
"""

from __future__ import annotations

import numpy as np

from sinsalign.errors import InputError
from sinsalign.formats.record import Imported, axis_matrix, build_imu
from sinsalign.strapdown import NavSolution

#: PX4's body axes.
AXES = "FRD"
TOPICS = ("vehicle_imu", "sensor_combined")
NAV_TOPICS = ("vehicle_attitude", "vehicle_local_position", "vehicle_global_position")
#: NED -> ENU (and FRD -> RFU).
P = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
US = 1e-6


def _open(path):
    try:
        from pyulog import ULog
    except ImportError:  # a dependency of the project; only an incomplete install lacks it
        raise InputError("reading a ULog needs pyulog (pip install pyulog)") from None
    try:
        return ULog(str(path), list(TOPICS + NAV_TOPICS))
    except Exception as exc:  # pyulog raises its own and struct errors for a broken file
        raise InputError(f"{path} is not a readable ULog: {exc}") from None


def _dataset(ulog, topic, multi_id):
    for d in ulog.data_list:
        if d.name == topic and d.multi_id == multi_id:
            return d.data
    return None


def _vec(data, name, path, topic):
    try:
        return np.column_stack([data[f"{name}[{i}]"] for i in range(3)]).astype(float)
    except KeyError:
        raise InputError(f"{path}: topic {topic} lacks the field {name}[0..2]") from None


def _field(data, name, path, topic):
    if name not in data:
        raise InputError(f"{path}: topic {topic} lacks the field {name}")
    return np.asarray(data[name], dtype=float)


def _default_topic(ulog, multi_id):
    """vehicle_imu, unless the logger kept fewer of its messages than of sensor_combined's
    (PX4's default logger profile keeps vehicle_imu at 2 Hz: every 0.5 s one 4 ms increment,
    the rest lost)."""
    sizes = {}
    for topic in TOPICS:
        data = _dataset(ulog, topic, multi_id)
        if data is not None and len(data["timestamp"]) >= 2:
            t = np.asarray(data["timestamp"], dtype=float)
            sizes[topic] = np.median(np.diff(t))
    if not sizes:
        return "vehicle_imu"
    return min(sizes, key=lambda k: (sizes[k], TOPICS.index(k)))


def _imu_samples(ulog, path, topic, multi_id):
    """(t [s], dtheta [rad], dv [m/s] (n, 3) FRD, clipping flags (n,) or None, notes)."""
    if topic is None:
        topic = _default_topic(ulog, multi_id)
    data = _dataset(ulog, topic, multi_id)
    if data is None:
        logged = sorted({d.name for d in ulog.data_list})
        raise InputError(f"{path}: no {topic} instance {multi_id} in the log (it has "
                         f"{', '.join(logged) or 'none of ' + ', '.join(TOPICS)})")
    if topic == "vehicle_imu":
        t_key = "timestamp_sample" if "timestamp_sample" in data else "timestamp"
        t = _field(data, t_key, path, topic) * US
        dtheta = _vec(data, "delta_angle", path, topic)
        dv = _vec(data, "delta_velocity", path, topic)
        flags = [np.asarray(data[k]) != 0 for k in ("delta_angle_clipping",
                                                    "delta_velocity_clipping") if k in data]
        how = "delta_angle [rad], delta_velocity [m/s] as logged"
    else:
        t_key = "timestamp"
        t = _field(data, t_key, path, topic) * US
        dtheta = _vec(data, "gyro_rad", path, topic) * (
            _field(data, "gyro_integral_dt", path, topic) * US)[:, None]
        dv = _vec(data, "accelerometer_m_s2", path, topic) * (
            _field(data, "accelerometer_integral_dt", path, topic) * US)[:, None]
        flags = [np.asarray(data[k]) != 0 for k in ("gyro_clipping", "accelerometer_clipping")
                 if k in data]
        how = "gyro_rad [rad/s] * gyro_integral_dt [us], accelerometer_m_s2 [m/s^2] * " \
              "accelerometer_integral_dt [us]"
    clipped = np.any(flags, axis=0) if flags else None
    return topic, t, dtheta, dv, clipped, {"topic": topic, "multi_id": multi_id,
                                           "time": f"{t_key} [us] * 1e-6", "increments": how}


def _nav(ulog, M, path):
    """The navigation solution (NavSolution or None) and a note saying which."""
    att, loc, glo = (_dataset(ulog, name, 0) for name in NAV_TOPICS)
    missing = [n for n, d in zip(NAV_TOPICS, (att, loc, glo)) if d is None]
    if missing:
        return None, f"not written: the log lacks {', '.join(missing)}", None
    from scipy.spatial.transform import Rotation

    t_att = _field(att, "timestamp", path, "vehicle_attitude") * US
    t_loc = _field(loc, "timestamp", path, "vehicle_local_position") * US
    t_glo = _field(glo, "timestamp", path, "vehicle_global_position") * US
    lo, hi = max(t_loc[0], t_glo[0]), min(t_loc[-1], t_glo[-1])
    k = (t_att >= lo) & (t_att <= hi)
    if k.sum() < 2:
        return None, "not written: the attitude and position topics do not overlap", None
    t = t_att[k]
    q = np.column_stack([_field(att, f"q[{i}]", path, "vehicle_attitude") for i in range(4)])[k]
    C_frd_ned = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()   # pyulog: w, x, y, z
    v_ned = np.column_stack([np.interp(t, t_loc, _field(loc, c, path, "vehicle_local_position"))
                             for c in ("vx", "vy", "vz")])
    h_key = "alt_ellipsoid" if "alt_ellipsoid" in glo else "alt"
    lat, lon, h = (np.interp(t, t_glo, _field(glo, c, path, "vehicle_global_position"))
                   for c in ("lat", "lon", h_key))
    nav = NavSolution(t, np.radians(lat), np.radians(lon), h, v_ned @ P.T, P @ C_frd_ned @ M.T)
    note = ("written at the vehicle_attitude stamps; velocity and position interpolated "
            "linearly; " + ("h_m from alt_ellipsoid" if h_key == "alt_ellipsoid" else
                            "h_m from alt, ABOVE MEAN SEA LEVEL: the log has no alt_ellipsoid "
                            "and the geoid separation is not applied"))
    site = {"lat_deg": float(lat[0]), "lon_deg": float(lon[0]), "h_m": float(h[0])}
    return nav, note, site


def read_ulog(path, options, topic=None, multi_id=None):
    """Read a PX4 ULog into an :class:`Imported`.

    Parameters
    ----------
    path : str or Path
    options : sinsalign.formats.record.ImportOptions
    topic : {"vehicle_imu", "sensor_combined"}, optional
        The IMU topic (default: vehicle_imu when logged).
    multi_id : int, optional
        The topic's instance (default 0, the primary IMU).
    """
    if topic is not None and topic not in TOPICS:
        raise InputError(f"--topic {topic!r}: use one of {', '.join(TOPICS)}")
    multi_id = 0 if multi_id is None else int(multi_id)
    ulog = _open(path)
    topic, t, dtheta, dv, clipped, how = _imu_samples(ulog, path, topic, multi_id)
    rows = np.arange(1, len(t) + 1)
    where = f"{path} {topic} message"
    imu, actions = build_imu(t, dtheta, dv, rows, where, options, rates=False,
                             default_axes=AXES, clipped=clipped)
    nav, nav_note, site = _nav(ulog, axis_matrix(options.axes or AXES), path)
    info = {"format": "ulog", "site": site,
            "conversions": {"imu": how, "axes": "PX4 FRD body -> RFU, NED -> ENU",
                            "nav": nav_note},
            "units": {"gyro": "rad", "accel": "m/s", "time": "us"},
            "hygiene": actions}
    return Imported(imu, nav, info)
