"""Turn a run folder into ``report.html``: one self-contained file (inline CSS and SVG).

The page follows the protocol form: title page (program, topic, approval blocks), the method and
its hashes, the DUT, equipment, personnel, nominal and actual conditions, results with u and U
(k=2) rounded to two significant digits of U, criteria with their decision rule, figures, the
step log with prompts and answers, and the faults. A simulated run is marked on every page.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

from .. import __version__
from ..console import REPORT_UNITS
from ..figures import Figure, figure_makers
from ..units import UnitError, unit_info
from .data import ReportData, finite, label_of

TEMPLATE = "report.html.j2"


def rounded(value: float | None, u: float | None, si_unit: str,
            unit: str | None = None) -> dict[str, str]:
    """Value, u and U (k=2) as strings in the report unit, rounded per the two-digit rule."""
    unit = unit if unit is not None else REPORT_UNITS.get(si_unit.replace(" ", ""), si_unit)
    try:
        info = unit_info(unit) if unit else None
    except UnitError:
        info, unit = None, si_unit
    f, off = (info.factor, info.offset) if info is not None else (1.0, 0.0)
    if not finite(value):
        return {"value": "not finite", "u": "-", "U": "-", "unit": unit}
    v = (value - off) / f
    if not finite(u) or u == 0:
        return {"value": f"{v:.7g}", "u": "-", "U": "-", "unit": unit}
    uu, UU = u / f, 2 * u / f
    digits = max(0, 1 - int(math.floor(math.log10(abs(UU)))))
    return {"value": f"{v:.{digits}f}", "u": f"{uu:.2g}", "U": f"{UU:.2g}", "unit": unit}


def _method_header(data: ReportData) -> dict[str, Any]:
    """Purpose and references from the method text the run recorded."""
    text = data.record.method.get("text") or (data.plan.method_text if data.plan else "")
    out: dict[str, Any] = {"purpose": None, "references": []}
    if not text:
        return out
    from ..parse import parse_method
    from ..source import DiagnosticSink, SourceText

    src = SourceText(data.record.method.get("file", "method.itm"), text)
    m = parse_method(src, DiagnosticSink(src))
    if m is not None:
        out.update(purpose=m.purpose, references=list(m.references))
    return out


def _estimates(data: ReportData) -> list[dict[str, Any]]:
    out = []
    for e in data.estimates:
        rows = []
        for p in e.doc.parameters:
            r = rounded(p.value, p.u, p.unit)
            flags = list(p.flags)
            if finite(p.value) and finite(p.u) and abs(p.value) < 2 * p.u \
                    and "not_significant" not in flags:
                flags.append("not_significant")
            rows.append({"name": p.name, **r, "si": f"{p.value:.9g} {p.unit}"
                         if finite(p.value) else "-", "dof": "" if p.dof is None
                         else f"{p.dof:.3g}", "flags": ", ".join(flags)})
        out.append({"key": e.key, "procedure": e.doc.procedure, "rows": rows,
                    "n_readings": len(e.rows), "residual_rms": e.doc.residual_rms,
                    "flags": list(e.doc.flags), "warnings": list(e.doc.warnings)})
    return out


def _criteria(data: ReportData) -> list[dict[str, Any]]:
    out = []
    for c in data.results.criteria:
        unit = c.unit or ""
        shown = rounded(c.value, c.u, "", unit) if unit else rounded(c.value, c.u, "")
        lim = []
        for x in c.limits:
            lim.append("-" if x is None else rounded(x, None, "", unit)["value"])
        rule = "guard band: pass inside the limits shrunk by U, fail outside them widened by " \
               "U, else indeterminate" if c.decision in ("guard_band", "guarded") else \
               "simple acceptance: pass when the value lies inside the limits; U is stated, " \
               "the conformance probability is not assessed"
        out.append({"text": c.text, "target": label_of(c.target, c.index), **shown,
                    "limits": " … ".join(lim), "decision": c.decision, "k": c.k,
                    "rule": rule, "outcome": c.outcome, "reason": c.reason})
    return out


def _steps(data: ReportData) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    out = []
    prompts = list(data.record.prompts)
    for s in data.record.steps:
        t0, t1 = s.get("t_start", 0.0), s.get("t_stop", 0.0)
        out.append({"n": s.get("n"), "op": s.get("op"), "section": s.get("section"),
                    "where": Path(str(s.get("where", ""))).name, "t_start": f"{t0:.1f}",
                    "duration": f"{t1 - t0:.1f}", "status": s.get("status"),
                    "error": s.get("error") or ""})
    return out, prompts


def _conditions(data: ReportData) -> dict[str, Any]:
    cond = data.record.conditions
    nominal = []
    for c in cond.get("nominal", []):
        nominal.append({"name": c.get("name"), "nominal": c.get("nominal_in_method_unit"),
                        "tolerance": c.get("tolerance_in_method_unit"),
                        "unit": c.get("method_unit"), "si": f"{c.get('nominal'):.6g} "
                        f"{c.get('unit')}"})
    actual = []
    for name, v in (cond.get("actual") or {}).items():
        if isinstance(v, dict) and "mean" not in v and all(isinstance(x, dict) for x in v.values()):
            for sub, w in v.items():
                actual.append(_actual(f"{name}.{sub}", w))
        elif isinstance(v, dict):
            actual.append(_actual(name, v))
    return {"nominal": nominal, "actual": actual}


def _actual(name: str, v: dict[str, Any]) -> dict[str, str]:
    def f(x: Any) -> str:
        return f"{x:.6g}" if finite(x) else "-"

    return {"name": name, "min": f(v.get("min")), "max": f(v.get("max")),
            "mean": f(v.get("mean")), "unit": str(v.get("unit", ""))}


def draw_figures(data: ReportData) -> tuple[list[Figure], list[str]]:
    """Every registered maker's figures, and one line per maker that failed."""
    from . import plots  # noqa: F401  (registers the built-in makers)

    figs, problems = [], []
    for maker in figure_makers():
        try:
            figs.extend(maker.func(data))
        except Exception as e:  # noqa: BLE001 - a broken figure never stops a report
            problems.append(f"figure '{maker.name}' ({maker.module}) could not be drawn: "
                            f"{type(e).__name__}: {e}")
    return figs, problems


def context(data: ReportData, *, figures: bool = True) -> dict[str, Any]:
    rec, res = data.record, data.results
    figs, problems = draw_figures(data) if figures else ([], [])
    steps, prompts = _steps(data)
    status_note = {"completed": "", "aborted": "The run was aborted: results are partial.",
                   "failed": "The run failed: results are partial.",
                   "interrupted": "The run was interrupted (no end of run in its journal): "
                                  "this report is rebuilt from the journal."}.get(rec.status, "")
    return {
        "rec": rec, "res": res, "header": _method_header(data), "estimates": _estimates(data),
        "estimate_errors": res.estimate_errors, "criteria": _criteria(data), "steps": steps,
        "prompts": prompts, "conditions": _conditions(data), "figures": figs,
        "figure_problems": problems, "figures_skipped": not figures,
        "status_note": status_note, "generated": time.strftime("%Y-%m-%d %H:%M:%S UTC",
                                                                time.gmtime()),
        "tool": f"inertest {__version__}", "final": data.run.final,
        "operators": rec.personnel, "equipment": rec.equipment,
        "roles": rec.rig.get("roles", []),
    }


def render(data: ReportData, *, figures: bool = True) -> str:
    import jinja2

    env = jinja2.Environment(loader=jinja2.PackageLoader("inertest_dsl.report", "."),
                             autoescape=jinja2.select_autoescape(["html", "j2"]),
                             trim_blocks=True, lstrip_blocks=True, undefined=jinja2.StrictUndefined)
    from markupsafe import Markup

    env.filters["safe_svg"] = Markup
    return env.get_template(TEMPLATE).render(**context(data, figures=figures))
