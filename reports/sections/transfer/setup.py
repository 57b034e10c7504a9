"""The Setup section of a transfer campaign: what was flown, with which sensors and filter."""

from __future__ import annotations

import json

import pandas as pd

from reports import figures
from reports.document import Figure, Section, Table
from reports.sections.transfer.common import list_text, run_info, value_text
from sinsalign.units import MRAD
from testbed.campaigns.kinds.transfer import OWN
from testbed.campaigns.storage import MU_AXES

__all__ = ["lever_arm", "scenario_text", "setup_section"]


def lever_arm(data, g):
    """The master-to-slave lever arm [m] the runs of ``g`` flew (the scenario's own when the
    parameter is ``"scenario"``); runs stored before it was recorded give the parameter."""
    return run_info(data, g).get("lever_arm_m") or json.loads(g["lever_arm_m"].iloc[0])


def _lever_arm_text(data, ok):
    arms = {name: list_text(lever_arm(data, g), " m")
            for name, g in ok.groupby("scenario", sort=False)}
    if len(set(arms.values())) == 1:
        return next(iter(arms.values()))
    return "; ".join(f"{name}: {arm}" for name, arm in arms.items())


def scenario_text(info):
    """What a run flew, in words, from the parameters it ran with (the run's ``info``).

    The built-in scenario's own description is not used: a campaign may override its wing
    rock, record length, lever arm, flexure or vibration, and the description would then
    tell of another flight.
    """
    sc = info["scenario"]
    flown = (", then ".join(info.get("phases", []))
             or f"{sc['manoeuvre']} for {sc['duration_s']:g} s")
    return f"{sc['aircraft']}, {flown}, {sc['speed_mps']:g} m/s, {sc['alt_m']:g} m"


def _scenario_rows(data, ok):
    return [(f"scenario {name}", scenario_text(run_info(data, g)))
            for name, g in ok.groupby("scenario", sort=False)]


def _setup_table(data, ok):
    first, info = ok.iloc[0], run_info(data, ok)
    uniq = lambda c: list_text(sorted(pd.unique(ok[c])))  # noqa: E731
    rows = _scenario_rows(data, ok) + [
        ("record length", uniq("duration_s") + " s"),
        ("IMU rates", f"master {info['scenario']['rate_hz']:g} Hz, slave "
                      f"{info['slave_rate_hz']:g} Hz"),
        ("master / slave IMU grade", f"{uniq('master_grade')} / {uniq('slave_grade')}"),
        ("lever arm master → slave (x right, y forward, z up)", _lever_arm_text(data, ok)),
        ("true mounting misalignment μ [x, y, z]", list_text(json.loads(first["mu_arcmin"]),
                                                              " arcmin")),
        ("prior σ of μ", uniq("sigma_mu0_arcmin") + " arcmin"),
        ("matching schemes", uniq("scheme")),
        ("filter period", uniq("filter_period_s") + " s"),
        ("measurement window", uniq("measurement")),
        ("flexure handling in the filter", uniq("flexure_handling")),
        ("filter states", f"{info['n_states']} ({info['model']} model, slave sensor errors "
                          f"{info['sensor_errors']})"),
        ("Monte-Carlo seeds per configuration", str(data.spec["seeds"])),
        ("campaign seed", str(data.spec["seed"])),
    ]
    return Table("Setup", pd.DataFrame(rows, columns=["item", "value"]))


def _levels(ok, factor):
    """(label, runs) per level of a preset factor; the scenario's own level per scenario."""
    for level, g in ok.groupby(factor, sort=False):
        if level == OWN:
            for name, h in g.groupby("scenario", sort=False):
                yield f"{name}'s own", h
        else:
            yield level, g


def _preset_tables(data, ok):
    flex, vib = [], []
    for level, g in _levels(ok, "flexure"):
        f = run_info(data, g)["flexure"]
        rms = [g[f"theta_flex_rms_{a}_arcmin"].mean() for a in MU_AXES]
        flex.append((level, list_text(f["sigma_arcmin"]), list_text(f["tau_s"]),
                     list_text([b / MRAD for b in f["bending_rad_per_g"]]), list_text(
                         [float(f"{r:.3g}") for r in rms])))
    for level, g in _levels(ok, "vibration"):
        v = run_info(data, g)["vibration"]
        modes = "; ".join(f"{m['freq_hz']:g} Hz: {m['accel_amplitude_mps2']:g} m/s², "
                          f"{m['angular_amplitude_arcsec']:g} arcsec" for m in v["modes"])
        vib.append((level, modes or "none", f"{v['broadband_accel_rms_mps2']:g}",
                    f"{v['broadband_gyro_rms_dps']:g}"))
    return [Table("Flexure levels (per master-body axis x, y, z)", pd.DataFrame(flex, columns=[
                "level", "dynamic σ [arcmin]", "τ [s]", "bending [mrad/g]",
                "flown θ RMS [arcmin] (mean over runs)"])),
            Table("Vibration levels", pd.DataFrame(vib, columns=[
                "level", "modes (linear, angular amplitude)", "broadband accel RMS [m/s²]",
                "broadband gyro RMS [deg/s]"]))]


def _flight_figures(data, ok):
    out = []
    for name, g in ok.groupby("scenario", sort=False):
        row = g.sort_values("seed_index").iloc[0]
        table = data.table(row["run_id"], "flight")
        out.append(Figure(f"Flight: {name}", figures.flight(table),
            f"{scenario_text(run_info(data, g))}. JSBSim flight of the master IMU; flexure angle of the run {row['run_id']} "
            f"({value_text('flexure', row['flexure'])}, {value_text('vibration', row['vibration'])}"
            "), including the angular vibration."))
    return out


def setup_section(data, ok):
    """Setup: the scenarios, sensors, presets and filter of the campaign, and its flights."""
    return Section("Setup", [f"{len(ok)} successful runs of {ok['configuration'].nunique()} "
                             "configurations. Seed i of every configuration draws the same "
                             "instruments and noise (paired comparisons); every run of a "
                             "scenario flies the same JSBSim flight."],
                   [_setup_table(data, ok), *_preset_tables(data, ok),
                    *_flight_figures(data, ok)])
