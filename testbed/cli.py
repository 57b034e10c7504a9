"""The ``sins-testbed`` command line (conventions: docs/conventions.md).

Each sub-command parses its arguments, calls one orchestrating function and prints a
short result. The error contract: bad input (:class:`sinsalign.errors.InputError` and its
subclasses, a scenario or campaign file that does not validate, a flight that cannot be
flown) ends in one line on stderr and exit status 2; anything else is a bug and keeps its
traceback (exit 1).

The module imports only the standard library, so ``--help`` answers at once: the
orchestrators and their numerical libraries load inside the command that needs them.
The choices the parser lists are literal tuples here; a test checks them against the
library's own lists.
"""

from __future__ import annotations

import argparse
import json
import sys

EXIT_BAD_INPUT = 2

#: Static alignment methods (testbed.commands.align.METHODS).
METHODS = ("coarse", "pi", "kf")
#: IMU grades (sinsalign.sensors.GRADES).
GRADES = ("navigation", "tactical", "mems")
#: How --grade options show their choices: a preset or a grade file (sinsalign.sensors.grade_file).
GRADE_METAVAR = "{" + ",".join(GRADES) + "}|FILE.toml"
#: Normal-gravity models (sinsalign.earth.gravity_n).
GRAVITY_MODELS = ("j2", "somigliana")
#: Matching schemes (sinsalign.transfer.SCHEMES).
SCHEMES = ("position", "velocity", "angular-rate", "acceleration", "attitude",
           "attitude-matrix", "velocity+attitude", "velocity+angular-rate",
           "velocity+attitude-matrix")
#: Flexure handling of the transfer filter (testbed.commands.transfer.FLEXURE_HANDLING).
FLEXURE_HANDLING = ("none", "noise", "states")
#: Transfer measurements (sinsalign.transfer.transfer_align).
MEASUREMENTS = ("average", "sample")
#: Recorded-data formats of ``import`` (sinsalign.formats.FORMATS).
IMPORT_FORMATS = ("psins-imu", "psins-mat", "ulog", "csv")
#: Built-in studies (testbed.campaigns.studies.STUDIES).
#: Design platforms (testbed.design.candidate.PLATFORMS).
DESIGN_PLATFORMS = ("737", "A4")
STUDIES = ("static", "matching", "motion", "vibration", "filter-period", "flexure", "master-error",
           "design")


class _HelpFormatter(argparse.HelpFormatter):
    """Help that states each option's default (when it has one worth stating)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if ("default" not in text and action.default not in (None, False, argparse.SUPPRESS)
                and action.option_strings):
            text += " (default: %(default)s)"
        return text


class _Parser(argparse.ArgumentParser):
    """argparse whose errors are one line, like every other error here."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _grade(text):
    """A --grade value: a preset name or the path of a grade file (read when it is used)."""
    if text in GRADES or text.lower().endswith(".toml"):
        return text
    raise argparse.ArgumentTypeError(f"invalid choice: {text!r} (choose from "
                                     f"{', '.join(GRADES)} or a grade file FILE.toml)")


def _cmd_list(args):
    from aircraft_scenarios import list_builtin
    from aircraft_scenarios.envelope import ENVELOPES
    from sinsalign.sensors import GRADES as grades

    print("scenarios:")
    for s in list_builtin():
        print(f"  {s['name']:14s} {s['aircraft']:6s} {s['description']}")
    print("aircraft:")
    for e in ENVELOPES.values():
        where = " and ".join(w for w, ok in (("in flight", e.airborne), ("on the ground", e.ground)) if ok)
        print(f"  {e.name:6s} {where}")
    print("IMU grades:")
    for g in grades.values():
        print(f"  {g.name:11s} gyro bias {g.gyro_bias_dph:g} deg/h, accel bias "
              f"{g.accel_bias_ug:g} ug, ARW {g.arw_deg_rth:g} deg/sqrt(h), "
              f"VRW {g.vrw_ug_rthz:g} ug/sqrt(Hz)")
    print("alignment methods (align):", ", ".join(METHODS))
    print("matching schemes (transfer):", ", ".join(SCHEMES))
    print("studies:", ", ".join(STUDIES))
    return 0


def _cmd_align(args):
    from testbed.commands.align import run_align

    for name, value, default, unit in (("--lon-deg", args.lon_deg, 0.0, "deg"),
                                       ("--h-m", args.h_m, 0.0, "m")):
        if value is None:
            print(f"assumed {name} {default:g} [{unit}] (not given)")
    summary = run_align(args.imu, lat_deg=args.lat_deg,
                        lon_deg=0.0 if args.lon_deg is None else args.lon_deg,
                        h_m=0.0 if args.h_m is None else args.h_m,
                        method=args.method, grade=args.grade, out_dir=args.out,
                        filter_period_s=args.filter_period_s,
                        base_motion_mps=args.base_motion_mps, gravity=args.gravity,
                        segment=args.segment, report=args.report, truth_path=args.truth)
    if "segment" in summary:
        seg = summary["segment"]
        print(f"aligned on the stationary segment {seg['t_start_s']:.2f} to "
              f"{seg['t_end_s']:.2f} s ({seg['duration_s']:.1f} s of the record's "
              f"{seg['record_start_s']:.2f} to {seg['record_end_s']:.2f} s)")
    print(json.dumps({k: summary[k] for k in ("method", "pitch_deg", "roll_deg", "yaw_deg",
                                              "sigma_phi_arcmin") if k in summary}))
    if "heading_note" in summary:
        print(summary["heading_note"])
    print(f"wrote {args.out}")
    return 0


def _cmd_allan(args):
    from testbed.commands.allan import run_allan, summary_lines

    summary = run_allan(args.imu, args.out, base_grade=args.base_grade)
    print("\n".join(summary_lines(summary)))
    print(f"wrote {args.out} (grade file: {summary['grade']})")
    return 0


def _cmd_fly(args):
    from testbed.commands.fly import fly_scenario

    summary = fly_scenario(args.scenario, args.set or [], args.out, overwrite=args.overwrite)
    print(json.dumps(summary, default=str))
    print(f"wrote {args.out}")
    return 0


def _vec3(text):
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected three comma-separated numbers X,Y,Z, got {text!r}")
    return values


def _cmd_transfer(args):
    from testbed.commands.transfer import transfer_command

    summary = transfer_command(
        args.out, args.scheme, args.filter_period_s, run_dir=args.run_dir,
        master_nav=args.master_nav, master_imu=args.master_imu, slave_imu=args.slave_imu,
        lever_arm_m=args.lever_arm_m, grade=args.grade, master_grade=args.master_grade,
        flexure=args.flexure, flexure_sigma_arcmin=args.flexure_sigma_arcmin,
        flexure_tau_s=args.flexure_tau_s, measurement=args.measurement,
        vibration_accel_rms_mps2=args.vibration_accel_rms_mps2,
        vibration_rate_rms_dps=args.vibration_rate_rms_dps,
        master_latency_s=args.master_latency_s, estimate_latency=args.estimate_latency,
        bending_sigma_mrad_per_g=args.flexure_bending_mrad_per_g,
        accept_inconsistent=args.accept_inconsistent,
        master_accuracy_values=args.master_accuracy, master_error_tau_s=args.master_error_tau_s)
    keys = ("mu_arcmin", "sigma_mu_arcmin", "mu_error_arcmin", "mu_error_computed_arcmin",
            "flexure", "master_data", "latency_s", "sigma_latency_s", "consistent")
    print(json.dumps({k: summary[k] for k in keys if k in summary}))
    for note in ("flexure_note", "consistency_reason"):
        if note in summary:
            print(summary[note])
    print(f"wrote {args.out}")
    return 0


def _cmd_import(args):
    from sinsalign.formats import ImportOptions
    from testbed.commands.import_record import run_import

    options = ImportOptions(axes=args.axes, start_s=args.start_s, end_s=args.end_s,
                            jitter_tolerance=args.jitter_tolerance,
                            gyro_range_dps=args.gyro_range_dps, accel_range_g=args.accel_range_g)
    names = ("imu_var", "nav_var", "topic", "multi_id", "time_col", "time_unit", "gyro_cols",
             "gyro_unit", "accel_cols", "accel_unit")
    given = {k: getattr(args, k) for k in names if getattr(args, k) is not None}
    manifest = run_import(args.input, args.format, args.out, options,
                          overwrite=args.overwrite, **given)
    print(json.dumps(manifest["record"]))
    site = manifest.get("site")
    if site:
        print(f"site from the file: --lat-deg {site['lat_deg']:.8g} --lon-deg "
              f"{site['lon_deg']:.8g} --h-m {site['h_m']:.6g}")
    print(f"wrote {args.out}")
    return 0


def _add_import(sub):
    s = sub.add_parser("import", help="convert a recorded IMU file (PSINS, PX4 ULog, CSV) into "
                                      "the project's tables")
    s.add_argument("input", help="the recorded file")
    s.add_argument("--format", required=True, choices=IMPORT_FORMATS,
                   help="file format (docs/formats.md)")
    s.add_argument("--out", required=True, help="output directory (imu.parquet, nav.parquet, "
                                                "manifest.json)")
    s.add_argument("--overwrite", action="store_true", help="replace a non-empty directory")
    s.add_argument("--axes", default=None, metavar="XYZ",
                   help="where the file's x, y, z axes point, letters F/B R/L U/D, e.g. FRD "
                        "(default: the format's convention: RFU for PSINS and csv, FRD for ulog)")
    s.add_argument("--start-s", type=float, default=None, help="keep samples from this stamp [s]")
    s.add_argument("--end-s", type=float, default=None, help="keep samples up to this stamp [s]")
    s.add_argument("--jitter-tolerance", type=float, default=0.25,
                   help="accepted stamp jitter about the nominal grid [sampling intervals]")
    s.add_argument("--gyro-range-dps", type=float, default=None,
                   help="gyro full-scale range [deg/s]: samples at it are refused as saturated")
    s.add_argument("--accel-range-g", type=float, default=None,
                   help="accelerometer full-scale range [g]: samples at it are refused")
    s.add_argument("--imu-var", default=None, help="psins-mat: the IMU array [wm vm t] (e.g. "
                                                   "imu or trj.imu; default: the only one)")
    s.add_argument("--nav-var", default=None, help="psins-mat: the navigation array "
                                                   "[att vn lat lon h t] (default: the only one)")
    s.add_argument("--topic", default=None, choices=("vehicle_imu", "sensor_combined"),
                   help="ulog: the IMU topic (default: vehicle_imu when logged)")
    s.add_argument("--multi-id", type=int, default=None,
                   help="ulog: the topic's instance (default 0)")
    s.add_argument("--time-col", default=None, help="csv: the time column")
    s.add_argument("--time-unit", default=None, choices=("s", "ms", "us"), help="csv: its unit")
    s.add_argument("--gyro-cols", default=None, metavar="X,Y,Z", help="csv: gyro columns")
    s.add_argument("--gyro-unit", default=None, choices=("deg/s", "rad/s", "deg", "rad"),
                   help="csv: gyro unit, rates (deg/s, rad/s) or increments (deg, rad)")
    s.add_argument("--accel-cols", default=None, metavar="X,Y,Z",
                   help="csv: accelerometer columns")
    s.add_argument("--accel-unit", default=None, choices=("g", "m/s^2", "m/s"),
                   help="csv: accelerometer unit, rates (g, m/s^2) or increments (m/s)")
    s.set_defaults(func=_cmd_import)


def _cmd_campaign(args):
    from testbed.campaigns.runner import run_campaign_file

    result = run_campaign_file(args.campaign, args.out, workers=args.workers,
                               cluster=args.cluster, reuse_older=args.reuse_older_results)
    print(f"{result.total} runs: {result.skipped} already done, {result.ok} ok, "
          f"{result.failed} failed")
    print(f"wrote {args.out}")
    return 0


def _cmd_study(args):
    from testbed.campaigns.studies import run_study

    for path in run_study(args.name, args.out, quick=args.quick, workers=args.workers,
                          cluster=args.cluster, reuse_older=args.reuse_older_results):
        print(f"wrote {path / 'report.html'} and {path / 'report.pdf'}")
    return 0


def _cmd_report(args):
    from reports import write_report
    from testbed.design.study import is_design_study, write_design_study_report

    write = write_design_study_report if is_design_study(args.dir) else write_report
    html, pdf = write(args.dir)
    print(f"wrote {html} and {pdf}")
    return 0


def _cmd_design(args):
    from testbed.commands.design import DesignSettings, run_design

    settings = DesignSettings(platform=args.aircraft, slave_grade=args.slave_grade,
                              target_arcmin=args.target_arcmin, budget=args.budget,
                              duration_s=args.duration_s, seeds=args.seeds)
    summary = run_design(settings, args.out, workers=args.workers, cluster=args.cluster)
    best = summary.get("best")
    if best:
        print(f"best: {best['text']}; RMS within {args.target_arcmin:g} arcmin from "
              f"{best['mc_rms_s']:.3g} s, {best['ratio']:.2f} x the built-in wing rock's time "
              f"(95 % CI {best['ratio_lo']:.2f}-{best['ratio_hi']:.2f}); 30 % sooner: "
              f"{summary['verdict_30_percent_sooner']}")
        print(f"fly it: sins-testbed fly {args.out}/best.toml --out RUN; then sins-testbed "
              f"transfer RUN {best['transfer_options']} --out ALIGN")
    else:
        print("no confirmed candidate reached the target within the record")
    print(f"wrote {args.out}/report.html and {args.out}/report.pdf")
    return 0


def _add_design(sub):
    s = sub.add_parser("design", help="search the manoeuvre and filter settings that align "
                                      "fastest (resumable)")
    s.add_argument("--aircraft", default="737", choices=DESIGN_PLATFORMS,
                   help="platform: the 737's wing or the A-4's pylon")
    s.add_argument("--slave-grade", default="tactical", choices=GRADES, help="slave IMU grade")
    s.add_argument("--target-arcmin", type=float, default=1.0,
                   help="accuracy every mounting-misalignment axis must reach [arcmin]")
    s.add_argument("--budget", type=int, default=60,
                   help="candidates screened by covariance analysis")
    s.add_argument("--duration-s", type=float, default=300.0,
                   help="record length of every candidate flight [s]")
    s.add_argument("--seeds", type=int, default=10,
                   help="Monte-Carlo seeds of the confirmation")
    s.add_argument("--out", required=True, help="design directory (reused to resume)")
    s.add_argument("--workers", type=int, default=None,
                   help="local worker processes (default: all cores)")
    s.add_argument("--cluster", default=None, metavar="ADDR",
                   help="run on the Dask scheduler at ADDR (e.g. tcp://host:8786)")
    s.set_defaults(func=_cmd_design)


def _add_align(sub):
    s = sub.add_parser("align", help="static-base alignment of an IMU file")
    s.add_argument("imu", help="IMU file (.csv or .parquet; format: docs/conventions.md)")
    s.add_argument("--lat-deg", type=float, required=True, help="latitude [deg]")
    s.add_argument("--lon-deg", type=float, default=None,
                   help="longitude [deg] (default: 0, said in the output)")
    s.add_argument("--h-m", type=float, default=None,
                   help="height above the ellipsoid [m] (default: 0, said in the output)")
    s.add_argument("--method", required=True, choices=METHODS, help="alignment method")
    s.add_argument("--grade", default="navigation", type=_grade, metavar=GRADE_METAVAR,
                   help="the filter's sensor model")
    s.add_argument("--gravity", default="j2", choices=GRAVITY_MODELS,
                   help="normal gravity the record was made with (somigliana: as PSINS and "
                        "most simulators make it)")
    s.add_argument("--filter-period-s", type=float, default=None,
                   help="Kalman filter period [s] (kf only; default 0.1 s)")
    s.add_argument("--base-motion-mps", type=float, default=None,
                   help="velocity jitter of the base [m/s] (kf only; default: estimated)")
    s.add_argument("--segment", choices=("auto",), default=None,
                   help="auto: align on the longest stationary part of the record "
                        "(default: the whole record)")
    s.add_argument("--report", action="store_true",
                   help="also run every static method and write align_report.html/.pdf")
    s.add_argument("--truth", default=None,
                   help="trajectory file of the same record: the picture shows the error")
    s.add_argument("--out", required=True, help="output directory")
    s.set_defaults(func=_cmd_align)


def _add_allan(sub):
    s = sub.add_parser("allan", help="noise of a static IMU record by the Allan deviation, "
                                     "and a grade file of it")
    s.add_argument("imu", help="IMU file (.csv or .parquet; other formats: `import`), a "
                               "static record at uniform intervals")
    s.add_argument("--base-grade", default="tactical", type=_grade, metavar=GRADE_METAVAR,
                   help="where the grade file's fields the record cannot give come from "
                        "(turn-on biases, scale factors, non-orthogonality, unidentified terms)")
    s.add_argument("--out", required=True, help="output directory")
    s.set_defaults(func=_cmd_allan)


def _add_transfer(sub):
    s = sub.add_parser("transfer", help="transfer alignment of a slave IMU to a master INS")
    s.add_argument("run_dir", nargs="?", default=None,
                   help="a fly run directory (instead of the file options)")
    s.add_argument("--master-nav", help="master navigation solution (trajectory format)")
    s.add_argument("--master-imu", help="master IMU increments (leave out: the master as a "
                                        "data bus delivers it, --master-nav alone)")
    s.add_argument("--slave-imu", help="slave IMU increments")
    s.add_argument("--lever-arm-m", type=_vec3, metavar="X,Y,Z",
                   help="master to slave lever arm, master-body axes [m]")
    s.add_argument("--scheme", required=True, choices=SCHEMES, metavar="SCHEME",
                   help=f"matching scheme: {', '.join(SCHEMES)}")
    s.add_argument("--filter-period-s", type=float, required=True, help="filter period [s]")
    s.add_argument("--grade", default=None, type=_grade, metavar=GRADE_METAVAR,
                   help="slave IMU grade of the filter model (default: the run's, or tactical)")
    s.add_argument("--master-grade", default="navigation", type=_grade, metavar=GRADE_METAVAR,
                   help="master IMU grade")
    s.add_argument("--flexure", choices=FLEXURE_HANDLING, default=None,
                   help="flexure as measurement noise, as states, or ignored (default: noise "
                        "when the flexure statistics are known -- a run directory or "
                        "--flexure-sigma-arcmin/--flexure-tau-s -- otherwise none, said in "
                        "the summary)")
    s.add_argument("--flexure-sigma-arcmin", type=_vec3, metavar="X,Y,Z",
                   help="dynamic flexure sigma per master-body axis [arcmin] (default: the run's)")
    s.add_argument("--flexure-tau-s", type=_vec3, metavar="X,Y,Z",
                   help="flexure correlation time per axis [s]")
    s.add_argument("--flexure-bending-mrad-per-g", type=_vec3, metavar="X,Y,Z",
                   help="prior sigma of the slave station's bending under load per "
                        "master-body axis [mrad/g]: carried as states (default: the run's "
                        "bending, at least 1 mrad/g per axis; none for plain files)")
    s.add_argument("--measurement", choices=MEASUREMENTS, default="average",
                   help="measurements averaged over the filter period or sampled")
    s.add_argument("--vibration-accel-rms-mps2", type=float, default=None,
                   help="the slave's broadband vibration, acceleration RMS per axis [m/s^2] "
                        "(5-30 Hz; replaces the run's vibration)")
    s.add_argument("--vibration-rate-rms-dps", type=float, default=None,
                   help="the slave's broadband vibration, angular-rate RMS per axis [deg/s]")
    s.add_argument("--master-latency-s", type=float, default=None,
                   help="bus latency of the master navigation [s], 0-1 (its stamps are "
                        "receive times; no --master-imu)")
    s.add_argument("--estimate-latency", action="store_true",
                   help="estimate the bus latency as a filter state (prior sigma 50 ms about "
                        "--master-latency-s; no --master-imu)")
    s.add_argument("--accept-inconsistent", action="store_true",
                   help="write a run whose data do not follow the master (units, axes, lever "
                        "arm, time offset; default: stop with the likely cause, exit 2); its "
                        "summary says consistent: false and why")
    s.add_argument("--master-accuracy", type=_vec3, metavar="POS_M,VEL_MPS,ATT_ARCSEC",
                   help="the master INS's 1-sigma position [m], velocity [m/s] and attitude "
                        "[arcsec] errors, slowly varying (default: a navigation-grade master, "
                        "1 m, 0.02 m/s, 30 arcsec; a fly run: its own master INS's)")
    s.add_argument("--master-error-tau-s", type=float, default=None, metavar="T",
                   help="correlation time of those errors [s] (with --master-accuracy; "
                        "default 1200, inf: constant, 0: white)")
    s.add_argument("--out", required=True, help="output directory")
    s.set_defaults(func=_cmd_transfer)


def _add_campaign_commands(sub):
    """The ``campaign``, ``study`` and ``report`` sub-commands."""

    def execution(s):
        s.add_argument("--out", required=True, help="campaign / study directory (reused to resume)")
        s.add_argument("--workers", type=int, default=None,
                       help="local worker processes (default: all cores)")
        s.add_argument("--cluster", default=None, metavar="ADDR",
                       help="run on the Dask scheduler at ADDR (e.g. tcp://host:8786)")
        s.add_argument("--reuse-older-results", action="store_true",
                       help="keep stored runs made by other code (default: rerun them; the "
                            "report names every code version of its runs)")

    s = sub.add_parser("campaign", help="run a campaign file (resumable)")
    s.add_argument("campaign", help="campaign TOML file")
    execution(s)
    s.set_defaults(func=_cmd_campaign)

    s = sub.add_parser("study", help="run a built-in study and write its report")
    # Listed, not argparse choices: the study module names the choices when it refuses one.
    s.add_argument("name", metavar="NAME", help=f"study name: {', '.join(STUDIES)}, or all (every study "
                                                "but design)")
    s.add_argument("--quick", action="store_true", help="small size (seconds, not minutes)")
    execution(s)
    s.set_defaults(func=_cmd_study)

    s = sub.add_parser("report", help="report.html and report.pdf of stored results")
    s.add_argument("dir", help="study or campaign directory")
    s.set_defaults(func=_cmd_report)


def build_parser():
    """The complete ``sins-testbed`` argument parser (docs/cli.md is generated from it)."""
    p = _Parser(prog="sins-testbed",
                description="Strapdown INS alignment testbed: JSBSim flights, IMU synthesis, "
                            "static and transfer alignment, study reports.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    s = sub.add_parser("list", help="built-in scenarios, aircraft, IMU grades, methods")
    s.set_defaults(func=_cmd_list)
    _add_align(sub)
    _add_transfer(sub)
    _add_import(sub)
    _add_allan(sub)
    _add_design(sub)

    s = sub.add_parser("fly", help="fly a scenario and synthesise its IMU data")
    s.add_argument("scenario", help="TOML file or built-in name (see `list`)")
    s.add_argument("--out", required=True, help="run directory to write")
    s.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scenario field (repeatable), e.g. duration_s=60")
    s.add_argument("--overwrite", action="store_true", help="replace an existing run directory")
    s.set_defaults(func=_cmd_fly)

    _add_campaign_commands(sub)
    return p


def _bad_input_message(exc):
    """The one-line message of a bad-input exception, or None when ``exc`` is a bug."""
    from sinsalign.errors import InputError

    if isinstance(exc, InputError):
        text = str(exc).strip()
        return text.splitlines()[0] if text else type(exc).__name__
    pydantic = sys.modules.get("pydantic")  # only loaded when a command validated a file
    if pydantic is not None and isinstance(exc, pydantic.ValidationError):
        err = exc.errors()[0]
        where = ".".join(str(x) for x in err["loc"]) or "input"
        return f"{where}: {err['msg']}"
    return None


def main(argv=None):
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, or a usage error already printed in one line
        return exc.code
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print(f"sins-testbed {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        message = _bad_input_message(exc)
        if message is None:
            raise                   # a bug: the traceback, exit status 1
        print(f"sins-testbed {args.command}: error: {message}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
