"""The ``sins-testbed`` command line (DESIGN.md §5).

Each sub-command parses its arguments, calls one orchestrating function and
prints a short result. Bad input of any kind ends in a one-line message on
stderr and exit status 2; nothing a user can do should produce a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys

from pydantic import ValidationError

from sinsalign.errors import InputError

EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """argparse whose errors are one line, like every other error here."""

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _cmd_list(args):
    from aircraft_scenarios import list_builtin
    from aircraft_scenarios.envelope import ENVELOPES
    from sinsalign.transfer import SCHEMES
    from sinsalign.sensors import GRADES
    from testbed.campaigns.studies import STUDIES

    print("scenarios:")
    for s in list_builtin():
        print(f"  {s['name']:14s} {s['aircraft']:6s} {s['description']}")
    print("aircraft:")
    for e in ENVELOPES.values():
        where = " and ".join(w for w, ok in (("in flight", e.airborne), ("on the ground", e.ground)) if ok)
        print(f"  {e.name:6s} {where}")
    print("IMU grades:")
    for g in GRADES.values():
        print(f"  {g.name:11s} gyro bias {g.gyro_bias_dph:g} deg/h, accel bias "
              f"{g.accel_bias_ug:g} ug, ARW {g.arw_deg_rth:g} deg/sqrt(h), "
              f"VRW {g.vrw_ug_rthz:g} ug/sqrt(Hz)")
    print("alignment methods (align): coarse, pi, kf")
    print("matching schemes (transfer):", ", ".join(SCHEMES))
    print("studies:", ", ".join(STUDIES))
    return 0


def _cmd_align(args):
    from testbed.commands.align import run_align

    summary = run_align(args.imu, lat_deg=args.lat_deg, lon_deg=args.lon_deg, h_m=args.h_m,
                        method=args.method, grade=args.grade, out_dir=args.out,
                        filter_period_s=args.filter_period_s,
                        base_motion_mps=args.base_motion_mps)
    print(json.dumps({k: summary[k] for k in ("method", "pitch_deg", "roll_deg", "yaw_deg")
                      if k in summary}))
    print(f"wrote {args.out}")
    return 0


def _cmd_fly(args):
    from aircraft_scenarios import apply_overrides, load_scenario
    from testbed.commands.fly import run_fly

    spec = apply_overrides(load_scenario(args.scenario), args.set or [])
    summary = run_fly(spec, args.out, overwrite=args.overwrite)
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
    from testbed.commands import transfer as tr

    files = (args.master_nav, args.master_imu, args.slave_imu)
    if args.run_dir is not None:
        if any(f is not None for f in files) or args.lever_arm_m is not None:
            raise InputError("give either RUN_DIR or --master-nav/--master-imu/--slave-imu/"
                             "--lever-arm-m, not both")
        inputs = tr.inputs_from_run_dir(args.run_dir)
        if args.grade is not None:
            inputs.slave_grade = args.grade
    else:
        missing = [n for n, v in zip(("--master-nav", "--master-imu", "--slave-imu",
                                      "--lever-arm-m"), (*files, args.lever_arm_m)) if v is None]
        if missing:
            raise InputError(f"missing {', '.join(missing)} (or give a fly RUN_DIR)")
        inputs = tr.inputs_from_files(*files, args.lever_arm_m, args.grade or "tactical",
                                      args.master_grade)
    if (args.flexure_sigma_arcmin is None) != (args.flexure_tau_s is None):
        raise InputError("give both --flexure-sigma-arcmin and --flexure-tau-s, or neither")
    if args.flexure_sigma_arcmin is not None:
        inputs.flexure = tr.flexure_model(args.flexure_sigma_arcmin, args.flexure_tau_s)
    if args.flexure != "none" and inputs.flexure is None and args.run_dir is None:
        raise InputError(f"--flexure {args.flexure} needs the flexure statistics: give "
                         "--flexure-sigma-arcmin and --flexure-tau-s, or --flexure none")
    if args.vibration_accel_rms_mps2 is not None or args.vibration_rate_rms_dps is not None:
        inputs.vibration = tr.broadband_vibration(args.vibration_accel_rms_mps2 or 0.0,
                                                  args.vibration_rate_rms_dps or 0.0)
    result = tr.run_transfer(inputs, args.scheme, args.filter_period_s,
                             flexure_handling=args.flexure, measurement=args.measurement)
    options = {"scheme": args.scheme, "filter_period_s": args.filter_period_s,
               "flexure": args.flexure, "measurement": args.measurement,
               "vibration_accel_rms_mps2": args.vibration_accel_rms_mps2,
               "vibration_rate_rms_dps": args.vibration_rate_rms_dps}
    summary = tr.write_transfer(result, inputs, args.out, options)
    keys = ("mu_arcmin", "sigma_mu_arcmin", "mu_error_arcmin")
    print(json.dumps({k: summary[k] for k in keys if k in summary}))
    print(f"wrote {args.out}")
    return 0


def _cmd_campaign(args):
    from testbed.campaigns.spec import load_campaign
    from testbed.campaigns.runner import run_campaign

    result = run_campaign(load_campaign(args.campaign), args.out, workers=args.workers,
                          cluster=args.cluster)
    print(f"{result.total} runs: {result.skipped} already done, {result.ok} ok, "
          f"{result.failed} failed")
    print(f"wrote {args.out}")
    return 0


def _cmd_study(args):
    from testbed.campaigns.studies import run_study

    for path in run_study(args.name, args.out, quick=args.quick, workers=args.workers,
                          cluster=args.cluster):
        print(f"wrote {path / 'report.html'} and {path / 'report.pdf'}")
    return 0


def _cmd_report(args):
    from reports import write_report

    html, pdf = write_report(args.dir)
    print(f"wrote {html} and {pdf}")
    return 0


def _add_campaign_commands(sub):
    """The ``campaign``, ``study`` and ``report`` sub-commands (DESIGN.md section 5)."""
    from testbed.campaigns.studies import STUDIES

    def execution(s):
        s.add_argument("--out", required=True, help="campaign / study directory (reused to resume)")
        s.add_argument("--workers", type=int, default=None,
                       help="local worker processes (default: all cores)")
        s.add_argument("--cluster", default=None, metavar="ADDR",
                       help="run on the Dask scheduler at ADDR (e.g. tcp://host:8786)")

    s = sub.add_parser("campaign", help="run a campaign file (resumable)")
    s.add_argument("campaign", help="campaign TOML file")
    execution(s)
    s.set_defaults(func=_cmd_campaign)

    s = sub.add_parser("study", help="run a built-in study and write its report")
    s.add_argument("name", help=f"study name ({', '.join(STUDIES)}) or 'all'")
    s.add_argument("--quick", action="store_true", help="small size (seconds, not minutes)")
    execution(s)
    s.set_defaults(func=_cmd_study)

    s = sub.add_parser("report", help="report.html and report.pdf of stored results")
    s.add_argument("dir", help="study or campaign directory")
    s.set_defaults(func=_cmd_report)


def build_parser():
    p = _Parser(prog="sins-testbed",
                description="Strapdown INS alignment testbed: JSBSim flights, IMU synthesis, "
                            "static and transfer alignment, study reports.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    s = sub.add_parser("list", help="built-in scenarios, aircraft, IMU grades, methods")
    s.set_defaults(func=_cmd_list)

    s = sub.add_parser("align", help="static-base alignment of an IMU file")
    s.add_argument("imu", help="IMU file (.csv or .parquet, DESIGN.md format)")
    s.add_argument("--lat-deg", type=float, required=True, help="latitude [deg]")
    s.add_argument("--lon-deg", type=float, default=0.0, help="longitude [deg]")
    s.add_argument("--h-m", type=float, default=0.0, help="height above the ellipsoid [m]")
    s.add_argument("--method", required=True, choices=("coarse", "pi", "kf"))
    s.add_argument("--grade", default="navigation", help="the filter's sensor model")
    s.add_argument("--filter-period-s", type=float, default=None,
                   help="Kalman filter period [s] (kf only; default 0.1 s)")
    s.add_argument("--base-motion-mps", type=float, default=None,
                   help="velocity jitter of the base [m/s] (kf only; default: estimated)")
    s.add_argument("--out", required=True, help="output directory")
    s.set_defaults(func=_cmd_align)

    s = sub.add_parser("transfer", help="transfer alignment of a slave IMU to a master INS")
    s.add_argument("run_dir", nargs="?", default=None,
                   help="a fly run directory (instead of the four file options)")
    s.add_argument("--master-nav", help="master navigation solution (trajectory format)")
    s.add_argument("--master-imu", help="master IMU increments")
    s.add_argument("--slave-imu", help="slave IMU increments")
    s.add_argument("--lever-arm-m", type=_vec3, metavar="X,Y,Z",
                   help="master to slave lever arm, master-body axes [m]")
    s.add_argument("--scheme", required=True, help="matching scheme (see `list`)")
    s.add_argument("--filter-period-s", type=float, required=True, help="filter period [s]")
    s.add_argument("--grade", default=None,
                   help="slave IMU grade of the filter model (default: the run's, or tactical)")
    s.add_argument("--master-grade", default="navigation", help="master IMU grade")
    s.add_argument("--flexure", choices=("none", "noise", "states"), default="noise",
                   help="flexure as measurement noise (default), as states, or ignored")
    s.add_argument("--flexure-sigma-arcmin", type=_vec3, metavar="X,Y,Z",
                   help="dynamic flexure sigma per master-body axis [arcmin] (default: the run's)")
    s.add_argument("--flexure-tau-s", type=_vec3, metavar="X,Y,Z",
                   help="flexure correlation time per axis [s]")
    s.add_argument("--measurement", choices=("average", "sample"), default="average",
                   help="measurements averaged over the filter period or sampled")
    s.add_argument("--vibration-accel-rms-mps2", type=float, default=None,
                   help="the slave's broadband vibration, acceleration RMS per axis [m/s^2] "
                        "(5-30 Hz; replaces the run's vibration)")
    s.add_argument("--vibration-rate-rms-dps", type=float, default=None,
                   help="the slave's broadband vibration, angular-rate RMS per axis [deg/s]")
    s.add_argument("--out", required=True, help="output directory")
    s.set_defaults(func=_cmd_transfer)

    s = sub.add_parser("fly", help="fly a scenario and synthesise its IMU data")
    s.add_argument("scenario", help="TOML file or built-in name (see `list`)")
    s.add_argument("--out", required=True, help="run directory to write")
    s.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scenario field (repeatable), e.g. duration_s=60")
    s.add_argument("--overwrite", action="store_true", help="replace an existing run directory")
    s.set_defaults(func=_cmd_fly)

    _add_campaign_commands(sub)
    return p


def main(argv=None):
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, or a usage error already printed in one line
        return exc.code
    try:
        return args.func(args)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(x) for x in err["loc"]) or "input"
        print(f"sins-testbed {args.command}: error: {where}: {err['msg']}", file=sys.stderr)
    except (InputError, ValueError, FileNotFoundError) as exc:
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        print(f"sins-testbed {args.command}: error: {message}", file=sys.stderr)
    except KeyboardInterrupt:
        print(f"sins-testbed {args.command}: interrupted", file=sys.stderr)
        return 130
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
