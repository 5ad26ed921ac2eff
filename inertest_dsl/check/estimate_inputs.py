"""Estimate inputs of a procedure call (chaining, E310-E314).

A procedure parameter of type ``estimate`` takes an earlier estimate: a result name of the same
method (``rates: gyr``; resolved by the executor when the call's estimator runs), or a previous
run's results file (``rates: "runs/r1/results.json#gyr"``; read now, relative to the method file,
and embedded in the plan so that the run does not depend on the file any more). ``""`` means no
input (only for an optional one). The estimator declares what it needs from each input
(:class:`~inertest_dsl.estimates.EstimateInput`); a referenced estimate that lacks one of those
outputs is an error located at the argument.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .. import ast as A
from ..source import Span
from .values import ResultRef, type_name

MAX_RESULTS_BYTES = 64 * 2**20


def estimate_params(proc: A.Procedure) -> list[A.ParamDecl]:
    return [p for p in proc.params if p.type.name == "estimate"]


def _arg_span(c: A.Call, proc: A.Procedure, name: str) -> Span:
    names = [p.name for p in proc.params]
    for i, a in enumerate(c.args):
        if a.name == name or (a.name is None and i < len(names) and names[i] == name):
            return a.value.span
    return c.span


def bind_inputs(elab, c: A.Call, proc: A.Procedure, bound: dict, scope) -> dict | None:
    """{parameter: input reference} of the call's ``estimate`` parameters; None after an error."""
    eps = estimate_params(proc)
    if not eps:
        return {}
    spec = None
    if proc.estimator:
        try:
            from ..estimates import estimator

            spec = estimator(proc.estimator)
        except Exception:  # noqa: BLE001 - E217 is reported at the call
            return None
    out: dict[str, dict[str, Any]] = {}
    ok = True
    for p in eps:
        span = _arg_span(c, proc, p.name)
        decl = spec.inputs.get(p.name) if spec is not None else None
        if decl is None:
            scope.sink.error("E310", f"'{proc.id}' declares '{p.name}: estimate', but its "
                                     f"estimator '{proc.estimator}' takes no estimate input "
                                     f"'{p.name}'", span)
            ok = False
            continue
        v = bound.get(p.name)
        if isinstance(v, str) and v.strip() == "":
            if decl.required:
                scope.sink.error("E311", f"'{proc.id}' needs an earlier estimate for "
                                         f"'{p.name}' ({decl.description}): a result of this "
                                         "method or a results file 'path/results.json#name'",
                                 span)
                ok = False
            continue
        if isinstance(v, ResultRef) and v.name.startswith("_"):  # a library-check placeholder
            out[p.name] = {"result": v.name}
            continue
        if isinstance(v, ResultRef):
            if v.indexed:
                scope.sink.error("E312", f"'{v.name}' holds one result per index; '{p.name}' "
                                         "takes a single estimate", span)
                ok = False
                continue
            missing = [n for n in decl.needs if n not in v.outputs]
            if missing:
                res = elab.results.get(v.name)
                what = f" ({res.procedure})" if res is not None else ""
                scope.sink.error("E313", f"'{p.name}': result '{v.name}'{what} has no output "
                                         f"{', '.join(repr(m) for m in missing)}, which "
                                         f"'{proc.id}' needs ({decl.description})", span)
                ok = False
                continue
            bad = _unit_mismatch(decl, v.outputs)
            if bad:
                res = elab.results.get(v.name)
                what = f" ({res.procedure})" if res is not None else ""
                scope.sink.error("E313", f"'{p.name}': result '{v.name}'{what}: {bad}", span)
                ok = False
                continue
            out[p.name] = {"result": v.name}
        elif isinstance(v, str):
            ref = _from_file(v, scope.source.name, p.name, decl, proc.id, span, scope.sink)
            if ref is None:
                ok = False
                continue
            out[p.name] = ref
        else:
            scope.sink.error("E310", f"parameter '{p.name}' needs an estimate (a result name or "
                                     f"a results file 'path/results.json#name'), got "
                                     f"{type_name(v)}", span)
            ok = False
    return out if ok else None


def _unit_mismatch(decl, units: dict) -> str | None:
    """'x' is in A, not B" for the first needed output of another dimension."""
    from ..units import UnitError, unit_info

    for name, want in decl.units.items():
        have = units.get(name)
        if not have:
            continue
        try:
            same = unit_info(have).dims == unit_info(want).dims
        except UnitError:
            continue
        if not same:
            return f"'{name}' is in {have}, not {want}"
    return None


def _from_file(text: str, method_file: str, pname: str, decl, proc_id: str, span: Span,
               sink) -> dict | None:
    """Read ``path[#target]`` (a results.json or a run folder) and pick the estimate."""
    from ..documents import EstimateDoc
    from ..source import read_bounded

    path_s, _, target = text.partition("#")
    path = Path(path_s.strip()).expanduser()
    if not path.is_absolute():
        path = Path(method_file).resolve().parent / path
    if path.is_dir():
        path = path / "results.json"
    where = f"'{pname}': results file {path_s.strip()!r}"
    try:
        data = json.loads(read_bounded(path, MAX_RESULTS_BYTES).decode("utf-8"))
        ests = [EstimateDoc.model_validate(e) for e in data["estimates"]]
    except FileNotFoundError:
        sink.error("E314", f"{where} does not exist", span)
        return None
    except (OSError, ValueError, KeyError, TypeError) as e:
        sink.error("E314", f"{where} is not a results.json ({type(e).__name__}: "
                           f"{str(e).splitlines()[0] if str(e) else ''})", span)
        return None
    target = target.strip()
    plain = [e for e in ests if e.index is None]
    if not target:
        if len(plain) != 1:
            names = ", ".join(sorted({e.target for e in ests})) or "none"
            sink.error("E314", f"{where} holds {len(plain)} results ({names}); name one: "
                               f"'{path_s.strip()}#NAME'", span)
            return None
        doc = plain[0]
    else:
        hits = [e for e in plain if e.target == target]
        if not hits:
            names = ", ".join(sorted({e.target for e in ests})) or "none"
            sink.error("E314", f"{where} has no result '{target}' (has: {names})", span)
            return None
        doc = hits[-1]
    have = {p.name for p in doc.parameters if p.value is not None and p.u is not None}
    missing = [n for n in decl.needs if n not in have]
    if missing:
        sink.error("E313", f"{where}: result '{doc.target}' ({doc.procedure}) has no output "
                           f"{', '.join(repr(m) for m in missing)}, which '{proc_id}' needs "
                           f"({decl.description})", span)
        return None
    bad = _unit_mismatch(decl, {p.name: p.unit for p in doc.parameters})
    if bad:
        sink.error("E313", f"{where}: result '{doc.target}' ({doc.procedure}): {bad}", span)
        return None
    status = data.get("status")
    if status not in (None, "completed"):
        sink.warning("W315", f"{where}: the run that produced '{doc.target}' is {status}", span)
    return {"file": str(path), "target": doc.target, "run_id": str(data.get("run_id", "")),
            "estimate": doc.model_dump(mode="json")}

