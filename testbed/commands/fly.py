"""``sins-testbed fly``: fly a scenario, synthesise its IMU data, write the run directory.

:func:`fly_scenario` is the command's orchestrator: load the scenario, apply the
overrides, :func:`run_fly`. :func:`run_fly` flies it
(:func:`testbed.flight.simulate.fly_truth`), synthesises truths, IMUs and master INS
(:func:`testbed.synth.run.synthesize_run`) and writes the run directory
(:mod:`testbed.commands.run_dir`): ``truth_master.parquet``, ``truth_slave.parquet``,
``imu_master.parquet``, ``imu_slave.parquet``, ``nav_master.parquet``, ``manifest.json`` and
the picture ``flight.png``. Formats: docs/conventions.md.

The command uses both of a machine's cores: a forked child flies JSBSim while this process
imports the synthesis (about as long: pandas, scipy), then imports matplotlib while this
process synthesises, and draws the picture while this process writes the tables. This
module therefore imports only the standard library at the top; the heavy imports come after
the fork.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import time
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from pathlib import Path

from sinsalign.errors import InputError

__all__ = ["BUS_NAV_FILE", "RUN_FILES", "check_out_dir", "fly_scenario", "run_fly"]

#: Files of a fly run directory.
RUN_FILES = ("truth_master.parquet", "truth_slave.parquet", "imu_master.parquet",
             "imu_slave.parquet", "nav_master.parquet", "manifest.json", "flight.png")
#: The master navigation as the bus delivers it (receive stamps), written when the scenario
#: has ``[master] bus_rate_hz``.
BUS_NAV_FILE = "nav_master_bus.parquet"


def check_out_dir(out_dir, overwrite):
    """``out_dir`` as a Path; InputError unless it is new, empty, or ``overwrite``."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError(f"out_dir: {out} exists and is not a directory")
    if out.is_dir() and any(out.iterdir()) and not overwrite:
        raise InputError(f"out_dir: {out} exists and is not empty (use overwrite)")
    return out


@contextmanager
def _child():
    """A forked child process (an executor of one), or None where ``fork`` is not available
    or this process may not have children (a daemonic multiprocessing worker).

    The child ignores Ctrl-C (the parent gets it, not an idle child printing a traceback)
    and is killed when the block ends by an exception, so neither an interrupted nor a
    failed run waits for a flight or a picture nobody will use. An exception raised in the
    child is raised again, its traceback attached, by the future's ``result()``.
    """
    if ("fork" not in multiprocessing.get_all_start_methods()
            or multiprocessing.current_process().daemon):
        yield None
        return
    pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork"),
                               initializer=signal.signal,
                               initargs=(signal.SIGINT, signal.SIG_IGN))
    try:
        pid = pool.submit(os.getpid).result()       # forks now
        try:
            yield pool
        except BaseException:
            os.kill(pid, signal.SIGKILL)
            raise
    finally:
        pool.shutdown()                             # joins the child: no zombie


def _fly(spec):
    # The child's flight: JSBSim and its pilots are imported here, not in the parent.
    from testbed.flight.simulate import fly_truth

    return fly_truth(spec)


def _import_picture():
    # The picture's imports, made in the child while the parent synthesises.
    from matplotlib.backends import backend_agg  # noqa: F401
    from matplotlib import figure  # noqa: F401
    from testbed.commands import flight_picture  # noqa: F401


def run_fly(spec, out_dir, *, overwrite=False, progress=None):
    """Fly a scenario and write its run directory (docs/cli.md).

    Parameters
    ----------
    spec : aircraft_scenarios.ScenarioSpec
    out_dir : str or Path
        Run directory to create (must not exist or be empty unless ``overwrite``).
    overwrite : bool
        Replace an existing directory.
    progress : callable, optional
        Passed to :func:`testbed.flight.simulate.fly_truth`; the flight is then flown in
        this process.

    Returns
    -------
    dict
        Summary: sizes, rates, flexure RMS, master INS end errors, wall times [s] (the
        flight's includes this process's imports, made while the child flies).
    """
    check_out_dir(out_dir, overwrite)
    w0 = time.perf_counter()
    with _child() as child:
        flying = child.submit(_fly, spec) if child is not None and progress is None else None
        if child is not None:
            child.submit(_import_picture)        # after the flight, during the synthesis
        from testbed.commands.run_dir import run_manifest, run_summary, run_tables, write_run
        from testbed.synth.run import check_master_vibration, synthesize_run

        check_master_vibration(spec)
        if flying is not None:
            flight = flying.result()
        else:
            from testbed.flight.simulate import fly_truth

            flight = fly_truth(spec, progress=progress)
        w1 = time.perf_counter()
        p = synthesize_run(spec, flight)
        w2 = time.perf_counter()
        out = write_run(run_tables(p), run_manifest(spec, p, flight.attrs), out_dir,
                        overwrite, pictures=child)
        w3 = time.perf_counter()
    walls = {"flight": w1 - w0, "synthesis": w2 - w1, "write": w3 - w2, "total": w3 - w0}
    return run_summary(spec, p, out, walls)


def fly_scenario(scenario, overrides, out_dir, *, overwrite=False):
    """``sins-testbed fly``: load ``scenario`` (file or built-in name), apply ``overrides``
    (``KEY=VALUE`` strings), fly it and write its run directory; returns the summary."""
    from aircraft_scenarios import apply_overrides, load_scenario

    return run_fly(apply_overrides(load_scenario(scenario), list(overrides)), out_dir,
                   overwrite=overwrite)
