"""``inertest predict``: Monte-Carlo dry runs of a method with truths drawn from the rig's priors."""

from __future__ import annotations

import json
import sys
from typing import Any

from .errors import ConfigError

EXIT_OK, EXIT_ERRORS = 0, 1


def cmd_predict(args: Any) -> int:
    """Check the method, run ``--trials`` dry runs, print the figures (or JSON)."""
    from .cli_run import _parse_dut, checked_plan
    from .predict import predict
    from .rigfile import load_rig

    plan = checked_plan(args.method, args.rig, "predicted")
    if plan is None:
        return EXIT_ERRORS
    rf = load_rig(args.rig)
    if not any(rf.devices[d].priors for d in {r.device for r in plan.roles}):
        print(f"{args.rig}: no [devices.X.priors] for the devices this method binds: every "
              f"trial draws the same truth (only the noise varies)", file=sys.stderr)

    def progress(done: int, total: int) -> None:
        if not args.json and sys.stderr.isatty():
            print(f"\r{done}/{total} trials", end="", file=sys.stderr, flush=True)

    if args.workers < 1:
        raise ConfigError(f"--workers must be at least 1, got {args.workers}")
    pred = predict(plan, rf, args.trials, seed=args.seed, dut=_parse_dut(args.dut) or None,
                   scheduler=args.scheduler, workers=args.workers, progress=progress)
    if not args.json and sys.stderr.isatty():
        print(file=sys.stderr)
    if args.json:
        print(json.dumps(pred.to_json(), indent=2))
    else:
        _print(pred)
    return EXIT_OK if not pred.failed else EXIT_ERRORS


def _g(x: float | None, fmt: str = ".3g") -> str:
    return "-" if x is None else format(x, fmt)


def _print(pred: Any) -> None:
    from rich.console import Console
    from rich.table import Table

    con = Console(width=150)
    con.print(f"{len(pred.trials)} trials ({len(pred.failed)} not completed) in "
              f"{pred.wall:.1f} s on {pred.scheduler}")
    t = Table(title="estimates: predicted u against the spread of the trials (error against "
                    "the injected value where the rig labels it, else the value)")
    for col in ("estimate", "parameter", "n", "predicted u", "spread", "bias", "unit",
                "k=2 coverage"):
        t.add_column(col, justify="left" if col in ("estimate", "parameter", "unit")
                     else "right")
    for p in pred.parameters:
        t.add_row(p.label, p.name, str(p.n), _g(p.u_predicted), _g(p.spread), _g(p.bias),
                  p.unit, _g(p.coverage_k2, ".1%"))
    con.print(t)
    if pred.criteria:
        c = Table(title="criteria: probability of each outcome")
        for col in ("criterion", "PASS", "MARGINAL", "FAIL", "ERROR", "false accept",
                    "false reject"):
            c.add_column(col, justify="left" if col == "criterion" else "right")
        for s in pred.criteria:
            c.add_row(s.text, *(_g(s.outcomes[o], ".1%") for o in
                                ("PASS", "MARGINAL", "FAIL", "ERROR")),
                      _g(s.false_accept, ".2%"), _g(s.false_reject, ".2%"))
        con.print(c)
    for f in sorted({t.fault or "" for t in pred.failed})[:5]:
        con.print(f"[red]not completed:[/red] {f}")


def add_commands(sub: Any) -> None:
    p = sub.add_parser("predict", help="Monte-Carlo dry runs: predicted u, spread, coverage and "
                                       "the probability of each criterion outcome")
    p.add_argument("method")
    p.add_argument("--rig", required=True, help="rig file; its [devices.X.priors] are drawn")
    p.add_argument("--trials", type=int, default=200, help="number of dry runs (default 200)")
    p.add_argument("--seed", type=int, default=1, help="master seed of the trials (default 1)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="dask scheduler address (tcp://host:8786), or 'serial' for this "
                        "process; default: a local cluster of --workers processes")
    p.add_argument("--workers", type=int, default=2,
                   help="worker processes of the local cluster (default 2)")
    p.add_argument("--dut", action="append", default=[], metavar="NAME=VALUE")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    p.set_defaults(func=cmd_predict)
