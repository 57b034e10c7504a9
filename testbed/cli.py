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

from sinsalign.io import InputError

EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """argparse whose errors are one line, like every other error here."""

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _cmd_list(args):
    from aircraft_scenarios import list_aircraft, list_builtin
    from sinsalign.sensors import GRADES

    print("scenarios:", ", ".join(list_builtin()))
    print("aircraft: ", ", ".join(list_aircraft()))
    print("IMU grades:", ", ".join(GRADES))
    print("alignment methods (align): coarse, pi, kf")
    return 0


def _cmd_align(args):
    from testbed.align import run_align

    summary = run_align(args.imu, lat_deg=args.lat_deg, lon_deg=args.lon_deg, h_m=args.h_m,
                        method=args.method, grade=args.grade, out_dir=args.out,
                        filter_period_s=args.filter_period_s)
    print(json.dumps({k: summary[k] for k in ("method", "pitch_deg", "roll_deg", "yaw_deg")
                      if k in summary}))
    print(f"wrote {args.out}")
    return 0


def _cmd_fly(args):
    from aircraft_scenarios import apply_overrides, load_scenario
    from testbed.fly import run_fly

    spec = apply_overrides(load_scenario(args.scenario), args.set or [])
    summary = run_fly(spec, args.out)
    print(json.dumps(summary, default=str)[:2000])
    print(f"wrote {args.out}")
    return 0


def _cmd_demo(args):
    from testbed.demo import run_static_demo

    report = run_static_demo(args.out, seed=args.seed)
    print(f"wrote {report}")
    return 0


def build_parser():
    p = _Parser(prog="sins-testbed", description=__doc__.splitlines()[0])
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
    s.add_argument("--out", required=True, help="output directory")
    s.set_defaults(func=_cmd_align)

    s = sub.add_parser("fly", help="fly a scenario and synthesise its IMU data")
    s.add_argument("scenario", help="TOML file or built-in name (see `list`)")
    s.add_argument("--out", required=True, help="run directory to write")
    s.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scenario field (repeatable), e.g. duration_s=60")
    s.set_defaults(func=_cmd_fly)

    s = sub.add_parser("demo", help="static-alignment demo on simulated data, with a report")
    s.add_argument("--out", required=True, help="output directory")
    s.add_argument("--seed", type=int, default=1)
    s.set_defaults(func=_cmd_demo)
    return p


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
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
