"""Procedure calls: arguments bound to parameters, the body elaborated in its own scope.

A call of a procedure brackets the steps of its body with ``BeginCall``/``EndCall`` (the
executor feeds the records in between to the procedure's estimator); a call whose first
argument is a result (``thermal.accel_linear(cal, ...)``) derives new results (``Derive``).
"""

from __future__ import annotations

import difflib

from .. import ast as A
from .. import catalogue
from .. import plan as P
from ..source import SourceText, Span
from .estimate_inputs import bind_inputs, estimate_params
from .scope import Frame, Scope, ScopedSink
from .values import ROLE_TYPES, Evaluator, Q, ResultRef, RoleRef, type_name


def call(elab, c: A.Call, scope: Scope, target: str | None,
         index) -> tuple[str, dict] | None:
    """Elaborate a procedure call; returns (procedure id, outputs) or None after an error."""
    pdef = elab.procedures.get(c.callee)
    if pdef is None:
        scope.sink.error("E210", f"unknown procedure '{c.callee}'{_nearest(c.callee, elab)}",
                         c.callee_span)
        return None
    proc = pdef.proc
    _check_estimator(elab, pdef, c, scope)
    outputs = {o.name: o.unit for o in proc.outputs}
    ev = elab.ev(scope)
    first = c.args[0] if c.args else None
    if first is not None and first.name is None:
        v0 = ev.eval(first.value, scope.env)
        if isinstance(v0, ResultRef):
            return _derive(elab, c, proc, v0, scope, target, index, outputs)
    bound = bind_args(elab, c, proc, scope, pdef.source)
    if bound is None:
        return (proc.id, outputs)
    inputs = bind_inputs(elab, c, proc, bound, scope)
    if inputs is None:
        return (proc.id, outputs)
    chained = {p.name for p in estimate_params(proc)}
    if scope.depth > 16:
        scope.sink.error("E258", f"procedure calls nest deeper than 16 at '{c.callee}'",
                         c.span)
        return None
    elab.n_calls += 1
    cid = elab.n_calls
    elab.call_args[cid] = arg_spans(c, proc)
    params = {k: (v.si if isinstance(v, Q) else [x.si for x in v] if isinstance(v, list)
                  and all(isinstance(x, Q) for x in v) else v)
              for k, v in bound.items()
              if k not in chained and isinstance(v, (Q, str, bool)) or (isinstance(v, list)
                                                   and all(isinstance(x, Q) for x in v))}
    elab.emit(scope, c.span, P.BeginCall, id=cid, procedure=proc.id,
              estimator=proc.estimator, target=target, index=index, params=params,
              inputs=inputs)
    chain = (*scope.chain, Frame(scope.source, c.span, proc.id))
    inner = Scope(env={**elab.globals, **bound}, source=pdef.source,
                  sink=ScopedSink(elab.sink, pdef.source, chain), section=scope.section,
                  call=cid, depth=scope.depth + 1, chain=chain)
    elab.block(proc.body, inner)
    elab.emit(scope, c.span, P.EndCall, id=cid)
    return (proc.id, outputs)


def arg_spans(c: A.Call, proc: A.Procedure) -> dict[str, Span]:
    """{parameter: the span of its argument's value} of the arguments the call writes."""
    names = [p.name for p in proc.params]
    out: dict[str, Span] = {}
    for i, a in enumerate(c.args):
        name = a.name if a.name is not None else (names[i] if i < len(names) else None)
        if name is not None:
            out.setdefault(name, a.value.span)
    return out


def _nearest(name: str, elab) -> str:
    """``; did you mean 'a'? (nearest known: a, b, c)`` from the known procedure ids."""
    close = difflib.get_close_matches(name, list(elab.procedures), n=3, cutoff=0.4)
    if not close:
        return ""
    best = difflib.SequenceMatcher(None, name, close[0]).ratio() >= 0.6
    hint = f"; did you mean '{close[0]}'?" if best else ""
    return hint + (f" (nearest known: {', '.join(close)})" if len(close) > 1 or not best else "")


def _check_estimator(elab, pdef, c: A.Call, scope: Scope) -> None:
    """The procedure's estimator is registered (E217); outputs need an estimator (E218)."""
    proc = pdef.proc
    at = (pdef.source.name, proc.id_span.line)
    declared = () if at == (scope.source.name, c.callee_span.line) else \
        (f"declared at {at[0]}:{at[1]}:{proc.id_span.column}",)
    if proc.estimator:
        known = elab.estimator_ids()
        if proc.estimator not in known:
            close = difflib.get_close_matches(proc.estimator, known, n=1, cutoff=0.6)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            scope.sink.error("E217", f"procedure '{proc.id}' names estimator "
                                     f"'{proc.estimator}', which no installed procedure plugin "
                                     f"registers{hint}", c.callee_span, *declared)
    elif proc.outputs:
        names = ", ".join(o.name for o in proc.outputs)
        scope.sink.error("E218", f"procedure '{proc.id}' declares outputs ({names}) but no "
                                 "estimator to compute them", c.callee_span, *declared)


def _derive(elab, c: A.Call, proc: A.Procedure, src_ref: ResultRef, scope: Scope,
            target: str | None, index, outputs: dict) -> tuple[str, dict]:
    ev = elab.ev(scope)
    declared = {p.name: p for p in proc.params}
    params: dict = {}
    for arg in c.args[1:]:
        if arg.name is None:
            scope.sink.error("E213", f"'{proc.id}' over results takes named options after "
                                     "the results", arg.span)
            continue
        p = declared.get(arg.name)
        if p is None:
            scope.sink.error("E211", f"'{proc.id}' has no parameter '{arg.name}' (has: "
                                     f"{', '.join(declared) or 'none'})", arg.span)
            continue
        v = ev.expect(arg.value, scope.env, p.type.name, f"'{arg.name}'")
        if isinstance(v, Q):
            params[arg.name] = v.si
        elif isinstance(v, (str, bool)):
            params[arg.name] = v
    if not proc.estimator:
        scope.sink.error("E216", f"procedure '{proc.id}' declares no estimator", c.span)
    else:
        elab.emit(scope, c.span, P.Derive, estimator=proc.estimator, source=src_ref.name,
                  target=target or "_", index=index, params=params)
    return (proc.id, outputs)


def bind_args(elab, c: A.Call, proc: A.Procedure, scope: Scope,
              proc_src: SourceText) -> dict | None:
    ev = elab.ev(scope)
    declared = list(proc.params)
    by_name = {p.name: p for p in declared}
    given: dict[str, tuple[A.Arg, object]] = {}
    ok = True
    positional = True
    for i, arg in enumerate(c.args):
        if arg.name is None:
            if not positional:
                scope.sink.error("E213", "a positional argument after named ones", arg.span)
                ok = False
                continue
            if i >= len(declared):
                scope.sink.error("E213", f"'{proc.id}' takes {len(declared)} parameters, got "
                                         f"more", arg.span)
                ok = False
                continue
            name = declared[i].name
        else:
            positional = False
            name = arg.name
            if name not in by_name:
                close = difflib.get_close_matches(name, list(by_name), n=1, cutoff=0.6)
                hint = f"; did you mean '{close[0]}'?" if close else ""
                scope.sink.error("E211", f"'{proc.id}' has no parameter '{name}'{hint}",
                                 arg.span)
                ok = False
                continue
        if name in given:
            scope.sink.error("E214", f"parameter '{name}' given twice", arg.span)
            ok = False
            continue
        given[name] = (arg, ev.eval(arg.value, scope.env))
    out: dict = {}
    psink = ScopedSink(elab.sink, proc_src, (*scope.chain, Frame(scope.source, c.span, proc.id)))
    rejected = not ok  # a misnamed or misplaced argument is likely the "missing" one
    for p in declared:
        if p.name in given:
            arg, v = given[p.name]
            if v is None:
                ok = False
                continue
            v = conform_param(p, v, arg.span, scope.sink)
        elif p.default is not None:
            v = Evaluator(psink).eval(p.default, {**elab.globals, **out})  # type: ignore[arg-type]
            v = conform_param(p, v, p.span, psink) if v is not None else None
        else:
            if not rejected:
                scope.sink.error("E212", f"'{proc.id}' needs parameter '{p.name}' "
                                         f"({p.type.text()})", c.span)
            ok = False
            continue
        if v is None:
            ok = False
        out[p.name] = v
    return out if ok else None


def conform_param(p: A.ParamDecl, v, span: Span, sink) -> object:
    t = p.type.name
    if t in ROLE_TYPES:
        if not isinstance(v, RoleRef):
            sink.error("E215", f"parameter '{p.name}' needs a {t} role, got {type_name(v)}",
                       span)
            return None
        if v.kind not in catalogue.roles_for_param(t):
            sink.error("E215", f"parameter '{p.name}' needs a {t}, but role '{v.role}' is a "
                               f"{v.kind}", span)
            return None
        return v
    elem = p.type.arg.name if p.type.arg else None
    return Evaluator(sink).conform(v, t, span, f"parameter '{p.name}'", elem)
