"""``inertest report RUN_DIR``: (re)make the HTML protocol of a run folder, optionally a PDF."""

from __future__ import annotations

from pathlib import Path

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2


def cmd_report(args) -> int:
    from .report import write_pdf, write_report

    out = write_report(args.run_dir, args.output, figures=not args.no_figures)
    print(f"report: {out}")
    if args.pdf:
        pdf = Path(args.pdf) if isinstance(args.pdf, str) else out.with_suffix(".pdf")
        print(f"pdf: {write_pdf(out, pdf)}")
    return EXIT_OK


def add_commands(sub) -> None:
    r = sub.add_parser(
        "report", help="write the HTML test protocol of a run folder (finished, aborted, "
                       "killed or resumed)",
        description="Make report.html from a run folder alone: method, DUT, equipment, "
                    "conditions, results with U (k=2), criteria, figures, step log, prompts and "
                    "faults. Self-contained (no network); prints to PDF from a browser.")
    r.add_argument("run_dir", help="the run folder (runs/RUN_ID)")
    r.add_argument("-o", "--output", metavar="FILE",
                   help="where to write the HTML (default: RUN_DIR/report.html)")
    r.add_argument("--pdf", nargs="?", const=True, default=None, metavar="FILE",
                   help="also print it to PDF with headless Chromium (default: the HTML "
                        "file's name with .pdf)")
    r.add_argument("--no-figures", action="store_true", help="tables only (faster)")
    r.set_defaults(func=cmd_report)
