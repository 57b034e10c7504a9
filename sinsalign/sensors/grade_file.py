"""IMU grade files: an :class:`sinsalign.sensors.ImuGrade` as TOML, for ``--grade FILE.toml``.

Public names
------------
read_grade
    A grade file as an ImuGrade (validated).
write_grade
    An ImuGrade as a grade file, each field with an optional comment.

Notes
-----
The file is flat: one key per :class:`ImuGrade` field, named as the field with its unit
(``arw_deg_rth = 0.1``). ``name`` is optional (default: the file's stem). A key
``base = "tactical"`` takes every field the file leaves out from that preset; without it
every field must be given. The format: docs/noise.md.
"""

from __future__ import annotations

import tomllib
from dataclasses import asdict, fields
from pathlib import Path

from sinsalign.errors import InputError
from sinsalign.sensors.grades import GRADES, ImuGrade
from sinsalign.io import atomic_path

#: The numeric fields of a grade, in the dataclass's order.
NUMERIC_FIELDS = tuple(f.name for f in fields(ImuGrade) if f.name != "name")


def read_grade(path):
    """The grade in the TOML file ``path``.

    Parameters
    ----------
    path : str or Path
        A ``.toml`` grade file (format: this module's notes).

    Returns
    -------
    ImuGrade

    Raises
    ------
    InputError
        A missing or unreadable file, an unknown or missing key, a value that is not a
        finite number >= 0; the message names the file and the key.
    """
    path = Path(path)
    what = f"grade file {path}"
    if not path.is_file():
        raise InputError(f"{what} does not exist")
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{what} is not valid TOML: {str(exc).splitlines()[0]}") from None
    unknown = sorted(set(data) - set(NUMERIC_FIELDS) - {"name", "base"})
    if unknown:
        raise InputError(f"{what}: unknown key(s) {', '.join(unknown)}")
    values = {}
    if "base" in data:
        if data["base"] not in GRADES:
            raise InputError(f"{what}: base must be one of {', '.join(map(repr, GRADES))}, "
                             f"got {data['base']!r}")
        values = asdict(GRADES[data["base"]])
    missing = [k for k in NUMERIC_FIELDS if k not in data and k not in values]
    if missing:
        raise InputError(f"{what} lacks {', '.join(missing)} (or give base = \"tactical\" etc. "
                         f"for the fields it leaves out)")
    for key in NUMERIC_FIELDS:
        if key in data:
            value = data[key]
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise InputError(f"{what}: {key} must be a number, got {value!r}")
            values[key] = float(value)
    values["name"] = str(data.get("name", path.stem))
    try:
        return ImuGrade(**values)
    except ValueError as exc:
        raise InputError(f"{what}: {exc}") from None


def _toml_number(value):
    # repr is the shortest text that reads back to the same float, with the point or
    # exponent TOML wants of a float (ImuGrade's values are finite).
    return repr(float(value))


def write_grade(grade, path, comments=None, header=()):
    """Write ``grade`` to ``path`` as a grade file that :func:`read_grade` reads back exactly.

    Parameters
    ----------
    grade : ImuGrade
    path : str or Path
    comments : dict, optional
        Field name -> one-line comment written above the key (where the value came from).
    header : sequence of str
        Comment lines at the top of the file.

    Returns
    -------
    Path
    """
    comments = comments or {}
    lines = [f"# {line}" for line in header]
    lines.append(f"name = {_toml_string(grade.name)}")
    for key in NUMERIC_FIELDS:
        if key in comments:
            lines.append(f"# {comments[key]}")
        lines.append(f"{key} = {_toml_number(getattr(grade, key))}")
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    return Path(path)


def _toml_string(text):
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'
