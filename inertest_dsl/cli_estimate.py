"""``inertest estimate``: a procedure's estimator on a CSV of readings, without a method."""

from __future__ import annotations

import json
import sys
from typing import Any

from .console import report
from .errors import ConfigError
from .tables import read_csv
from .units import UnitError, split_quantity, unit_info

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2


def cmd_estimate(args, rest: list[str]) -> int:
    from .estimates import estimator, estimator_ids

    try:
        spec = estimator(args.procedure)
    except KeyError:
        print(f"error: unknown estimator '{args.procedure}' (known: {', '.join(estimator_ids())})",
              file=sys.stderr)
        return EXIT_USAGE
    if args.help:
        print(f"inertest estimate {spec.id} --data FILE.csv [--set name=value ...] [--json]\n")
        print(spec.doc + "\n")
        print("CSV columns (header 'name [unit]'; values converted to SI):")
        for k, v in spec.columns.items():
            print(f"  {k:<18} {v.description}")
        print("\nparameters (--set name=value, with a unit where it has one):")
        for k, v in spec.params.items():
            print(f"  {k:<18} {v}")
        print("\noutputs:")
        for k, v in spec.outputs.items():
            print(f"  {k:<28} {v}")
        return EXIT_OK
    if not args.data:
        print("error: --data FILE.csv is required", file=sys.stderr)
        return EXIT_USAGE
    if spec.kind == "derived":
        print(f"error: {spec.id} works on earlier results, not on readings; run it from a "
              "method", file=sys.stderr)
        return EXIT_USAGE
    rows = read_csv(args.data)
    kwargs = {}
    for item in args.set or []:
        k, sep, v = item.partition("=")
        if not sep:
            raise ConfigError(f"--set {item!r}: expected name=value")
        if k not in spec.params:
            raise ConfigError(f"--set {k}: {spec.id} has no parameter '{k}' "
                              f"(has: {', '.join(spec.params)})")
        kwargs[k] = _value(v, f"--set {k}")
    est = spec.func(rows, **kwargs)
    if args.json:
        print(json.dumps({"procedure": est.procedure,
                          "parameters": {p.name: {"value": p.value, "unit": p.unit, "u": p.u}
                                         for p in est.parameters.values()},
                          "flags": list(est.flags), "residual_rms": est.residual_rms}, indent=2))
    else:
        for p in est.parameters.values():
            v, u, unit = report(p.value, p.u, p.unit)
            print(f"{p.name:<28} {v:>14} ± {u:<8} {unit}  {' '.join(p.flags)}")
        if est.flags:
            print("flags:", ", ".join(est.flags))
    return EXIT_OK


def _value(text: str, where: str) -> Any:
    t = text.strip()
    if t.lower() in ("true", "false"):
        return t.lower() == "true"
    q = split_quantity(t)
    if q is None:
        return t
    value, unit = q
    if not unit:
        return value
    try:
        info = unit_info(unit)
    except UnitError:
        raise ConfigError(f"{where}: unknown unit '{unit}'") from None
    return value * info.factor + info.offset



def add_estimate_command(sub) -> None:
    """Register the ``estimate`` subcommand on the CLI's subparsers."""
    e = sub.add_parser("estimate", add_help=False,
                       help="estimate a procedure's parameters from a CSV of readings")
    e.add_argument("procedure")
    e.add_argument("--data")
    e.add_argument("--set", action="append", metavar="NAME=VALUE")
    e.add_argument("--json", action="store_true")
    e.add_argument("-h", "--help", action="store_true")
    e.set_defaults(func=lambda a: cmd_estimate(a, []))
