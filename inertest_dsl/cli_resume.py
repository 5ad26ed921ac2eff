"""``inertest resume RUN_DIR`` and ``inertest show RUN_DIR``: continue or read a run folder.

A resume reads the run's journal, checks that the method, the rig file, the procedure files and
the DUT are the ones the run started with (one line naming what changed), and continues the run
after its last completed step on the same run folder: the executor replays the finished steps
without touching the rig, re-establishes what physics demands (mount, setpoints and soaks, axis
positions and rates), then goes on. The journal is appended to and the record shows the
interruption and the resume.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the pydantic documents load when a run is resumed, not to build the CLI
    from .documents import ResumeLog, RunStart, StepDone
from .errors import ConfigError

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2


def resume_log(state: Any, limit: int) -> ResumeLog:
    """What the run had done, for the executor: finished steps, their rows, the run clock."""
    from .documents import ResumeLog

    start: RunStart = state.start
    done = state.done_steps(limit)
    readings: dict[int, dict] = {}
    for n, r in state.readings.items():
        if n <= done:
            readings[n] = dict(r.row)
    steps: list[StepDone] = list(state.steps.values()) + list(state.restores)
    t_virtual = max((s.t_stop for s in steps if s.n <= done), default=0.0)
    return ResumeLog(run_id=start.run_id, method_sha256=start.method_sha256,
                     rig_sha256=start.rig_sha256, done_steps=done, readings=readings,
                     t_virtual=t_virtual)


def _sources(folder: Path) -> dict[str, Any]:
    from .journal import SOURCES_FILE

    try:
        return json.loads((folder / SOURCES_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def check_unchanged(folder: Path, start: RunStart, then: Any, now: Any,
                    dut: dict[str, str]) -> None:
    """Raise a one-line ConfigError naming what differs from the run's start."""
    from .record_build import procedure_files

    if now.method_sha256 != start.method_sha256:
        raise ConfigError(f"resume: the method file {now.method_file} changed since the run "
                          f"started (sha256 {now.method_sha256[:12]}, the run had "
                          f"{start.method_sha256[:12]})")
    if now.rig_sha256 != start.rig_sha256:
        raise ConfigError(f"resume: the rig file {now.rig_file} changed since the run started "
                          f"(sha256 {now.rig_sha256[:12]}, the run had {start.rig_sha256[:12]})")
    recorded = {p["path"]: p["sha256"] for p in _sources(folder).get("procedure_files", [])}
    for p in procedure_files(now):
        if p["path"] in recorded and recorded[p["path"]] != p["sha256"]:
            raise ConfigError(f"resume: the procedure file {p['path']} changed since the run "
                              "started")
    for k, v in dut.items():
        if start.dut.get(k) != v:
            raise ConfigError(f"resume: DUT {k} is {v!r}, the run was on "
                              f"{start.dut.get(k)!r}")
    ops_then = [s.op for s in then.commands()]
    ops_now = [s.op for s in now.commands()]
    if ops_then != ops_now:
        raise ConfigError(f"resume: the method elaborates to a different plan now "
                          f"({len(ops_now)} steps, the run had {len(ops_then)}; was inertest "
                          "upgraded?)")


def cmd_resume(args) -> int:
    from .cli_run import _parse_dut, checked_plan
    from .journal import Journal, read_journal
    from .record_build import sequence_steps
    from .records import RecordWriter, load_plan, read_run, state_of
    from .rigfile import load_rig

    folder = Path(args.run_dir)
    run = read_run(folder)
    if run.status == "completed":
        print(f"{folder}: nothing to resume: the run completed "
              f"({run.results.outcome}, {run.done_steps} steps)")
        return EXIT_OK
    journal = read_journal(folder)
    state = state_of(journal)
    start, then = state.start, load_plan(folder)
    method = args.method or start.method_file
    rig = args.rig or start.rig_file
    for what, p, flag in (("method", method, "--method"), ("rig", rig, "--rig")):
        if not Path(p).is_file():
            raise ConfigError(f"resume: the run's {what} file {p} is not here (run from the "
                              f"folder the run started in, or pass {flag} PATH)")
    plan = checked_plan(method, rig, "resumed")
    if plan is None:
        return EXIT_ERRORS
    given = _parse_dut(args.dut)
    check_unchanged(folder, start, then, plan, given)
    log = resume_log(state, sequence_steps(plan))
    if log.done_steps == 0 and not state.steps:
        print(f"resume {start.run_id}: nothing was done yet; starting from step 1")
    elif state.done_steps() >= log.done_steps == sequence_steps(plan):
        print(f"resume {start.run_id}: the sequence was complete (steps 1..{state.done_steps()} "
              f"of {start.n_steps} done, stopped in the teardown); running the teardown again "
              f"from its start (step {log.done_steps + 1})")
    else:
        print(f"resume {start.run_id}: steps 1..{log.done_steps} of {start.n_steps} were done; "
              f"continuing with step {log.done_steps + 1}")
    # a simulated rig gets fresh noise: re-using the seed would repeat the first stretch's noise
    seed = None if start.seed is None else start.seed + 1000 * len(state.segments)
    journal_sub = Journal.for_plan(folder, plan, resume=True,
                                   fsync_interval=0.5 if start.simulated else 0.0)
    writer = RecordWriter(folder, plan, prior=zip(journal.docs, journal.utc),
                          operator=args.operator)
    from . import api
    from .report import ReportWriter

    opened = None
    if start.truth and not api.uses_drivers(load_rig(rig), args.path):
        opened = _simulated_rig(api, rig, args, seed, start.truth, api.plan_devices(plan))
    try:
        result = api.run_method(plan, opened or rig, dut=dict(start.dut), seed=seed,
                                truth=args.truth,
                                callbacks=[journal_sub, writer, ReportWriter(folder)],
                                path=args.path, operator_name=args.operator or start.operator,
                                yes=args.yes, time_scale=args.time_scale, build=args.build,
                                run_id=start.run_id, resume=log)
    finally:
        if opened is not None:
            opened.close()
    final = read_run(folder)
    _print_summary(final)
    print(f"run record: {folder}")
    if not args.no_catalog:
        from .catalog import add_run, catalog_url

        add_run(folder, catalog_url(args.catalog, folder.parent))
    if result.status != "completed":
        print(f"run {result.status}: {result.fault}", file=sys.stderr)
        return EXIT_ERRORS
    return EXIT_OK if final.results.outcome in ("PASS", "NONE", "MARGINAL") else EXIT_ERRORS


def _simulated_rig(api: Any, rig: str, args: Any, seed: int | None, truth: dict,
                   devices: frozenset[str]) -> Any:
    """Open the simulated rig; its injected truth must be the run's (same ``--truth``)."""
    opened = api.open_rig(rig, args.path, seed=seed, truth_file=args.truth, build=args.build,
                          devices=devices)
    now = json.loads(json.dumps(getattr(opened, "truth", {}), default=str))
    if now != json.loads(json.dumps(truth, default=str)):
        opened.close()
        raise ConfigError("resume: the simulated rig's truth differs from the run's (pass "
                          "--truth FILE as the run had it)")
    return opened


def _print_summary(run: Any) -> None:
    from .cli_run import report

    r = run.record
    print(f"{r.run_id}: {r.status}, steps {run.done_steps}/{run.n_steps} done"
          + ("" if run.final else " (rebuilt from the journal)"))
    for i in r.interruptions:
        during = f" in the {i['during']}" if i.get("during") else ""
        print(f"  interrupted after step {i['after_step']}{during} at {i['at_utc']} ({i['how']})"
              + (f"; resumed {i['resumed_utc']} from step {i['resumed_from_step']}"
                 if i["resumed_utc"] else "; not resumed"))
    for e in run.results.estimates:
        idx = "" if e.index is None else f"[{e.index_in_method_unit or e.index}]"
        for p in e.parameters:
            if p.value is None or p.u is None:
                print(f"  {e.target}{idx}.{p.name:<24} (not finite)")
                continue
            v, u, unit = report(p.value, p.u, p.unit)
            print(f"  {e.target}{idx}.{p.name:<24} {v:>14} ± {u:<8} {unit}")
    for c in run.results.criteria:
        print(f"  {c.outcome:<8} {c.text}")
    if run.results.criteria:
        print(f"  overall {run.results.outcome}")


def cmd_show(args) -> int:
    from .records import read_run, rebuild_from_journal

    run = read_run(args.run_dir)
    if args.write and not run.final:
        run = rebuild_from_journal(args.run_dir, write=True)
        print(f"wrote record.json and results.json from the journal of {args.run_dir}")
    if args.json:
        print(json.dumps({"record": json.loads(run.record.model_dump_json()),
                          "results": json.loads(run.results.model_dump_json())}, indent=2))
        return EXIT_OK
    _print_summary(run)
    return EXIT_OK


def add_commands(sub) -> None:
    r = sub.add_parser("resume", help="continue an interrupted run from its last completed step")
    r.add_argument("run_dir")
    r.add_argument("--method", help="the method file (default: the path the run recorded)")
    r.add_argument("--rig", help="the rig file (default: the path the run recorded)")
    r.add_argument("--dut", action="append", default=[], metavar="NAME=VALUE",
                   help="the DUT mounted now; must match the run's")
    r.add_argument("--truth", help="truth file (TOML), as the run had it (simulated rigs)")
    r.add_argument("--operator")
    r.add_argument("--path", choices=["auto", "fmu", "drivers"], default="auto")
    r.add_argument("--time-scale", type=float, default=1.0)
    r.add_argument("--yes", action="store_true",
                   help="answer every prompt (only for methods that say 'unattended allowed')")
    r.add_argument("--no-build", dest="build", action="store_false",
                   help="do not (re)build the FMUs first")
    r.add_argument("--catalog", metavar="URL",
                   help="catalog to add the run to (default: the run folder's parent's "
                        "catalog.sqlite)")
    r.add_argument("--no-catalog", action="store_true", help="do not add the run to a catalog")
    r.set_defaults(func=cmd_resume)
    s = sub.add_parser("show", help="what a run folder holds (finished, aborted or killed)")
    s.add_argument("run_dir")
    s.add_argument("--json", action="store_true")
    s.add_argument("--write", action="store_true",
                   help="write record.json/results.json of a killed run from its journal")
    s.set_defaults(func=cmd_show)
