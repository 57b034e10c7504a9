"""Building, silencing and trimming a JSBSim FGFDMExec (jsbsim >= 1.3 Python API).

One job: turn a :class:`~aircraft_scenarios.ScenarioSpec` into a trimmed ``FGFDMExec`` sitting
at its initial condition, and give fast access to its properties.

``FGFDMExec`` cannot be pickled: build it inside the worker that flies it.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import math
import os
import shutil
import tempfile
import xml.etree.ElementTree as ET
from typing import Iterator

import jsbsim

from aircraft_scenarios.spec import ScenarioSpec
from sinsalign.errors import InputError

__all__ = ["FlightError", "TrimError", "CollectingLogger", "quiet_jsbsim", "NodeCache",
           "build_fdm", "FT", "KTS"]

FT = 0.3048            # m per ft
KTS = 1852.0 / 3600.0  # m/s per knot


class FlightError(InputError):
    """JSBSim could not fly the scenario (model load, initial condition, trim, divergence,
    descent into the ground): bad input, a one-line message naming the scenario."""


class TrimError(FlightError):
    """JSBSim's trim failed: the aircraft is never flown untrimmed."""


class CollectingLogger(jsbsim.FGLogger):
    """JSBSim logger that prints nothing and keeps WARN-and-worse records for error messages."""

    def __init__(self) -> None:
        super().__init__()
        self.records: list[tuple[int, str]] = []
        self._level = 0
        self._parts: list[str] = []

    def set_level(self, level) -> None:  # noqa: D102 - FGLogger interface
        self._level = int(level)
        self._parts = []

    def file_location(self, filename: str, line: int) -> None:  # noqa: D102
        self._parts.append(f"{filename}:{line}: ")

    def message(self, message: str) -> None:  # noqa: D102
        self._parts.append(message)

    def format(self, format) -> None:  # noqa: D102, A002
        pass

    def flush(self) -> None:  # noqa: D102
        text = "".join(self._parts).strip()
        self._parts = []
        if text and self._level >= int(jsbsim.LogLevel.WARN):
            self.records.append((self._level, " ".join(text.split())))

    def last_errors(self, n: int = 3) -> str:
        """The last ``n`` warning/error records joined on one line."""
        return " | ".join(t for _, t in self.records[-n:])


@contextlib.contextmanager
def quiet_jsbsim() -> Iterator[CollectingLogger]:
    """Route JSBSim's messages (this thread) to a :class:`CollectingLogger`; restore after."""
    os.environ.setdefault("JSBSIM_DEBUG", "0")
    previous = jsbsim.get_logger()
    logger = CollectingLogger()
    jsbsim.set_logger(logger)
    try:
        yield logger
    finally:
        if previous is not None:
            jsbsim.set_logger(previous)


class NodeCache:
    """Cached property nodes of one FGFDMExec (avoids per-step string look-ups).

    ``get(path)`` returns the node's current value; ``node(path)`` the node itself, whose
    ``get_double_value()`` / ``set_double_value(x)`` are about 1.5x faster than ``fdm[path]``.
    """

    def __init__(self, fdm: jsbsim.FGFDMExec) -> None:
        self._pm = fdm.get_property_manager()
        self._nodes: dict[str, jsbsim.FGPropertyNode] = {}

    def node(self, path: str) -> jsbsim.FGPropertyNode:
        """The node at ``path``; KeyError (a testbed bug) when the aircraft has no such property."""
        n = self._nodes.get(path)
        if n is None:
            n = self._pm.get_node(path)
            if n is None:
                raise KeyError(f"JSBSim property {path!r} does not exist for this aircraft")
            self._nodes[path] = n
        return n

    def has(self, path: str) -> bool:
        """True when the property exists."""
        return self._pm.hasNode(path)

    def get(self, path: str) -> float:
        """Current value of ``path``."""
        return self.node(path).get_double_value()

    def set(self, path: str, value: float) -> None:
        """Set ``path`` to ``value``."""
        self.node(path).set_double_value(float(value))


@functools.lru_cache(maxsize=None)
def _socket_free_aircraft_root(aircraft: str) -> str | None:
    """Aircraft directory to load ``aircraft`` from without network inputs.

    Some bundled models (737, c172x) declare ``<input port=...>`` telnet/UDP servers that
    JSBSim opens in ``run_ic()``: a testbed must not listen on the network, and parallel runs
    would collide on the port. For those, the model directory is copied once per process to
    a temporary directory with the top-level ``<input>`` elements removed (the model itself
    is unchanged). Returns None when the bundled directory can be used as is.
    """
    root = os.path.join(jsbsim.get_default_root_dir(), "aircraft")
    xml_path = os.path.join(root, aircraft, aircraft + ".xml")
    tree = ET.parse(xml_path)
    inputs = [el for el in tree.getroot() if el.tag == "input"]
    if not inputs:
        return None
    tmp = tempfile.mkdtemp(prefix="sins-jsbsim-aircraft-")
    atexit.register(shutil.rmtree, tmp, True)
    shutil.copytree(os.path.join(root, aircraft), os.path.join(tmp, aircraft))
    for el in inputs:
        tree.getroot().remove(el)
    tree.write(os.path.join(tmp, aircraft, aircraft + ".xml"), xml_declaration=True,
               encoding="utf-8")
    return tmp


def _load_model(fdm: jsbsim.FGFDMExec, aircraft: str) -> bool:
    alt_root = _socket_free_aircraft_root(aircraft)
    if alt_root is None:
        return fdm.load_model(aircraft)
    base = jsbsim.get_default_root_dir()
    return fdm.load_model_with_paths(aircraft, alt_root, os.path.join(base, "engine"),
                                     os.path.join(base, "systems"))


def _wind_ned_fps(spec: ScenarioSpec) -> tuple[float, float]:
    """Steady wind (north, east) in ft/s; ``from_deg`` is where the wind blows from."""
    a = math.radians(spec.wind.from_deg)
    speed = spec.wind.speed_mps / FT
    return -speed * math.cos(a), -speed * math.sin(a)


def build_fdm(spec: ScenarioSpec, logger: CollectingLogger | None = None) -> jsbsim.FGFDMExec:
    """Load the aircraft, set the initial condition, start the engines and trim.

    Airborne manoeuvres: full trim (``simulation/do_simple_trim`` = 1) at ``alt_m`` above the
    ellipsoid, true airspeed ``speed_mps``, gear up. Ground manoeuvres: ground trim (= 2) with
    terrain elevation ``alt_m``, at rest, brakes on.

    Parameters
    ----------
    spec : ScenarioSpec
    logger : CollectingLogger, optional
        Where JSBSim messages went, used to make error messages specific.

    Returns
    -------
    jsbsim.FGFDMExec
        Trimmed, at sim time 0, step ``1 / spec.rate_hz``.

    Raises
    ------
    FlightError
        Model load failure.
    TrimError
        JSBSim's trim failed.
    """
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    fdm.disable_output()
    if not _load_model(fdm, spec.aircraft):
        detail = logger.last_errors() if logger else ""
        raise FlightError(f"scenario {spec.name!r}: JSBSim could not load aircraft "
                          f"{spec.aircraft!r} {detail}".strip())
    fdm.set_dt(spec.dt_s)

    wn, we = _wind_ned_fps(spec)
    fdm["ic/lat-geod-deg"] = spec.lat_deg
    fdm["ic/long-gc-deg"] = spec.lon_deg
    fdm["ic/psi-true-deg"] = spec.heading_deg
    fdm["ic/theta-deg"] = 0.0
    fdm["ic/phi-deg"] = 0.0
    fdm["atmosphere/wind-north-fps"] = wn
    fdm["atmosphere/wind-east-fps"] = we
    fdm["atmosphere/wind-down-fps"] = 0.0
    fdm["atmosphere/randomseed"] = spec.gusts.seed
    fdm["simulation/randomseed"] = spec.gusts.seed
    if spec.on_ground:
        fdm["ic/terrain-elevation-ft"] = spec.alt_m / FT
        fdm["ic/h-agl-ft"] = 1.0 / FT  # gear just above ground; the ground trim settles it
        fdm["ic/vg-fps"] = 0.0
        fdm["ic/vt-fps"] = 0.0
        fdm["gear/gear-cmd-norm"] = 1.0
        fdm["gear/gear-pos-norm"] = 1.0
    else:
        fdm["ic/terrain-elevation-ft"] = 0.0
        # ic/geod-alt-ft is read-only; ic/h-sl-ft is radius minus sea-level radius. Iterate
        # h-sl until the geodetic (ellipsoidal) height is alt_m (geodetic latitude is kept).
        target_ft = spec.alt_m / FT
        h_sl = target_ft
        for _ in range(6):
            fdm["ic/h-sl-ft"] = h_sl
            err = target_ft - fdm["ic/geod-alt-ft"]
            if abs(err) < 1e-7:
                break
            h_sl += err
        fdm["ic/vw-north-fps"] = wn
        fdm["ic/vw-east-fps"] = we
        fdm["ic/vt-fps"] = spec.speed_mps / FT
        fdm["ic/gamma-deg"] = 0.0
        fdm["gear/gear-cmd-norm"] = 0.0
        fdm["gear/gear-pos-norm"] = 0.0

    try:
        ok = fdm.run_ic()
    except jsbsim.BaseError as err:
        raise FlightError(f"scenario {spec.name!r}: JSBSim rejected the initial condition: "
                          f"{err}") from None
    if not ok:
        raise FlightError(f"scenario {spec.name!r}: JSBSim rejected the initial condition")

    fdm["propulsion/set-running"] = -1  # all engines running
    if fdm.get_property_manager().hasNode("fcs/mixture-cmd-norm"):
        fdm["fcs/mixture-cmd-norm"] = 1.0
    if fdm.get_property_manager().hasNode("propulsion/magneto_cmd"):
        fdm["propulsion/magneto_cmd"] = 3
    if spec.on_ground:
        for b in ("left", "right", "center"):
            fdm[f"fcs/{b}-brake-cmd-norm"] = 1.0
        fdm["fcs/throttle-cmd-norm"] = 0.0

    mode = 2 if spec.on_ground else 1
    try:
        fdm["simulation/do_simple_trim"] = mode
    except jsbsim.TrimFailureError:
        detail = logger.last_errors() if logger else ""
        kind = "ground" if spec.on_ground else "full"
        raise TrimError(
            f"scenario {spec.name!r}: JSBSim {kind} trim of {spec.aircraft} failed at "
            f"alt_m={spec.alt_m:g}, "
            f"speed_mps={spec.speed_mps:g}, lat_deg={spec.lat_deg:g} {detail}".strip()
        ) from None
    except jsbsim.BaseError as err:
        raise TrimError(f"scenario {spec.name!r}: JSBSim trim of {spec.aircraft} failed: "
                        f"{err}") from None
    return fdm
