"""`sins-testbed allan`: noise identification of a static IMU record by the Allan deviation.

Writes, in the output directory: ``allan.parquet`` (cluster time, the Allan deviation of
each axis and its 95 % interval), ``allan.png`` (log-log, with the fitted terms drawn),
``grade.toml`` (a grade every filter takes as ``--grade FILE.toml``), ``summary.json``
(the coefficients with their intervals, or why a term is not identifiable) and
``manifest.json``. Method and units: docs/noise.md.
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path

import numpy as np
import pandas as pd

from sinsalign.io import read_imu, write_json, write_table
from sinsalign.sensors import get_grade
from sinsalign.sensors.allan import SERIES, imu_allan
from sinsalign.sensors.grade_file import write_grade
from sinsalign.sensors.noise_fit import TERMS
from sinsalign.sensors.noise_grade import fit_curves, grade_from_noise, noise_table
from sinsalign.units import DPH, UG

from testbed.manifest import write_manifest

#: Unit of the table's and the picture's curves: sensor -> (name suffix, factor from SI).
CURVE_UNITS = {"gyro": ("rad_s", 1.0), "accel": ("mps2", 1.0)}
#: Units of the picture: sensor -> (label, factor from SI).
PLOT_UNITS = {"gyro": ("deg/h", 1.0 / DPH), "accel": ("µg", 1.0 / UG)}


def allan_frame(curves):
    """The curves as one table: ``tau_s``, ``dof`` and per series its adev, lo and hi (SI)."""
    first = curves[SERIES[0]]
    data = {"tau_s": first.tau_s, "dof": first.dof}
    for name in SERIES:
        c = curves[name]
        suffix = CURVE_UNITS[name.split("_")[0]][0]
        data[f"{name}_adev_{suffix}"] = c.adev
        data[f"{name}_lo_{suffix}"] = c.lo
        data[f"{name}_hi_{suffix}"] = c.hi
    return pd.DataFrame(data)


def plot_allan(curves, fits, png_path, title):
    """Log-log Allan deviation of each axis with its 95 % band and the fitted terms' lines."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.5, 8.0))
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 1)
    for ax, sensor in zip(axes, ("gyro", "accel")):
        label, factor = PLOT_UNITS[sensor]
        for k, name in enumerate(s for s in SERIES if s.startswith(sensor)):
            c, fit = curves[name], fits[name]
            colour = f"C{k}"
            ax.fill_between(c.tau_s, c.lo * factor, c.hi * factor, color=colour, alpha=0.2, lw=0)
            ax.loglog(c.tau_s, c.adev * factor, color=colour, lw=1.2, label=name)
            ax.loglog(c.tau_s, np.sqrt(fit.variance(c.tau_s)) * factor, color=colour, lw=0.8,
                      ls=":")
            for term, shape in TERMS.items():
                coef = fit.coefficients[term]
                if coef.identified:
                    ax.loglog(c.tau_s, np.sqrt(fit.variance(c.tau_s, (term,))) * factor,
                              color=colour, lw=0.7, ls="--")
                    # Where the coefficient was read: its term's deviation there.
                    tau = np.array([coef.tau_s])
                    ax.loglog(tau, coef.value * np.sqrt(shape(tau)) * factor, "o",
                              color=colour, ms=4)
        ax.set(xlabel="cluster time τ [s]", ylabel=f"Allan deviation [{label}]",
               title=f"{sensor}: measured (band: 95 %), fitted (dotted), terms (dashed; "
                     f"o: read there)")
        ax.title.set_fontsize(9)
        lo = min(np.min(curves[s].lo[curves[s].lo > 0]) for s in SERIES if s.startswith(sensor))
        hi = max(np.max(curves[s].hi) for s in SERIES if s.startswith(sensor))
        ax.set_ylim(lo * factor / 2.0, hi * factor * 2.0)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.subplots_adjust(left=0.13, right=0.97, bottom=0.07, top=0.93, hspace=0.35)
    fig.savefig(png_path, dpi=90)


def run_allan(imu_path, out_dir, base_grade="tactical"):
    """Identify the noise of the static record ``imu_path``; write the files of the module notes.

    Parameters
    ----------
    imu_path : str or Path
        An IMU file (format: docs/conventions.md).
    out_dir : str or Path
        Output directory (created).
    base_grade : str
        Preset (or grade file) the grade takes what the record cannot give from.

    Returns
    -------
    dict
        The summary (also ``out_dir/summary.json``).
    """
    base = get_grade(base_grade)
    imu = read_imu(imu_path)
    curves = imu_allan(imu, what=f"IMU file {imu_path}")
    fits = fit_curves(curves)
    duration = curves[SERIES[0]].duration_s
    grade, sources = grade_from_noise(fits, curves, base, name=f"allan {Path(imu_path).name}")

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_table(allan_frame(curves), out / "allan.parquet")
    plot_allan(curves, fits, out / "allan.png",
               f"Allan deviation of {Path(imu_path).name} ({duration:.6g} s)")
    write_grade(grade, out / "grade.toml", comments=sources, header=(
        f"IMU grade identified by `sins-testbed allan` from {Path(imu_path).name} "
        f"({duration:.6g} s, {len(imu)} samples).",
        "Use it as --grade FILE.toml. Noise fields: the largest axis; docs/noise.md."))
    summary = {"imu": str(imu_path), "duration_s": duration, "n_samples": len(imu),
               "dt_s": duration / len(imu), "base_grade": base.name,
               "noise": noise_table(fits), "grade": str(out / "grade.toml"),
               "grade_fields": asdict(grade)}
    write_manifest(out, command="allan", inputs={"imu": str(imu_path),
                                                 "base_grade": base_grade})
    write_json(summary, out / "summary.json")
    return summary


def summary_lines(summary):
    """One line per coefficient, its three axes: value [95 % interval], or why there is none."""
    lines = []
    for sensor in ("gyro", "accel"):
        rows = {axis: summary["noise"][f"{sensor}_{axis}"] for axis in "xyz"}
        for key in rows["x"]:
            cells = [rows[axis][key] for axis in "xyz"]
            if all(c["value"] is None for c in cells):
                bounds = ", ".join(f"{axis} {c['hi']:.3g}" for axis, c in zip("xyz", cells))
                text = f"{cells[0]['note']} (95 % upper bounds {bounds})"
            else:
                text = "   ".join(
                    f"{axis} {c['value']:.4g} [{c['lo']:.4g}, {c['hi']:.4g}]"
                    if c["value"] is not None else f"{axis} not identifiable (< {c['hi']:.3g})"
                    for axis, c in zip("xyz", cells))
            lines.append(f"{sensor:5s} {key:21s} {text}")
    return lines
