"""``inertest catalog add DIR`` and ``inertest history SERIAL``: the run catalog and drift."""

from __future__ import annotations

import json
import sys
from pathlib import Path

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2
CATALOG_HELP = ("catalog database: a SQLAlchemy URL (postgresql://user@host/db) or a SQLite "
                "file (default: runs/catalog.sqlite)")


def cmd_catalog_add(args) -> int:
    from .catalog import Catalog, catalog_url

    cat = Catalog(catalog_url(args.catalog))
    worst = EXIT_OK
    try:
        for d in args.dirs:
            added, problems = cat.add_tree(d)
            for p in problems:
                print(f"skipped: {p}", file=sys.stderr)
                worst = EXIT_ERRORS
            if not added and not problems:
                print(f"{d}: no run folders here", file=sys.stderr)
                worst = EXIT_ERRORS
            print(f"{d}: {len(added)} run(s) indexed")
    finally:
        cat.close()
    return worst


def cmd_history(args) -> int:
    from .catalog import Catalog, catalog_url
    from .history import format_text, trends

    cat = Catalog(catalog_url(args.catalog))
    try:
        runs = cat.runs_of(args.serial)
        rows = cat.results_of(args.serial, args.parameter)
        known = cat.serials() if not runs else []
    finally:
        cat.close()
    if not runs:
        hint = f" (serials in the catalog: {', '.join(known[:20])})" if known else \
            " (the catalog is empty: index run folders with 'inertest catalog add runs')"
        print(f"no runs of DUT {args.serial!r} in the catalog{hint}", file=sys.stderr)
        return EXIT_ERRORS
    if args.parameter and not rows:
        print(f"DUT {args.serial}: no results named {args.parameter!r}", file=sys.stderr)
        return EXIT_ERRORS
    found = trends(rows)
    if args.json:
        print(json.dumps({"serial": args.serial, "runs": runs,
                          "parameters": [t.to_json() for t in found]}, indent=2, default=str))
    else:
        text = format_text(args.serial, runs, found)
        print(text)
    if args.html:
        from .journal import write_atomic
        from .report.history_page import render_history

        out = Path(args.html)
        write_atomic(out, render_history(args.serial, runs, found,
                                         format_text(args.serial, runs, found)).encode("utf-8"))
        print(f"history page: {out}", file=sys.stderr if args.json else sys.stdout)
    return EXIT_OK


def add_commands(sub) -> None:
    c = sub.add_parser("catalog", help="the catalog of runs and results (SQLite or PostgreSQL)")
    csub = c.add_subparsers(dest="catalog_command", required=True)
    a = csub.add_parser("add", help="index run folders (a run folder, or a folder of runs)",
                        description="Index existing run folders into the catalog; a folder "
                                    "already there is replaced, so adding again is harmless.")
    a.add_argument("dirs", nargs="+", metavar="DIR")
    a.add_argument("--catalog", metavar="URL", help=CATALOG_HELP)
    a.set_defaults(func=cmd_catalog_add)
    h = sub.add_parser(
        "history", help="every run of one DUT: results with U, drift trend, drift flags",
        description="Every run of the DUT with its results and U (k=2); per parameter a "
                    "weighted linear trend against the run date with its uncertainty, judged "
                    "by the significance rule (|slope| > 2 u), and a flag when a parameter moved "
                    "by more than U of the difference since the previous calibration.")
    h.add_argument("serial", help="the DUT serial number")
    h.add_argument("--parameter", metavar="NAME", help="only this parameter (e.g. bias_x)")
    h.add_argument("--html", metavar="FILE", help="also write a page with the drift plots")
    h.add_argument("--json", action="store_true", help="print JSON instead of text")
    h.add_argument("--catalog", metavar="URL", help=CATALOG_HELP)
    h.set_defaults(func=cmd_history)
