"""Writers of the recorded formats, for the round-trip tests (the project only reads them).

``write_psins_imu`` writes PSINS's compact text ``.imu`` as PSINS does: counts of the summed
increments, so each count carries the remainder of the one before (a sum over any span is
within one count of the truth). ``write_ulog`` writes a minimal ULog (file header, format,
subscription and data messages: the ULog file format of PX4's documentation) that pyulog
reads.
"""

import struct

import numpy as np

from sinsalign.units import ARCSEC

ULOG_MAGIC = b"ULog\x01\x12\x35"
_TYPES = {"uint64_t": "Q", "uint32_t": "I", "uint8_t": "B", "int32_t": "i", "float": "f",
          "double": "d", "bool": "?"}


def psins_counts(dtheta, dv, scales, g_mps2):
    """Integer counts (n, 6) of increments with the remainder carried, as PSINS writes them."""
    q = np.concatenate([np.asarray(scales[:3]) * ARCSEC, np.asarray(scales[3:]) * 1e-6 * g_mps2])
    x = np.column_stack([dtheta, dv]) / q
    return np.diff(np.vstack([np.zeros(6), np.fix(np.cumsum(x, axis=0))]), axis=0), q


def write_psins_imu(path, dtheta, dv, *, scales=(0.1, 0.1, 0.1, 125, 125, 125), dt_s=0.01,
                    t0_s=0.0, site=(34.0, 108.0, 380.0), att_deg=(0.0, 0.0, -90.0),
                    g_mps2=9.780327, jitter_us=None, comment_lines=3):
    """Write a PSINS .imu file; returns the counts (n, 6) and the quanta (6,)."""
    counts, q = psins_counts(dtheta, dv, scales, g_mps2)
    extra = jitter_us is not None
    lines = [f"% PSINS-format SIMU log file, written by the tests ({i})"
             for i in range(comment_lines)]
    lines[0] = "% PSINS-format SIMU log file. (DO NOT MODIFY!)"
    tail = " 0" if extra else ""
    lines.append(" ".join(f"{a:f}" for a in att_deg) + " 0 0 0" + tail)
    lines.append(f"{site[0]:.8f} {site[1]:.8f} {site[2]:.3f} {t0_s:.8f} {dt_s * 1e3:.8f} "
                 f"{g_mps2:f}" + tail)
    lines.append(" ".join(f"{s:f}" for s in scales) + tail)
    lines.append("")
    body = counts.astype(np.int64)
    if extra:
        body = np.column_stack([body, np.asarray(jitter_us, dtype=np.int64)])
    lines += [" ".join(str(v) for v in row) for row in body]
    path.write_text("\n".join(lines) + "\n")
    return counts, q


def _msg(kind, payload):
    return struct.pack("<HB", len(payload), ord(kind)) + payload


def write_ulog(path, topics, start_us=0):
    """Write ``topics`` {name: (fields, rows)} as a ULog file.

    ``fields`` is a list of (type, name) with type a key of ``_TYPES`` or ``"float[3]"``;
    ``rows`` a dict {name: array (n,) or (n, k)}; the first field must be
    ``("uint64_t", "timestamp")``.
    """
    out = bytearray(ULOG_MAGIC + b"\x01" + struct.pack("<Q", start_us))
    data = []
    # The definitions (formats) come before the first subscription, which opens the data.
    for name, (fields, _) in topics.items():
        spec = ";".join(f"{t} {n}" for t, n in fields) + ";"
        out += _msg("F", f"{name}:{spec}".encode())
    for msg_id, (name, (fields, rows)) in enumerate(topics.items()):
        out += _msg("A", struct.pack("<BH", 0, msg_id) + name.encode())
        n = len(next(iter(rows.values())))
        codes = []
        for t, _ in fields:
            base, _, count = t.partition("[")
            codes.append(_TYPES[base] * (int(count[:-1]) if count else 1))
        fmt = "<" + "".join(codes)
        casts = [float if t.partition("[")[0] in ("float", "double") else int for t, _ in fields]
        for i in range(n):
            values = []
            for cast, (_, fname) in zip(casts, fields):
                values += [cast(v) for v in np.asarray(rows[fname][i]).ravel()]
            data.append((int(rows["timestamp"][i]),
                         _msg("D", struct.pack("<H", msg_id) + struct.pack(fmt, *values))))
    for _, m in sorted(data, key=lambda x: x[0]):
        out += m
    path.write_bytes(bytes(out))
