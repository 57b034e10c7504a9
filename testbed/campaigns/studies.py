"""Built-in studies: named sets of campaigns, each followed by a report.

A study directory ``DIR`` holds ``study.json``, one campaign directory per
campaign (``DIR/<campaign name>/``, see :mod:`testbed.campaigns.runner`) and the report
(``DIR/report.html``, ``DIR/report.pdf``). ``study all`` puts each study in
``DIR/<study name>/``. Rerunning a study resumes its campaigns.

Studies are registered in :data:`STUDIES`: ``static`` (course notes 7.2) and the
transfer-alignment studies of course notes 7.4 -- ``matching`` (7.4.2),
``motion`` (7.4.3), ``vibration`` (7.4.4), ``filter-period`` (7.4.5) and
``flexure`` (7.4.6) -- each a campaign of the ``transfer`` run kind, on the 737's
wing. The matching study also flies the fighter: the A-4 with the slave on its wing
pylon, the scenario's own lever arm, flexure and vibration (:data:`FIGHTER_PYLON`). Every
transfer study has a quick size (60 s flights, a few seeds -- the fighter's 2 and its
wing rock only --, about a minute on two cores) and a full size (120 s flights, 20-30 seeds).
``master-error`` checks the filter's sigma on 600 s records against the master INS's own
slowly varying errors (2 seeds quick, 50 full).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from sinsalign.errors import InputError
from sinsalign.io import write_json
from testbed.campaigns.kinds.transfer import OWN
from testbed.campaigns.runner import run_campaign
from testbed.campaigns.spec import parse_campaign
from testbed.campaigns.storage import STUDIES_FILE, STUDY_FILE
from testbed.manifest import provenance


@dataclass(frozen=True)
class Study:
    """A built-in study.

    Attributes
    ----------
    name, title : str
    campaigns : callable
        ``campaigns(quick) -> list of Campaign``; ``quick`` gives a size that
        runs in about a minute or two on two cores.
    """

    name: str
    title: str
    campaigns: Callable


def static_campaigns(quick):
    """Course notes 7.2: coarse vs parameter identification vs Kalman, the physical
    limit, two-position and forward-backward alignment, and the observability behind them."""
    seeds, duration_s = (4, 300.0) if quick else (20, 600.0)
    monte_carlo = parse_campaign({
        "name": "static-alignment",
        "kind": "static",
        "description": "static-base self-alignment, Monte-Carlo over instruments and noise",
        "seed": 7201,
        "seeds": seeds,
        "fixed": {"duration_s": duration_s, "lat_deg": 34.0, "lon_deg": 108.0, "h_m": 400.0,
                  "attitude_deg": [1.0, -2.0, 30.0], "conv_tol_arcmin": [0.1, 0.1, 2.0]},
        "grid": [
            {"method": ["coarse", "pi", "kf"], "grade": ["navigation", "tactical"]},
            {"method": ["kf"], "passes": [3]},
            {"method": ["kf"], "two_position": [True], "passes": [1, 3]},
            {"method": ["coarse", "pi", "kf"], "sway": [True]},
        ],
    }, "study static")
    observability = parse_campaign({
        "name": "static-observability",
        "kind": "observability",
        "description": "rank and degrees of observability, static vs two-position",
        "fixed": {"duration_s": duration_s, "lat_deg": 34.0, "attitude_deg": [1.0, -2.0, 30.0]},
        "grid": {"case": ["static", "two-position"]},
    }, "study static")
    return [monte_carlo, observability]


# --- transfer alignment (course notes 7.4) ----------------------------------------------

#: Key schemes of the motion, vibration and filter-period studies.
KEY_SCHEMES = ("velocity", "attitude", "velocity+attitude", "angular-rate")
#: Faster wing rock of the filter-period study: the 737's roll bandwidth is 0.4 Hz, and
#: half its period (1.25 s) is a filter period the filter accepts (at most 2 s).
BEAT_ROCK_HZ, BEAT_ROCK_DEG = 0.4, 10.0


def _size(quick, quick_seeds=4, full_seeds=20):
    """(seeds, flight duration [s]) of a transfer study."""
    return (quick_seeds, 60.0) if quick else (full_seeds, 120.0)


def _transfer_campaign(name, description, seed, quick, grid, fixed=None, seeds=(4, 20)):
    n, duration_s = _size(quick, *seeds)
    return parse_campaign({"name": name, "kind": "transfer", "description": description,
                           "seed": seed, "seeds": n,
                           "fixed": {"duration_s": duration_s, **(fixed or {})},
                           "grid": grid}, f"study {name}")


#: The fighter platform: the A-4's built-ins with the scenario's own pylon (lever arm,
#: flexure and, as the reference level, vibration) instead of the 737-wing presets.
FIGHTER_PYLON = {"lever_arm_m": OWN, "flexure": OWN}
#: Vibration levels on the fighter: its pylon's own (the reports' reference), none, and the
#: 737 wing's strong preset (about twice the pylon's).
FIGHTER_VIBRATION = [OWN, "none", "strong"]


def _fighter_matching(quick, schemes):
    """The fighter's matching campaign: every scheme x vibration on its wing rock; at full
    size also every scheme on its S-turns, whose 2 g banks bend the pylon by several
    arcmin (quick: wing rock only, 2 seeds, to keep ``study all --quick`` short)."""
    grid = [{"scenario": ["fighter-wing-rock"], "scheme": schemes,
             "vibration": FIGHTER_VIBRATION}]
    if not quick:
        grid.append({"scenario": ["fighter-s-turn"], "scheme": schemes,
                     "vibration": [OWN]})
    return _transfer_campaign(
        "matching-fighter", "every matching scheme on the A-4 fighter's wing rock, slave on "
        "its wing pylon, three vibration levels" + ("" if quick else "; and on its S-turns"),
        7421, quick, grid, FIGHTER_PYLON, seeds=(2, 20))


def matching_campaigns(quick):
    """7.4.2: every matching scheme on the wing-rock flight, without, with nominal and
    with strong vibration (the notes' vibration-sensitivity claims): on the 737's wing and
    on the fighter's pylon (:func:`_fighter_matching`)."""
    from sinsalign.transfer import SCHEMES

    return [_transfer_campaign(
        "matching", "every matching scheme, wing rock, three vibration levels", 7420, quick,
        {"scheme": list(SCHEMES), "vibration": ["none", "nominal", "strong"]},
        {"scenario": "wing-rock"}, seeds=(4, 30)),
        _fighter_matching(quick, list(SCHEMES))]


#: The motion study's sweeps (quick, full): wing-rock amplitude [deg] at
#: :data:`MOTION_ROCK` 's frequency, frequency [Hz] at 10 deg, S-turn bank [deg] and half
#: period [s] at :data:`MOTION_S_TURN` 's other value. The 737's envelope bounds them: roll
#: rate 2 pi f A <= 30 deg/s (20 deg at 0.2 Hz: 25 deg/s; 10 deg at 0.4 Hz, its roll
#: bandwidth: 25 deg/s), bank <= 45 deg (1.41 g steady, inside its 2 g), and 5 s at bank
#: after each 10 deg/s roll reversal (half period >= 2 bank / 10 deg/s + 5 s).
MOTION_SWEEPS = {
    "wing_rock_deg": ([5.0, 10.0, 20.0], [2.5, 5.0, 10.0, 15.0, 20.0]),
    "wing_rock_hz": ([0.1, 0.2, 0.4], [0.05, 0.1, 0.2, 0.3, 0.4]),
    "s_turn_bank_deg": ([15.0, 30.0, 45.0], [10.0, 15.0, 20.0, 30.0, 45.0]),
    "s_turn_half_period_s": ([15.0, 30.0, 60.0], [12.0, 15.0, 20.0, 30.0, 60.0]),
}
#: The reference wing rock and S-turns (the built-ins' own values), flown with every key
#: scheme; the frequency sweep rocks at 10 deg.
MOTION_ROCK = {"wing_rock_deg": 20.0, "wing_rock_hz": 0.2}
MOTION_ROCK_SWEEP_DEG = 10.0
MOTION_S_TURN = {"s_turn_bank_deg": 30.0, "s_turn_half_period_s": 30.0}
#: The scheme of the motion study's parameter sweeps.
MOTION_SCHEME = "velocity+attitude"


def motion_campaigns(quick):
    """7.4.3: which motion makes mu observable, and how fast. The parameter sweeps of
    :data:`MOTION_SWEEPS` with :data:`MOTION_SCHEME`; level flight and taxi as references;
    the key schemes on level flight, taxi and the reference wing rock and S-turns (quick:
    3 values per parameter, the key schemes but angular rate, whose observability is that
    of attitude matching, 4 seeds; full: 5 values, every key scheme, 20 seeds)."""
    sweep = {k: v[0 if quick else 1] for k, v in MOTION_SWEEPS.items()}
    schemes = list(KEY_SCHEMES[:3] if quick else KEY_SCHEMES)
    one = lambda value: [value]  # noqa: E731
    rock, turns = ({k: one(v) for k, v in d.items()} for d in (MOTION_ROCK, MOTION_S_TURN))
    # Each flight's runs follow each other (the references first: their points with the
    # sweep's scheme are the same points), so a worker reuses its cached JSBSim flight.
    grid = [
        {"scenario": ["wing-rock"], **rock, "scheme": schemes},
        {"scenario": ["wing-rock"], "wing_rock_hz": rock["wing_rock_hz"],
         "wing_rock_deg": sweep["wing_rock_deg"], "scheme": [MOTION_SCHEME]},
        {"scenario": ["wing-rock"], "wing_rock_deg": [MOTION_ROCK_SWEEP_DEG],
         "wing_rock_hz": sweep["wing_rock_hz"], "scheme": [MOTION_SCHEME]},
        {"scenario": ["s-turn"], **turns, "scheme": schemes},
        {"scenario": ["s-turn"], "s_turn_half_period_s": turns["s_turn_half_period_s"],
         "s_turn_bank_deg": sweep["s_turn_bank_deg"], "scheme": [MOTION_SCHEME]},
        {"scenario": ["s-turn"], "s_turn_bank_deg": turns["s_turn_bank_deg"],
         "s_turn_half_period_s": sweep["s_turn_half_period_s"], "scheme": [MOTION_SCHEME]},
        {"scenario": ["level", "taxi"], "scheme": schemes},
    ]
    return [_transfer_campaign(
        "motion", "wing-rock amplitude and frequency, S-turn bank and half period "
        f"({MOTION_SCHEME}); key schemes on level flight, taxi, wing rock and S-turns",
        7430, quick, grid)]


def vibration_campaigns(quick):
    """7.4.4: vibration none / nominal / strong, measurements averaged or sampled."""
    return [_transfer_campaign(
        "vibration", "wing vibration x scheme x measurement window", 7440, quick,
        {"vibration": ["none", "nominal", "strong"],
         "scheme": ["angular-rate", "attitude-matrix", "velocity", "velocity+attitude"],
         "measurement": ["average", "sample"]}, {"scenario": "wing-rock"})]


def filter_period_campaigns(quick):
    """7.4.5: filter periods 0.01 ... 2 s on a 0.4 Hz wing rock, including the quarter
    (0.625 s) and half (1.25 s) rocking period, averaged and sampled measurements."""
    periods = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 0.625, 1.0, 1.25, 1.5, 2.0]
    return [_transfer_campaign(
        "filter-period", "filter period x scheme x measurement window, 0.4 Hz wing rock", 7450,
        quick, {"filter_period_s": periods, "scheme": list(KEY_SCHEMES[:3]),
                "measurement": ["average", "sample"]},
        {"scenario": "wing-rock", "wing_rock_hz": BEAT_ROCK_HZ, "wing_rock_deg": BEAT_ROCK_DEG},
        seeds=(3, 20))]


def flexure_campaigns(quick):
    """7.4.6: rigid / light / heavy wing x flexure handling none / noise / states."""
    handling = ["none", "noise", "states"]
    schemes = ["velocity+attitude", "attitude"]
    return [_transfer_campaign(
        "flexure", "flexure level x flexure handling", 7460, quick,
        [{"flexure": ["rigid"], "flexure_handling": ["none"], "scheme": schemes},
         {"flexure": ["light", "heavy"], "flexure_handling": handling, "scheme": schemes}],
        {"scenario": "wing-rock"}, seeds=(5, 30))]


def master_error_campaigns(quick):
    """Long records with the master INS's own errors: the master's error as Gauss-Markov
    states (the run's own master statistics) against the former white-noise model, with its
    former 0.5' / 2 cm/s / 1 m and told the master's own statistics, on the 600 s 737 wing
    rock then S-turns; a navigation-grade master and, to show what white noise claims of a
    master that drifts, a tactical-grade one (quick: 2 seeds, which cannot settle coverage)."""
    return [parse_campaign({
        "name": "master-error-600s", "kind": "transfer",
        "description": "600 s 737 wing rock then S-turns, navigation-grade master INS with its "
                       "own errors, tactical slave, light flexure: the master's error as "
                       "Gauss-Markov states (own) vs the former white-noise model (white) and "
                       "that model told the master's own statistics (white-own); also with a "
                       "tactical-grade master",
        "seed": 9600, "seeds": 2 if quick else 50,
        "fixed": {"scenario": "wing-rock-s-turn", "duration_s": 600.0, "history_step_s": 10.0,
                  "flight_step_s": 1.0},
        "grid": [{"master_error": ["own", "white", "white-own"]},
                 {"master_grade": ["tactical"], "master_error": ["own", "white", "white-own"]}]},
        "study master-error")]


STUDIES = {s.name: s for s in (
    Study("static", "Static-base initial alignment (course notes 7.2)", static_campaigns),
    Study("matching", "Transfer alignment: matching schemes (course notes 7.4.2)",
          matching_campaigns),
    Study("motion", "Transfer alignment: effect of the manoeuvre (course notes 7.4.3)",
          motion_campaigns),
    Study("vibration", "Transfer alignment: wing vibration (course notes 7.4.4)",
          vibration_campaigns),
    Study("filter-period", "Transfer alignment: filter period (course notes 7.4.5)",
          filter_period_campaigns),
    Study("flexure", "Transfer alignment: wing flexure (course notes 7.4.6)",
          flexure_campaigns),
    Study("master-error", "Transfer alignment on long records: the master INS's own errors",
          master_error_campaigns),
)}


def get_study(name):
    try:
        return STUDIES[name]
    except KeyError:
        raise InputError(f"unknown study {name!r}; use one of {', '.join(STUDIES)} "
                         f"or 'all'") from None


def run_study(name, out_dir, quick=False, workers=None, cluster=None, progress=True,
              reuse_older=False):
    """Run the study ``name`` (or ``'all'``) into ``out_dir`` and write its report(s).

    Returns
    -------
    list of pathlib.Path
        The study directories written (each with report.html and report.pdf); for
        ``'all'`` also ``out_dir`` itself, whose report holds every study.
    """
    from reports import write_report

    studies = list(STUDIES.values()) if name == "all" else [get_study(name)]
    out = Path(out_dir)
    written = []
    for study in studies:
        sdir = out / study.name if name == "all" else out
        campaigns = study.campaigns(quick)
        sdir.mkdir(parents=True, exist_ok=True)
        write_json({"study": study.name, "title": study.title, "quick": quick,
                    "campaigns": [c.name for c in campaigns], **provenance()},
                   sdir / STUDY_FILE, indent=1)
        for campaign in campaigns:
            run_campaign(campaign, sdir / campaign.name, workers=workers, cluster=cluster,
                         progress=progress, reuse_older=reuse_older)
        write_report(sdir)
        written.append(sdir)
    if name == "all":
        write_json({"studies": [s.name for s in studies]}, out / STUDIES_FILE, indent=None)
        write_report(out)
        written.append(out)
    return written
