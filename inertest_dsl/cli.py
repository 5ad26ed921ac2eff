"""``inertest`` command line: check, plan, schema, run, estimate, report, catalog,
history, list, describe, fmu, lab, demo.

Exit codes: 0 clean, 1 errors (diagnostics or a failed run), 2 usage.
"""

from __future__ import annotations

import argparse
import gc
import json
import sys
from pathlib import Path

from .errors import ConfigError, InertestError

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2


def _fmt_time(s: float) -> str:
    s = float(s)
    if s < 60:
        return f"{s:.1f} s"
    h, rem = divmod(int(round(s)), 3600)
    m, sec = divmod(rem, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m}:{sec:02d}"


def cmd_check(args) -> int:
    # the imports and checks of a check command allocate what lives until it returns: garbage
    # collection meanwhile (a tenth of a cold start) would find nothing to free
    enabled = gc.isenabled()
    gc.disable()
    try:
        return _check(args)
    finally:
        if enabled:
            gc.enable()


def _check(args) -> int:
    from .check import check_file

    worst = EXIT_OK
    for path in args.methods:
        res = check_file(path, args.rig)
        if res.sink.items:
            print(res.sink.render(), file=sys.stderr)
        n_err, n_warn = len(res.sink.errors), len(res.sink.warnings)
        if res.ok:
            what = "library" if res.is_library else "method"
            extra = ""
            if res.plan is not None:
                extra = f", {len(list(res.plan.commands()))} steps, about {_fmt_time(res.plan.duration)}"
            print(f"{path}: ok ({what}{extra}; {n_warn} warning(s))")
            _print_soak_notes(res.plan, args.rig)
            seen = set()
            for info in res.observability.values():
                key = (info["procedure"], info["rank"], info["columns"], round(info["condition"], 6),
                       tuple(info["unobservable"]))
                if key in seen:
                    continue
                seen.add(key)
                print(f"  {info['procedure']}: design rank {info['rank']}/{info['columns']}, "
                      f"condition {info['condition']:.3g}"
                      + (f", unobservable: {', '.join(info['unobservable'])}"
                         if info["unobservable"] else ""))
                if info.get("predicted_u"):
                    from .cli_run import report

                    parts = []
                    for name, u in info["predicted_u"].items():
                        _, us, unit = report(0.0, u, info["units"].get(name, ""))
                        parts.append(f"{name} {us} {unit}")
                    print("    predicted u (noise prior): " + ", ".join(parts))
        else:
            print(f"{path}: {n_err} error(s), {n_warn} warning(s)", file=sys.stderr)
            worst = EXIT_ERRORS
    return worst


def _print_soak_notes(plan, rig_path) -> None:
    """Say when soak times are a rough rule because the rig file has no thermal model."""
    if plan is None or rig_path is None:
        return
    from .check.soak_model import plan_notes
    from .rigfile import load_rig

    for line in plan_notes(plan, load_rig(rig_path)):
        print(f"  {line}")


def _describe(step) -> str:
    d = step.model_dump(exclude={"where", "section", "call", "duration", "t_start", "op"})
    from .units import display

    parts = []
    for k, v in d.items():
        if v is None or v == {} or v == []:
            continue
        if isinstance(v, float) and k in ("angle", "rate", "setpoint", "target", "ramp"):
            pass
        elif k in ("angle", "rate", "setpoint", "target", "ramp"):
            parts.append(f"{k}={v}")
            continue
        if k in ("angle",):
            v = display(v, "angle")
        elif k in ("rate",) and step.op != "spin":
            v = display(v, "angular_rate")
        elif k in ("setpoint", "target"):
            v = display(v, "temperature")
        elif k == "ramp":
            v = display(v, "temperature_rate")
        elif k in ("seconds", "hold", "timeout", "window", "interval"):
            v = _fmt_time(v)
        elif k == "C_b_p":
            continue
        elif k == "tags":
            v = ", ".join(f"{a}={display(b, 'angle') if a == 'angle' else b}" for a, b in v.items())
        elif k == "nominal":
            continue
        elif k == "method_text":
            continue
        parts.append(f"{k}={v}")
    return " ".join(parts)


def cmd_plan(args) -> int:
    from .check import check_file

    res = check_file(args.method, args.rig)
    if res.sink.items:
        print(res.sink.render(), file=sys.stderr)
    if not res.ok or res.plan is None:
        print(f"{args.method}: no plan: the method has errors", file=sys.stderr)
        return EXIT_ERRORS
    plan = res.plan
    if args.json:
        print(plan.model_dump_json(indent=2))
        return EXIT_OK
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"{plan.title} — {plan.version}", show_lines=False)
    for col in ("#", "t", "section", "step", "duration", "where"):
        table.add_column(col, justify="right" if col in ("#", "t", "duration") else "left")
    for i, s in enumerate(plan.commands(), 1):
        table.add_row(str(i), _fmt_time(s.t_start), s.section, f"{s.op} {_describe(s)}",
                      _fmt_time(s.duration), f"{Path(s.where.file).name}:{s.where.line}")
    console = Console(width=160)
    console.print(table)
    console.print(f"total duration about {_fmt_time(plan.duration)} ({plan.duration:.0f} s), "
                  f"{len(list(plan.commands()))} steps; method sha256 {plan.method_sha256[:12]}…, "
                  f"rig sha256 {plan.rig_sha256[:12]}…")
    _print_soak_notes(plan, args.rig)
    return EXIT_OK


def cmd_schema(args) -> int:
    if args.what == "rig":
        from .rigfile import rig_schema

        print(json.dumps(rig_schema(), indent=2))
    elif args.what == "plan":
        from .plan import plan_schema

        print(json.dumps(plan_schema(), indent=2))
    else:
        from . import records

        print(json.dumps(records.schema(args.what), indent=2))
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    p = argparse.ArgumentParser(
        prog="inertest", description="Check, plan and run test methods for inertial instruments; "
                                     "estimate, report, catalog and compare the results.")
    p.add_argument("--version", action="version", version=f"inertest {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("check", help="check methods (syntax, names, units, rig envelope)")
    c.add_argument("methods", nargs="+")
    c.add_argument("--rig", help="rig file (TOML); without it, binding and envelope are skipped")
    c.set_defaults(func=cmd_check)
    pl = sub.add_parser("plan", help="print the expanded plan with times")
    pl.add_argument("method")
    pl.add_argument("--rig", required=True)
    pl.add_argument("--json", action="store_true", help="emit the plan as JSON")
    pl.set_defaults(func=cmd_plan)
    sc = sub.add_parser("schema", help="print a JSON Schema")
    sc.add_argument("what", choices=["rig", "plan", "record", "results"])
    sc.set_defaults(func=cmd_schema)
    try:
        from . import cli_run

        cli_run.add_commands(sub)
    except ImportError:  # execution spine not installed
        pass
    from . import cli_catalog, cli_list, cli_predict, cli_report, cli_resume

    cli_resume.add_commands(sub)
    cli_report.add_commands(sub)
    cli_catalog.add_commands(sub)
    cli_list.add_commands(sub)
    cli_predict.add_commands(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["check"] and gc.isenabled():  # from the imports on: see cmd_check
        gc.disable()
        try:
            return _main(argv)
        finally:
            gc.enable()
    return _main(argv)


def _main(argv: list[str]) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:
        return EXIT_USAGE if e.code not in (0, None) else EXIT_OK
    try:
        return int(args.func(args) or 0)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_ERRORS
    except InertestError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_ERRORS
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_ERRORS
    except BrokenPipeError:
        return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
