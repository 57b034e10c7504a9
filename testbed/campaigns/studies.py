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
transfer study has a quick size (60 s flights, a few seeds -- the fighter's 3, its wing rock
and own vibration only --, about a minute on two cores) and a full size (120 s flights,
20 seeds).
``master-error`` checks the filter's sigma on 600 s records against the master INS's own
slowly varying errors (quick: 300 s, 2 seeds; full: 30 seeds, 90 axis errors per check, whose
Clopper-Pearson interval on a share of 90/90 still reaches below 99.7 %).
``design`` (:mod:`testbed.design.study`) searches the fastest flyable manoeuvre and filter
settings on the 737 and the A-4 for a tactical and a MEMS slave; being a search of several
minutes even at quick size, ``study all`` leaves it out.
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


def _no_campaigns(quick):
    return []


@dataclass(frozen=True)
class Study:
    """A built-in study.

    Attributes
    ----------
    name, title : str
    campaigns : callable
        ``campaigns(quick) -> list of Campaign``; ``quick`` gives a size that
        runs in about a minute or two on two cores.
    run : callable, optional
        ``run(out_dir, quick, workers, cluster, reuse_older)``: a study that is not a set of
        campaigns with a report (the design search), run instead of ``campaigns``.
    in_all : bool
        Whether ``study all`` runs it.
    """

    name: str
    title: str
    campaigns: Callable = _no_campaigns
    run: Callable | None = None
    in_all: bool = True


def static_campaigns(quick):
    """Course notes 7.2: coarse vs parameter identification vs Kalman, the physical
    limit, two-position and forward-backward alignment, and the observability behind them.

    Both sizes align 600 s records, so that they answer the same question (how close to
    the limit a 600 s alignment comes, and when); the quick size runs 6 seeds -- the fewest
    for which a median time has a finite 95 % interval -- of the configurations the findings
    compare (navigation grade: coarse, PI, Kalman, 3 passes, two-position, Kalman on a swaying
    base), the full size 20 seeds of every configuration (also the tactical grade, PI and
    coarse on the swaying base, two-position with 3 passes)."""
    grid = [{"method": ["coarse", "pi", "kf"], "grade": ["navigation"]},
            {"method": ["kf"], "passes": [3]},
            {"method": ["kf"], "two_position": [True]},
            {"method": ["kf"], "sway": [True]}]
    if not quick:
        grid += [{"method": ["coarse", "pi", "kf"], "grade": ["tactical"]},
                 {"method": ["kf"], "two_position": [True], "passes": [3]},
                 {"method": ["coarse", "pi"], "sway": [True]}]
    duration_s = 600.0
    monte_carlo = parse_campaign({
        "name": "static-alignment",
        "kind": "static",
        "description": "static-base self-alignment, Monte-Carlo over instruments and noise",
        "seed": 7201,
        "seeds": 6 if quick else 20,
        "fixed": {"duration_s": duration_s, "lat_deg": 34.0, "lon_deg": 108.0, "h_m": 400.0,
                  "attitude_deg": [1.0, -2.0, 30.0]},
        "grid": grid,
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
#: Seeds of the fighter's matching campaign (quick, full): at quick size 3 seeds on its own
#: vibration only, to keep ``study all --quick`` short (its vibration claims are judged at
#: full size; the 737 campaign judges them at both).
FIGHTER_SEEDS = (3, 20)


def _fighter_matching(quick, schemes):
    """The fighter's matching campaign: every scheme x vibration (its own, none, strong) on
    its wing rock and every scheme on its S-turns, whose 2 g banks bend the pylon by several
    arcmin; quick: every scheme on its wing rock with its own vibration only."""
    if quick:
        grid = [{"scenario": ["fighter-wing-rock"], "scheme": schemes, "vibration": [OWN]}]
    else:
        grid = [{"scenario": ["fighter-wing-rock"], "scheme": schemes,
                 "vibration": FIGHTER_VIBRATION},
                {"scenario": ["fighter-s-turn"], "scheme": schemes, "vibration": [OWN]}]
    return _transfer_campaign(
        "matching-fighter", "every matching scheme on the A-4 fighter's wing rock, slave on "
        "its wing pylon, " + ("its own vibration" if quick else
                              "three vibration levels; and on its S-turns"),
        7421, quick, grid, FIGHTER_PYLON, seeds=FIGHTER_SEEDS)


def matching_campaigns(quick):
    """7.4.2: every matching scheme on the wing-rock flight, without, with nominal and
    with strong vibration (the notes' vibration-sensitivity claims): on the 737's wing (4
    seeds quick, 20 full) and on the fighter's pylon (:func:`_fighter_matching`)."""
    from sinsalign.transfer import SCHEMES

    return [_transfer_campaign(
        "matching", "every matching scheme, wing rock, three vibration levels", 7420, quick,
        {"scheme": list(SCHEMES), "vibration": ["none", "nominal", "strong"]},
        {"scenario": "wing-rock"}, seeds=(4, 20)),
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
    """7.4.4: vibration none / nominal / strong (quick: none and strong, the comparison the
    findings judge), measurements averaged or sampled, four schemes."""
    levels = ["none", "strong"] if quick else ["none", "nominal", "strong"]
    return [_transfer_campaign(
        "vibration", "wing vibration x scheme x measurement window", 7440, quick,
        {"vibration": levels,
         "scheme": ["angular-rate", "attitude-matrix", "velocity", "velocity+attitude"],
         "measurement": ["average", "sample"]}, {"scenario": "wing-rock"})]


def filter_period_campaigns(quick):
    """7.4.5: filter periods 0.01 ... 2 s on a 0.4 Hz wing rock, including the quarter
    (0.625 s) and half (1.25 s) rocking period and the periods either side, averaged and
    sampled measurements. Quick: the periods from 0.02 s, the two schemes with attitude and
    velocity rows (velocity+attitude, velocity) and 4 seeds, so paired ratios have 3 degrees of
    freedom."""
    periods = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 0.625, 1.0, 1.25, 1.5, 2.0]
    if quick:
        periods = [0.02, 0.1, 0.5, 0.625, 1.0, 1.25, 1.5, 2.0]
    schemes = ["velocity+attitude", "velocity"] + ([] if quick else ["attitude"])
    return [_transfer_campaign(
        "filter-period", "filter period x scheme x measurement window, 0.4 Hz wing rock", 7450,
        quick, {"filter_period_s": periods, "scheme": schemes,
                "measurement": ["average", "sample"]},
        {"scenario": "wing-rock", "wing_rock_hz": BEAT_ROCK_HZ, "wing_rock_deg": BEAT_ROCK_DEG},
        seeds=(4, 20))]


#: The flexure sweep: scales of the light wing's dynamic std (1.5, 2.5, 1.0 arcmin) and
#: correlation times [s], quick and full; the heavy wing is about scale 3 at 8 s.
FLEXURE_SWEEP = {True: ([1.0, 3.0], [0.5, 8.0]), False: ([1.0, 2.0, 4.0], [0.5, 2.0, 8.0])}


def flexure_campaigns(quick):
    """7.4.6: the light wing's flexure swept in std (x 1 ... 4) and correlation time
    (0.5 ... 8 s) x flexure handling none / noise / states, and the rigid wing as reference;
    velocity+attitude matching (quick: 2 x 2 points, 6 seeds: the fewest with an
    order-statistic interval of the median time)."""
    scales, taus = FLEXURE_SWEEP[quick]
    return [_transfer_campaign(
        "flexure", "flexure std and correlation time x flexure handling", 7460, quick,
        # The rigid wing carries the first sweep point too (its std is 0 at any scale), so no
        # run of the study leaves the sweep's columns empty.
        [{"flexure": ["rigid"], "flexure_handling": ["none"], "flexure_sigma_scale": scales[:1],
          "flexure_tau_s": taus[:1]},
         {"flexure": ["light"], "flexure_sigma_scale": scales, "flexure_tau_s": taus,
          "flexure_handling": ["none", "noise", "states"]}],
        {"scenario": "wing-rock", "scheme": "velocity+attitude"}, seeds=(6, 20))]


def master_error_campaigns(quick):
    """Long records with the master INS's own errors: the master's error as Gauss-Markov
    states (the run's own master statistics) against the former white-noise model, with its
    former 0.5' / 2 cm/s / 1 m and told the master's own statistics, on the 600 s 737 wing
    rock then S-turns; a navigation-grade master and, to show what white noise claims of a
    master that drifts, a tactical-grade one. Quick: the first 300 s (the wing rock), own
    against white only, 2 seeds (which cannot settle coverage; the report checks a tenth, half
    and all of the record)."""
    models = ["own", "white"] if quick else ["own", "white", "white-own"]
    duration_s = 300.0 if quick else 600.0
    return [parse_campaign({
        "name": f"master-error-{duration_s:.0f}s", "kind": "transfer",
        "description": "600 s 737 wing rock then S-turns (quick: its first 300 s), "
                       "navigation-grade master INS with its own errors, tactical slave, light "
                       "flexure: the master's error as Gauss-Markov states (own) vs the former "
                       "white-noise model (white) and that model told the master's own "
                       "statistics (white-own, full size); also with a tactical-grade master",
        "seed": 9600, "seeds": 2 if quick else 30,
        "fixed": {"scenario": "wing-rock-s-turn", "duration_s": duration_s,
                  "history_step_s": 10.0, "flight_step_s": 1.0},
        "grid": [{"master_error": models},
                 {"master_grade": ["tactical"], "master_error": models}]},
        "study master-error")]


def _design_study(out_dir, quick, workers, cluster, reuse_older):
    """The ``design`` study (:mod:`testbed.design.study`): four designs and their report."""
    from testbed.design.study import run_design_study

    run_design_study(out_dir, quick, workers, cluster, reuse_older)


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
    # A search of four designs (minutes quick, half an hour full on two cores): on its own.
    Study("design", "Manoeuvre and filter design: the fastest flyable alignment",
          run=_design_study, in_all=False),
)}


def get_study(name):
    try:
        return STUDIES[name]
    except KeyError:
        raise InputError(f"unknown study {name!r}; use one of {', '.join(STUDIES)} "
                         f"or 'all' (every study but design)") from None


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

    studies = ([s for s in STUDIES.values() if s.in_all] if name == "all"
               else [get_study(name)])
    out = Path(out_dir)
    written = []
    for study in studies:
        sdir = out / study.name if name == "all" else out
        campaigns = study.campaigns(quick)
        sdir.mkdir(parents=True, exist_ok=True)
        write_json({"study": study.name, "title": study.title, "quick": quick,
                    "campaigns": [c.name for c in campaigns], **provenance()},
                   sdir / STUDY_FILE, indent=1)
        if study.run is not None:
            study.run(sdir, quick, workers, cluster, reuse_older)
            written.append(sdir)
            continue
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
