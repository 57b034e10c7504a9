"""Loading scenarios: TOML files, the built-in scenarios, ``--set`` overrides, one-line errors.

Every failure raises :class:`~aircraft_scenarios.spec.ScenarioError` with a one-line message
naming the offending field (``wing_rock.frequency_hz: ...``) or the file.
"""

from __future__ import annotations

import copy
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from aircraft_scenarios.spec import ScenarioError, ScenarioSpec

__all__ = ["load_scenario", "apply_overrides", "list_builtin", "builtin_path",
           "format_validation_error"]


def format_validation_error(err: ValidationError) -> str:
    """One line ``field: problem; field: problem`` from a pydantic error (dotted field names)."""
    parts = []
    for e in err.errors():
        loc = ".".join(str(p) for p in e["loc"])
        msg = e["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        elif e["type"] == "missing":
            if e["loc"] and isinstance(e["loc"][-1], int):
                msg = "expected 3 values [x, y, z]"
                loc = ".".join(str(p) for p in e["loc"][:-1])
            else:
                msg = "missing required key"
        if loc and (msg.startswith(loc + ".") or msg.startswith(loc + ":")):
            loc = ""  # the message already names the field
        parts.append(f"{loc}: {msg}" if loc else msg)
    return "; ".join(parts)


def _validate(data: dict, source: str) -> ScenarioSpec:
    try:
        return ScenarioSpec.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(f"scenario {source}: {format_validation_error(err)}") from None


def builtin_path(name: str) -> Path | None:
    """Path of the built-in scenario file ``name`` (without ``.toml``), or None."""
    res = resources.files("aircraft_scenarios").joinpath("builtin", f"{name}.toml")
    return Path(str(res)) if res.is_file() else None


def _builtin_files() -> list[Path]:
    """The built-in scenario files, sorted by name."""
    folder = resources.files("aircraft_scenarios").joinpath("builtin")
    return [Path(str(p)) for p in sorted(folder.iterdir(), key=lambda p: p.name)
            if p.name.endswith(".toml")]


def list_builtin() -> list[dict[str, str]]:
    """Built-in scenarios.

    Returns
    -------
    list of dict
        One dict per scenario, sorted by name, with keys ``name``, ``aircraft``,
        ``manoeuvre``, ``description``.
    """
    out = []
    for path in _builtin_files():
        spec = load_scenario(path)
        out.append({"name": path.stem, "aircraft": spec.aircraft,
                    "manoeuvre": spec.manoeuvre, "description": spec.description})
    return out


def load_scenario(source: str | Path) -> ScenarioSpec:
    """Load a scenario from a TOML file or a built-in name.

    Parameters
    ----------
    source : str or Path
        A path to a ``.toml`` file, or the name of a built-in scenario (see
        :func:`list_builtin`).

    Returns
    -------
    ScenarioSpec

    Raises
    ------
    ScenarioError
        Unknown name, unreadable file, malformed TOML, or an invalid value (the message names
        the field).
    """
    path = Path(source)
    if not path.is_file():
        found = builtin_path(str(source)) if isinstance(source, str) else None
        if found is None:
            names = ", ".join(p.stem for p in _builtin_files())
            raise ScenarioError(f"scenario: {str(source)!r} is neither a file nor a built-in "
                                f"scenario ({names})")
        path = found
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ScenarioError(f"scenario {path}: cannot read: {err.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"scenario {path}: malformed TOML: {err}") from None
    return _validate(data, str(path))


def _parse_value(text: str) -> Any:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text  # a bare word: treat as a string (validation decides)


def apply_overrides(spec: ScenarioSpec, overrides: list[str] | tuple[str, ...]) -> ScenarioSpec:
    """Return a copy of ``spec`` with ``key=value`` overrides applied (the CLI's ``--set``).

    Parameters
    ----------
    spec : ScenarioSpec
    overrides : sequence of str
        ``"dotted.key=value"``; the value is a TOML literal (``3``, ``0.2``, ``true``,
        ``"text"``, ``[5.0, 0.0, 0.0]``); a bare word is taken as a string. List items are
        addressed by index (``taxi.turns.0.delta_deg=45``).

    Returns
    -------
    ScenarioSpec
        The re-validated scenario.

    Raises
    ------
    ScenarioError
        Malformed override, unknown key (named), or an invalid resulting value.
    """
    data = copy.deepcopy(spec.model_dump(mode="python"))
    data = _to_plain(data)
    for item in overrides:
        if "=" not in item:
            raise ScenarioError(f"--set {item!r}: expected key=value")
        key, _, raw = item.partition("=")
        key = key.strip()
        parts = key.split(".")
        if not key or any(not p for p in parts):
            raise ScenarioError(f"--set {item!r}: empty key")
        node: Any = data
        for depth, part in enumerate(parts):
            last = depth == len(parts) - 1
            where = ".".join(parts[:depth + 1])
            if isinstance(node, dict):
                if part not in node:
                    raise ScenarioError(f"{where}: unknown key (valid here: "
                                        f"{', '.join(sorted(node))})")
                if last:
                    value = _parse_value(raw.strip())
                    if isinstance(node[part], str) and not isinstance(value, str):
                        value = raw.strip()
                    node[part] = value
                else:
                    node = node[part]
            elif isinstance(node, list):
                if not part.isdigit() or int(part) >= len(node):
                    raise ScenarioError(f"{where}: unknown key (list index out of range)")
                if last:
                    node[int(part)] = _parse_value(raw.strip())
                else:
                    node = node[int(part)]
            else:
                raise ScenarioError(f"{where}: unknown key")
    return _validate(data, f"{spec.name!r} with overrides")


def _to_plain(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _to_plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_to_plain(v) for v in obj]
    return obj
