"""`sins-testbed import`: a recorded IMU file (PSINS .imu / .mat, PX4 ULog, CSV) into the
project's tables, with a manifest of what was converted (docs/formats.md).

The run directory holds ``imu.parquet`` (IMU format, docs/conventions.md), ``nav.parquet``
when the file carries a navigation solution, and ``manifest.json``: the source file and its
SHA-256, the format, the conversions, units and axis map, and the hygiene actions. ``align``
takes ``imu.parquet``; ``transfer`` takes ``imu.parquet`` as a slave or master IMU and
``nav.parquet`` as a master navigation solution.
"""

from __future__ import annotations

import hashlib
from importlib import metadata
from pathlib import Path

from sinsalign.errors import InputError
from sinsalign.formats import read_record
from sinsalign.io import write_table
from testbed.commands.fly import check_out_dir
from testbed.manifest import write_manifest

IMU_FILE = "imu.parquet"
NAV_FILE = "nav.parquet"


def file_sha256(path):
    """SHA-256 (hex) of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def run_import(path, fmt, out_dir, options, overwrite=False, **format_options):
    """Convert ``path`` (format ``fmt``) and write the run directory ``out_dir``.

    ``options`` is a :class:`sinsalign.formats.ImportOptions`; ``format_options`` go to the
    format's reader (:func:`sinsalign.formats.read_record`).

    Returns
    -------
    dict
        The manifest (also written to ``out_dir/manifest.json``).
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"input file {path} does not exist")
    out = check_out_dir(out_dir, overwrite)
    record = read_record(path, fmt, options, **format_options)
    out.mkdir(parents=True, exist_ok=True)
    files = [IMU_FILE]
    write_table(record.imu.to_frame(), out / IMU_FILE)
    if record.nav is not None:
        write_table(record.nav.to_frame(), out / NAV_FILE)
        files.append(NAV_FILE)
    elif (out / NAV_FILE).exists():   # an overwritten directory keeps no stale solution
        (out / NAV_FILE).unlink()
    inputs = {"file": str(path), "format": fmt,
              "options": {k: v for k, v in vars(options).items()},
              "format_options": format_options}
    source = {"file": path.name, "sha256": file_sha256(path), "bytes": path.stat().st_size}
    if fmt == "ulog":   # the one reader that is a library of its own
        source["pyulog"] = metadata.version("pyulog")
    imu = record.imu
    summary = {"n_samples": len(imu), "t_start_s": float(imu.t0), "t_end_s": float(imu.t[-1]),
               "interval_s": float(imu.dt[1])}
    return write_manifest(out, command="import", inputs=inputs, source=source, files=files,
                          record=summary, **record.info)
