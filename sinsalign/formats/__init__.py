"""Readers of recorded IMU data into the project's IMU and trajectory tables.

Formats (docs/formats.md): ``psins-imu`` (PSINS's compact text ``.imu``), ``psins-mat``
(PSINS-style arrays in a MATLAB ``.mat`` file), ``ulog`` (a PX4 log, through pyulog) and
``csv`` (a table with declared columns and units). Each reader returns an
:class:`~sinsalign.formats.record.Imported`: the :class:`sinsalign.io.ImuRecord`, an optional
:class:`sinsalign.strapdown.NavSolution` and the record of the conversions and the hygiene
actions (:mod:`sinsalign.formats.hygiene`).
"""

from __future__ import annotations

import inspect

from sinsalign.errors import InputError
from sinsalign.formats.record import ImportOptions, Imported, axis_matrix

FORMATS = ("psins-imu", "psins-mat", "ulog", "csv")

__all__ = ["FORMATS", "ImportOptions", "Imported", "axis_matrix", "read_record"]


def read_record(path, fmt, options=None, **format_options):
    """Read ``path`` in format ``fmt`` (one of :data:`FORMATS`).

    ``options`` are the :class:`ImportOptions` every format takes; ``format_options`` are the
    format's own (``imu_var``/``nav_var`` for psins-mat, ``topic``/``multi_id`` for ulog, the
    column declarations for csv: see each reader).
    """
    options = options or ImportOptions()
    if fmt == "psins-imu":
        from sinsalign.formats.psins_imu import read_psins_imu as reader
    elif fmt == "psins-mat":
        from sinsalign.formats.psins_mat import read_psins_mat as reader
    elif fmt == "ulog":
        from sinsalign.formats.ulog import read_ulog as reader
    elif fmt == "csv":
        from sinsalign.formats.csv_table import read_csv_record as reader
    else:
        raise InputError(f"unknown format {fmt!r}; use one of {', '.join(FORMATS)}")
    accepted = inspect.signature(reader).parameters
    for name in format_options:
        if name not in accepted or name in ("path", "options"):
            raise InputError(f"--{name.replace('_', '-')} does not apply to --format {fmt}")
    return reader(path, options, **format_options)
