"""CLI commands of the execution spine: run, lab serve, fmu build, demo (estimate: cli_estimate).

``run`` and ``demo`` are thin: the run path is :func:`inertest_dsl.api.run_method`; here are
only the arguments and the console. The lab and FMU commands find the rig packages by name at
run time, so the core has no import of a rig package.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from pathlib import Path
from typing import Any

from .cli_estimate import add_estimate_command
from .errors import ConfigError, InertestError, ProcedureError

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2
REPO = Path(__file__).resolve().parent.parent

def _rig_module(name: str):
    return importlib.import_module(name)


def checked_plan(method: str, rig: str | None, verb: str):
    """Check ``method`` against ``rig``, print its diagnostics; the Plan, or None on errors."""
    from . import api

    res = api.check_file(method, rig)
    if res.sink.items:
        print(res.sink.render(), file=sys.stderr)
    if not res.ok or res.plan is None:
        print(f"{method}: not {verb}: the method has errors (nothing was sent to the rig)",
              file=sys.stderr)
        return None
    return res.plan


def _parse_dut(items: list[str]) -> dict[str, str]:
    out = {}
    for it in items or []:
        k, sep, v = it.partition("=")
        if not sep or not k:
            raise ConfigError(f"--dut {it!r}: expected name=value, e.g. --dut serial=123")
        out[k.strip()] = v.strip()
    return out


def cmd_run(args) -> int:
    """``inertest run``: check, then :func:`inertest_dsl.api.run_method` with the console."""
    try:
        return _cmd_run(args)
    except (InertestError, KeyboardInterrupt):
        raise  # one-line messages from cli.main
    except Exception as e:  # noqa: BLE001 - never a traceback (the run path records its own)
        print(f"error: unexpected {type(e).__name__}: {e}", file=sys.stderr)
        return EXIT_ERRORS


def _cmd_run(args) -> int:
    from . import api
    from .console import ConsoleSummary, ProgressDisplay, console_ask

    plan = checked_plan(args.method, args.rig, "run")
    if plan is None:
        return EXIT_ERRORS
    dut = _parse_dut(args.dut)
    quiet = getattr(args, "quiet", False)
    display = ProgressDisplay(plan) if not quiet and sys.stdout.isatty() else None
    summary = ConsoleSummary(quiet, console=display.console if display else None)
    try:
        with display if display is not None else _nothing():
            result = api.run_method(
                plan, args.rig, dut=dut, out=args.out, seed=args.seed, truth=args.truth,
                callbacks=(summary,), path=getattr(args, "path", "auto"),
                operator_name=args.operator, yes=getattr(args, "yes", False),
                time_scale=getattr(args, "time_scale", 1.0), build=getattr(args, "build", True),
                progress=display.callback if display else None,
                ask=console_ask(display.console) if display else None,
                on_open=summary.bind_rig)
    except api.UsageError as e:
        print(f"error: {e.hint}", file=sys.stderr)
        return EXIT_USAGE
    if display is None and not quiet:
        rtf = result.t_virtual / max(result.wall, 1e-9)
        print(f"{len(result.steps)} steps, virtual {result.t_virtual:.0f} s, wall "
              f"{result.wall:.2f} s, real-time factor {rtf:,.0f}×")
    if result.folder is None or not (result.folder / "record.json").is_file():
        print(f"error: the run record was not written ({result.fault})", file=sys.stderr)
        return EXIT_ERRORS
    print(f"run record: {result.folder}")
    if (result.folder / "report.html").is_file():
        print(f"report: {result.folder / 'report.html'}")
    if not getattr(args, "no_catalog", False):
        from .catalog import add_run, catalog_url

        add_run(result.folder, catalog_url(getattr(args, "catalog", None), args.out))
    if result.status != "completed":
        print(f"run {result.status}: {result.fault}", file=sys.stderr)
        return EXIT_ERRORS
    if result.fault:
        print(f"warning: {result.fault}", file=sys.stderr)
    return EXIT_OK if result.outcome in ("PASS", "NONE", "MARGINAL") else EXIT_ERRORS


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def cmd_lab_serve(args) -> int:
    import tomllib

    from .rigfile import load_rig

    rigfile = load_rig(args.rig)
    devices = tomllib.loads(rigfile.text).get("devices", {})
    lab_mod = _rig_module("rigs.simulators.lab")
    kw: dict[str, Any] = {}
    bridge = None
    if args.fmu:
        bridge = _rig_module("rigs.simulators.fmu_bridge").FmuBridge.from_rig(rigfile,
                                                                              seed=args.seed)
        kw["physics"] = bridge.physics_for(devices)
    operator = None
    with lab_mod.Lab.from_config(devices, time_scale=args.time_scale, source=args.rig, **kw) as lab:
        resources = dict(lab.resources)
        if bridge is not None:
            bridge.attach(lab.clock)
            operator = _rig_module("rigs.simulators.operator_server").OperatorServer(
                bridge.mount).start()
            resources["virtual_operator"] = operator.resource
        for dev_id, res in resources.items():
            dialect = lab.dialects[dev_id].name if dev_id in lab.dialects else "(remounts)"
            print(f"{dev_id:<16} {dialect:<16} {res}", flush=True)
        if args.write_rig:
            text = rigfile.text.rstrip() + "\n\n[resources]   # written by inertest lab serve\n"
            text += "".join(f'{k} = "{v}"\n' for k, v in resources.items())
            Path(args.write_rig).write_text(text, encoding="utf-8")
            print(f"rig file bound to the lab: {args.write_rig}", flush=True)
        try:
            t_end = None if args.duration is None else time.monotonic() + args.duration
            while t_end is None or time.monotonic() < t_end:
                time.sleep(0.2)
        except KeyboardInterrupt:
            pass
        finally:
            if operator is not None:
                operator.close()
    if bridge is not None:
        bridge.close()
    print("lab stopped")
    return EXIT_OK


def cmd_fmu(args) -> int:
    build = _rig_module("rigs.fmu.build")
    models = args.models or None
    t0 = time.time()
    paths = [build.build_fmu(m, force=args.force) for m in models] if models else build.build_all()
    paths = list(paths.values() if isinstance(paths, dict) else paths)
    if getattr(args, "summary", False):
        made = [p.stem for p in paths if p.stat().st_mtime >= t0 - 1]
        kept = [p.stem for p in paths if p.stem not in made]
        where = paths[0].parent if paths else "-"
        print(f"set-up: FMUs in {where}: "
              + "; ".join(x for x in (f"built {', '.join(made)}" if made else "",
                                      f"up to date {', '.join(kept)}" if kept else "") if x))
        return EXIT_OK
    for p in paths:
        print(p)
    return EXIT_OK


def cmd_demo(args) -> int:
    ns = argparse.Namespace(method=str(REPO / "examples/methods/imu_accel_8pos.itm"),
                            rig=str(REPO / "examples/rigs/virtual.toml"), dut=["serial=DEMO-001"],
                            truth=None, seed=args.seed, out=args.out, operator="demo",
                            build=True, quiet=False, catalog=None, no_catalog=False)
    print("inertest demo: dry run of imu.accel_triad_8pos on the bundled virtual rig\n")
    return cmd_run(ns)


def add_commands(sub) -> None:
    r = sub.add_parser(
        "run", help="run a method (dry run on an FMU rig, or on real equipment)",
        description="Check the method against the rig file, then run it. The run folder "
                    "OUT/RUN_ID gets the journal, the raw data, record.json, results.json and "
                    "report.html; the run is added to the catalog. Nothing is sent to the rig "
                    "when the check finds errors.")
    r.add_argument("method", help="the method file (.itm)")
    r.add_argument("--rig", required=True, help="the rig file (TOML) to run on")
    r.add_argument("--dut", action="append", default=[], metavar="NAME=VALUE",
                   help="a DUT identity field, e.g. --dut serial=123 (repeat for more)")
    r.add_argument("--truth", metavar="FILE",
                   help="truth file (TOML) overriding the rig file's (simulated rigs)")
    r.add_argument("--seed", type=int, default=1,
                   help="noise seed of a simulated rig (default 1; recorded)")
    r.add_argument("--out", default="runs", metavar="DIR",
                   help="where run folders go (default: runs)")
    r.add_argument("--operator", metavar="NAME",
                   help="the person running the test (recorded; default: the login name)")
    r.add_argument("--quiet", action="store_true",
                   help="no progress display and no result tables")
    r.add_argument("--path", default="auto",
                   help="fmu (FMU models), drivers (real equipment), fake, or any installed "
                        "rig (auto: drivers when every device has a driver binding)")
    r.add_argument("--time-scale", type=float, default=1.0,
                   help="driver rig clock scale, to match an accelerated virtual lab")
    r.add_argument("--yes", action="store_true",
                   help="answer every prompt (only for methods that say 'unattended allowed')")
    r.add_argument("--catalog", metavar="URL",
                   help="catalog to add the run to: a SQLAlchemy URL or a SQLite file "
                        "(default: OUT/catalog.sqlite)")
    r.add_argument("--no-catalog", action="store_true", help="do not add the run to a catalog")
    r.set_defaults(func=cmd_run)
    lab = sub.add_parser("lab", help="the virtual lab: protocol simulators on loopback")
    lsub = lab.add_subparsers(dest="lab_command", required=True)
    ls = lsub.add_parser("serve", help="serve every driver-bound device of a rig file")
    ls.add_argument("rig")
    ls.add_argument("--time-scale", type=float, default=1.0)
    ls.add_argument("--fmu", action="store_true",
                    help="back the simulators with the FMU models of the devices' fmu bindings")
    ls.add_argument("--seed", type=int, default=1)
    ls.add_argument("--write-rig", help="write a copy of the rig file bound to the servers")
    ls.add_argument("--for", dest="duration", type=float, default=None,
                    help="stop after this many wall seconds (default: until Ctrl-C)")
    ls.set_defaults(func=cmd_lab_serve)
    add_estimate_command(sub)
    f = sub.add_parser("fmu", help="FMU models")
    fsub = f.add_subparsers(dest="fmu_command", required=True)
    b = fsub.add_parser("build", help="build the FMUs from their C sources")
    b.add_argument("models", nargs="*", help="models to build (default: all)")
    b.add_argument("--force", action="store_true", help="rebuild even when up to date")
    b.add_argument("--summary", action="store_true",
                   help="one line saying what was built instead of the FMU paths")
    b.set_defaults(func=cmd_fmu)
    d = sub.add_parser("demo", help="the main job: dry-run the 8-position IMU calibration")
    d.add_argument("--seed", type=int, default=1)
    d.add_argument("--out", default="runs")
    d.set_defaults(func=cmd_demo)




def __getattr__(name: str):
    # console (pydantic documents) is imported when a run prints, not to build the CLI
    if name == "report":
        from .console import report

        return report
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["add_commands", "report", "ProcedureError", "InertestError"]
