"""``inertest list`` and ``inertest describe ID``: what the installed procedures and functions are."""

from __future__ import annotations

import json
import sys

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2


def _units(unit: str) -> str:
    from .console import REPORT_UNITS

    shown = REPORT_UNITS.get(unit.replace(" ", ""), unit)
    return unit if shown == unit else f"{unit} (reported in {shown})"


def cmd_list(args) -> int:
    from .discover import estimators_without_plan, procedures, stats_functions

    procs = procedures()
    extra = estimators_without_plan(procs)
    stats = stats_functions()
    if args.json:
        print(json.dumps({"procedures": [p.to_json(procs) for p in procs], "estimators": extra,
                          "stats": stats}, indent=2))
        return EXIT_OK
    print(f"procedures ({len(procs)}; inertest describe ID for the signature and an example):")
    for p in procs:
        tb = f" [textbook {p.textbook}]" if p.textbook else ""
        print(f"  {p.id:<30} {p.title}{tb}")
        print(f"  {'':<30} outputs: {', '.join(p.outputs) or '-'}")
    if extra:
        print(f"\nestimators without a plan ({len(extra)}; inertest estimate ID --help):")
        for e in extra:
            print(f"  {e['id']:<30} {e['title']}")
            print(f"  {'':<30} outputs: {', '.join(e['outputs'])}")
    print(f"\nstats functions ({len(stats)}):")
    for s in stats:
        print(f"  {s['id']:<30} {s['summary']}")
    return EXIT_OK


def _describe_procedure(p) -> str:
    out = [p.id, "=" * len(p.id), p.title]
    if p.textbook:
        out.append(f"textbook {p.textbook}")
    out += [f"plan: {p.plan_file}:{p.line} (plugin '{p.plugin}'); estimator: {p.estimator or '-'}",
            "", "signature:", f"  {p.signature()}", "", "equipment (rig roles it needs):"]
    out += [f"  {q['name']:<14} {q['type']:<12} {q['what']}" for q in p.equipment] or ["  none"]
    out += ["", "parameters (type = dimension; defaults with their units):"]
    vals = [q for q in p.params if q["kind"] == "value"]
    out += [f"  {q['name']:<14} {q['type']:<24} "
            + (f"default {q['default']}" if q["default"] else "required") for q in vals] or ["  none"]
    out += ["", "outputs (SI unit):"]
    out += [f"  {k:<28} {_units(v)}" for k, v in p.outputs.items()] or ["  none"]
    out += ["", "example:", *("  " + line for line in p.example().splitlines())]
    if p.doc:
        out += ["", "estimator:", *("  " + line for line in p.doc.splitlines())]
    return "\n".join(out)


def cmd_describe(args) -> int:
    from .discover import find, procedures

    found = find(args.id)
    if found is None:
        ids = [p.id for p in procedures()]
        import difflib

        near = difflib.get_close_matches(args.id, ids, n=3)
        hint = f" (did you mean {', '.join(near)}?)" if near else " (inertest list shows them all)"
        print(f"error: no procedure, estimator or stats function '{args.id}'{hint}",
              file=sys.stderr)
        return EXIT_ERRORS
    kind, obj = found
    if args.json:
        print(json.dumps(obj.to_json() if kind == "procedure" else obj, indent=2))
    elif kind == "procedure":
        print(_describe_procedure(obj))
    elif kind == "estimator":
        print(f"{obj['id']} (estimator without a plan, {obj['module']})\n{obj['title']}\n\n"
              f"outputs (SI unit):\n" + "\n".join(f"  {k:<28} {_units(v)}"
                                                 for k, v in obj["outputs"].items())
              + f"\n\ninertest estimate {obj['id']} --help for its CSV columns and parameters")
    else:
        print(f"{obj['signature']}\n\n{obj['doc']}")
    return EXIT_OK


def add_commands(sub) -> None:
    ls = sub.add_parser("list", help="every installed procedure and stats function",
                        description="Every procedure of the installed procedure plugins (id, "
                                    "title, textbook section, outputs), estimators without a "
                                    "plan, and the stats functions.")
    ls.add_argument("--json", action="store_true", help="print JSON")
    ls.set_defaults(func=cmd_list)
    d = sub.add_parser("describe", help="signature, equipment, outputs and an example call",
                       description="A procedure's signature with types, units and defaults, "
                                   "the equipment it needs, its outputs and an example call "
                                   "(or a stats function's signature and documentation).")
    d.add_argument("id", help="a procedure id (accel.tumble_2pos) or stats function")
    d.add_argument("--json", action="store_true", help="print JSON")
    d.set_defaults(func=cmd_describe)
