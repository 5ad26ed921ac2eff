"""Statements -> plan steps: names and scopes, dimensions, procedure calls, loop expansion.

The elaborator walks the AST with a static environment. Every value it can compute (quantities,
loop variables, defaults) becomes an SI float in a step; values only known at run time
(estimates) stay references. Errors go to the sink with the location of the statement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import ast as A
from .. import plan as P
from ..rigfile import RigFile
from ..source import DiagnosticSink, SourceText, Span
from .envelope import EnvelopeChecker
from .library import ProcedureDef
from .roles import PARAM_ROLE_TYPES
from .timing import Timing
from .values import ALL_TYPES, DIMENSION_TYPES, ROLE_TYPES, Evaluator, Q, ResultRef, RoleRef, \
    type_name

MAX_STEPS = 200_000
MAX_REVOLUTION = 120.0  # s: longer revolutions are not rounded (30-imu §2.3 default)
PREDICATES = {"settled", "in_position", "rate_stable", "soaked", "at_speed", "level_reached",
              "field_settled"}


class ScopedSink:
    """Forwards to the method's sink with the source file of the code being elaborated."""

    def __init__(self, sink: DiagnosticSink, source: SourceText) -> None:
        self.sink, self.source = sink, source

    def error(self, code: str, message: str, span: Span, *notes: str) -> None:
        self.sink.error(code, message, span, *notes, source=self.source)

    def warning(self, code: str, message: str, span: Span, *notes: str) -> None:
        self.sink.warning(code, message, span, *notes, source=self.source)


@dataclass
class Scope:
    env: dict
    source: SourceText
    sink: ScopedSink
    section: str
    call: int | None = None
    depth: int = 0


@dataclass
class ResultInfo:
    procedure: str
    outputs: dict[str, str]
    indexed: bool
    keys: list = field(default_factory=list)


class Elaborator:
    """Builds the step lists of a method bound to a rig."""

    def __init__(self, method: A.Method, src: SourceText, sink: DiagnosticSink, rig: RigFile,
                 bindings: dict[str, tuple], procedures: dict[str, ProcedureDef]) -> None:
        self.method, self.src, self.sink, self.rig = method, src, sink, rig
        self.bindings = bindings
        self.procedures = procedures
        self.envelope = EnvelopeChecker(rig, bindings)
        self.timing = Timing(rig, bindings)
        self.steps: dict[str, list] = {"setup": [], "sequence": [], "teardown": []}
        self.results: dict[str, ResultInfo] = {}
        self.calls = 0
        self.mounts: dict[str, tuple[str, np.ndarray]] = {}  # dut -> (role, C_b_p)
        self.count = 0
        self.too_many = False
        self.globals: dict = {}
        self._where: dict[tuple, P.Where] = {}

    # ------------------------------------------------------------ helpers
    def where(self, scope: Scope, span: Span) -> P.Where:
        # trusted internal data: model_construct skips pydantic validation, and a statement in
        # a loop shares one (frozen) Where (hot path)
        key = (scope.source.name, span.line, span.column)
        w = self._where.get(key)
        if w is None:
            w = self._where[key] = P.Where.model_construct(file=key[0], line=key[1],
                                                           column=key[2])
        return w

    def emit(self, scope: Scope, span: Span, step_cls, spans: dict | None = None,
             **kw) -> P._Step | None:
        if self.count >= MAX_STEPS:
            if not self.too_many:
                scope.sink.error("E254", f"the method expands to more than {MAX_STEPS} steps",
                                 span)
                self.too_many = True
            return None
        # the elaborator builds every field from checked values: no per-step validation
        step = step_cls.model_construct(where=self.where(scope, span), section=scope.section,
                                        call=scope.call, **kw)
        self.envelope.check(step, span, scope.sink, spans or {})
        step = self.timing.place(step)
        self.steps[scope.section].append(step)
        self.count += 1
        return step

    def ev(self, scope: Scope) -> Evaluator:
        return Evaluator(scope.sink)  # type: ignore[arg-type]

    def role_of(self, scope: Scope, name: str, span: Span) -> RoleRef | None:
        v = scope.env.get(name)
        if isinstance(v, RoleRef):
            return v
        if v is None:
            scope.sink.error("E220", f"unknown role '{name}': declare it in the method's rig "
                                     "block or pass it to the procedure", span)
        else:
            scope.sink.error("E220", f"'{name}' is a {type_name(v)}, not a rig role", span)
        return None

    # ------------------------------------------------------------ blocks
    def block(self, block: A.Block | None, scope: Scope) -> None:
        if block is None:
            return
        for stmt in block.stmts:
            if self.too_many:
                return
            self.stmt(stmt, scope)

    def stmt(self, s: A.Stmt, scope: Scope) -> None:
        handler = getattr(self, "_" + type(s).__name__.lower())
        handler(s, scope)

    def _assign(self, s: A.Assign, scope: Scope) -> None:
        if isinstance(s.value, A.Call):
            index = None
            if s.index is not None:
                iv = self.ev(scope).eval(s.index, scope.env)
                index = iv.si if isinstance(iv, Q) else iv if isinstance(iv, str) else None
                if iv is not None and index is None:
                    scope.sink.error("E201", f"a result index must be a quantity, number or "
                                             f"string, got {type_name(iv)}", s.index.span)
            outputs = self.call(s.value, scope, target=s.name, index=index)
            if outputs is None:
                scope.env[s.name] = None
                return
            proc_id, outs = outputs
            info = self.results.get(s.name)
            if info is None:
                info = self.results[s.name] = ResultInfo(proc_id, outs, s.index is not None)
            info.keys.append(index)
            scope.env[s.name] = ResultRef(s.name, outs, s.index is not None)
            return
        if s.index is not None:
            scope.sink.error("E201", "only procedure results can be assigned with an index",
                             s.span)
            return
        v = self.ev(scope).eval(s.value, scope.env)
        if isinstance(scope.env.get(s.name), RoleRef):
            scope.sink.error("E201", f"'{s.name}' is a rig role and cannot be reassigned", s.span)
            return
        scope.env[s.name] = v

    def _callstmt(self, s: A.CallStmt, scope: Scope) -> None:
        self.call(s.call, scope, target=None, index=None)

    def _for(self, s: A.For, scope: Scope) -> None:
        ev = self.ev(scope)
        values: list | None
        if isinstance(s.iterable, A.Range):
            values = self._range(s.iterable, scope)
        else:
            v = ev.eval(s.iterable, scope.env)
            if v is None:
                values = None
            elif isinstance(v, list):
                values = v
            else:
                scope.sink.error("E250", f"'for' needs a list or a range, got {type_name(v)}",
                                 s.iterable.span)
                values = None
        if values is None:
            values = [None]  # still check the body once, with the variable unknown
        saved = scope.env.get(s.var, _MISSING)
        for v in values:
            scope.env[s.var] = v
            self.block(s.body, scope)
            if self.too_many:
                break
        if saved is _MISSING:
            scope.env.pop(s.var, None)
        else:
            scope.env[s.var] = saved

    def _range(self, r: A.Range, scope: Scope) -> list | None:
        ev = self.ev(scope)
        a, b = ev.eval(r.start, scope.env), ev.eval(r.stop, scope.env)
        st = ev.eval(r.step, scope.env) if r.step is not None else None
        if not (isinstance(a, Q) and isinstance(b, Q)):
            if a is not None and b is not None:
                scope.sink.error("E250", "range bounds must be numbers or quantities", r.span)
            return None
        if a.dims != b.dims:
            scope.sink.error("E201", f"range from a {a.dim} to a {b.dim}", r.span)
            return None
        if st is None:
            if a.dims:
                scope.sink.error("E250", f"a range of {a.dim} values needs 'step'", r.span)
                return None
            st = Q(1.0, (), "dimensionless", "", True)
        if not isinstance(st, Q) or st.dims != a.dims:
            scope.sink.error("E201", "the step must have the dimension of the range bounds",
                             r.step.span if r.step else r.span)
            return None
        if st.si == 0 or (b.si - a.si) * st.si < 0:
            scope.sink.error("E250", f"step {st.show()} never reaches {b.show()} from {a.show()}",
                             r.span)
            return None
        n = int(math.floor((b.si - a.si) / st.si + 1e-9)) + 1
        if n > MAX_STEPS:
            scope.sink.error("E254", f"the range has {n} values", r.span)
            return None
        return [Q(a.si + i * st.si, a.dims, a.dim, a.unit or st.unit, a.is_int and st.is_int)
                for i in range(n)]

    def _if(self, s: A.If, scope: Scope) -> None:
        c = self.ev(scope).eval(s.cond, scope.env)
        if c is None:
            self.block(s.then, scope)
            return
        if not isinstance(c, bool):
            scope.sink.error("E251", f"'if' needs a condition known before the run (a comparison "
                                     f"of parameters), got {type_name(c)}", s.cond.span)
            return
        if c:
            self.block(s.then, scope)
        elif isinstance(s.otherwise, A.Block):
            self.block(s.otherwise, scope)
        elif isinstance(s.otherwise, A.If):
            self._if(s.otherwise, scope)

    def _wait(self, s: A.Wait, scope: Scope) -> None:
        d = self.ev(scope).expect(s.duration, scope.env, "time", "the wait")
        if d is not None:
            if d.si < 0:
                scope.sink.error("E255", f"negative wait {d.show()}", s.duration.span)
                return
            self.emit(scope, s.span, P.Wait, seconds=d.si)

    def _waituntil(self, s: A.WaitUntil, scope: Scope) -> None:
        t = self.ev(scope).expect(s.timeout, scope.env, "time", "the timeout")
        if not (isinstance(s.cond, A.Attr) and isinstance(s.cond.base, A.Var)):
            scope.sink.error("E256", "'wait until' needs a device predicate such as "
                                     "'table.settled'", s.cond.span)
            return
        role = self.role_of(scope, s.cond.base.name, s.cond.base.span)
        if s.cond.name not in PREDICATES:
            scope.sink.error("E256", f"unknown predicate '{s.cond.name}' (known: "
                                     f"{', '.join(sorted(PREDICATES))})", s.cond.span)
            return
        if role and t is not None:
            self.emit(scope, s.span, P.WaitUntil, role=role.role, condition=s.cond.name,
                      timeout=t.si)

    def _record(self, s: A.Record, scope: Scope) -> None:
        ev = self.ev(scope)
        role = self.role_of(scope, s.role, s.span)
        d = ev.expect(s.duration, scope.env, "time", "the record duration")
        every = ev.expect(s.every, scope.env, "time", "the sample interval") if s.every else None
        tags: dict = {}
        for arg in s.args:
            if arg.name is None:
                scope.sink.error("E211", "record tags are named: 'as position(angle: a)'",
                                 arg.span)
                continue
            v = ev.eval(arg.value, scope.env)
            if isinstance(v, Q):
                tags[arg.name] = v.si
            elif isinstance(v, (str, bool)):
                tags[arg.name] = v if isinstance(v, str) else float(v)
            elif v is not None:
                scope.sink.error("E201", f"tag '{arg.name}' must be a quantity or a string, got "
                                         f"{type_name(v)}", arg.span)
        if role is None or d is None:
            return
        if role.kind not in ("voltmeter", "daq", "channel", "imu", "accelerometer", "gyro"):
            scope.sink.error("E221", f"role '{role.role}' ({role.kind}) cannot record; record "
                                     "from a channel role", s.span)
            return
        seconds = d.si
        rev = self.revolution_period()
        if rev is not None and not s.series and rev <= MAX_REVOLUTION:
            # 30-imu §2.3: a rate-run window is a whole number of table revolutions, so the
            # horizontal Earth rate and once-per-rev table errors average out
            seconds = max(1, math.ceil(seconds / rev - 1e-9)) * rev
        self.emit(scope, s.span, P.Record, role=role.role, channel=s.channel, seconds=seconds,
                  interval=every.si if every is not None else None, series=s.series,
                  label=s.label, tags=tags, nominal=self.nominal_kinematics(seconds))

    def revolution_period(self) -> float | None:
        """Period of the table carrying the DUT when it turns in rate mode, else None."""
        if not self.mounts:
            return None
        role, _ = next(iter(self.mounts.values()))
        rates = self.timing.rates.get(role) or []
        w = max((abs(r) for r in rates), default=0.0)
        return 2 * math.pi / w if w > 1e-9 else None

    def _prompt(self, s: A.Prompt, scope: Scope) -> None:
        self.emit(scope, s.span, P.Prompt, text=s.text)

    def _confirm(self, s: A.Confirm, scope: Scope) -> None:
        self.emit(scope, s.span, P.Prompt, text=s.text, confirm=True)

    def _during(self, s: A.During, scope: Scope) -> None:
        self._devicecmd(s.cmd, scope)
        self.block(s.body, scope)
        role = scope.env.get(s.cmd.role)
        if isinstance(role, RoleRef):
            self.emit(scope, s.span, P.Excite, role=role.role, kind="off")

    def _parallel(self, s: A.Parallel, scope: Scope) -> None:
        scope.sink.warning("W257", "'parallel' runs its statements in order on this interpreter",
                           s.span)
        self.block(s.body, scope)

    # mount, orient and device commands live in statements.py (mixed in below)
    from .statements import (_axis_index, _devicecmd, _mount, _orient, _platform_dir,  # noqa
                             _spin, nominal_kinematics)

    # ------------------------------------------------------------ calls
    def call(self, c: A.Call, scope: Scope, target: str | None,
             index) -> tuple[str, dict] | None:
        pdef = self.procedures.get(c.callee)
        if pdef is None:
            import difflib

            close = difflib.get_close_matches(c.callee, list(self.procedures), n=1, cutoff=0.6)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            scope.sink.error("E210", f"unknown procedure '{c.callee}'{hint}", c.callee_span)
            return None
        proc = pdef.proc
        outputs = {o.name: o.unit for o in proc.outputs}
        ev = self.ev(scope)
        first = c.args[0] if c.args else None
        if first is not None and first.name is None:
            v0 = ev.eval(first.value, scope.env)
            if isinstance(v0, ResultRef):
                return self._derive(c, proc, v0, scope, target, index, outputs)
        bound = self.bind_args(c, proc, scope, pdef.source)
        if bound is None:
            return (proc.id, outputs)
        if scope.depth > 16:
            scope.sink.error("E258", f"procedure calls nest deeper than 16 at '{c.callee}'",
                             c.span)
            return None
        self.calls += 1
        cid = self.calls
        params = {k: (v.si if isinstance(v, Q) else [x.si for x in v] if isinstance(v, list)
                      and all(isinstance(x, Q) for x in v) else v)
                  for k, v in bound.items()
                  if isinstance(v, (Q, str, bool)) or (isinstance(v, list)
                                                       and all(isinstance(x, Q) for x in v))}
        self.emit(scope, c.span, P.BeginCall, id=cid, procedure=proc.id,
                  estimator=proc.estimator, target=target, index=index, params=params)
        inner = Scope(env={**self.globals_env(), **bound}, source=pdef.source,
                      sink=ScopedSink(self.sink, pdef.source), section=scope.section, call=cid,
                      depth=scope.depth + 1)
        self.block(proc.body, inner)
        self.emit(scope, c.span, P.EndCall, id=cid)
        return (proc.id, outputs)

    def _derive(self, c: A.Call, proc: A.Procedure, src_ref: ResultRef, scope: Scope,
                target: str | None, index, outputs: dict) -> tuple[str, dict]:
        ev = self.ev(scope)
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
            self.emit(scope, c.span, P.Derive, estimator=proc.estimator, source=src_ref.name,
                      target=target or "_", index=index, params=params)
        return (proc.id, outputs)

    def bind_args(self, c: A.Call, proc: A.Procedure, scope: Scope,
                  proc_src: SourceText) -> dict | None:
        ev = self.ev(scope)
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
                    import difflib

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
        psink = ScopedSink(self.sink, proc_src)
        rejected = not ok  # a misnamed or misplaced argument is likely the "missing" one
        for p in declared:
            if p.name in given:
                arg, v = given[p.name]
                if v is None:
                    ok = False
                    continue
                v = self.conform_param(p, v, arg.span, scope.sink)
            elif p.default is not None:
                v = Evaluator(psink).eval(p.default, {**self.globals_env(), **out})  # type: ignore[arg-type]
                v = self.conform_param(p, v, p.span, psink) if v is not None else None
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

    def conform_param(self, p: A.ParamDecl, v, span: Span, sink) -> object:
        t = p.type.name
        if t in ROLE_TYPES:
            if not isinstance(v, RoleRef):
                sink.error("E215", f"parameter '{p.name}' needs a {t} role, got {type_name(v)}",
                           span)
                return None
            if v.kind not in PARAM_ROLE_TYPES.get(t, set()):
                sink.error("E215", f"parameter '{p.name}' needs a {t}, but role '{v.role}' is a "
                                   f"{v.kind}", span)
                return None
            return v
        elem = p.type.arg.name if p.type.arg else None
        return Evaluator(sink).conform(v, t, span, f"parameter '{p.name}'", elem)

    def globals_env(self) -> dict:
        """Method parameters and roles: what a procedure's defaults may refer to."""
        return dict(self.globals)


class _Missing:
    pass


_MISSING = _Missing()


def check_type_ref(t: A.TypeRef, sink) -> None:
    if t.name not in ALL_TYPES:
        sink.error("E201", f"unknown type '{t.name}' (types: {', '.join(sorted(ALL_TYPES))})",
                   t.span)
    if t.name == "list" and t.arg is None:
        sink.error("E201", "a list type needs its element type: list[temperature]", t.span)
    if t.arg is not None:
        check_type_ref(t.arg, sink)


__all__ = ["Elaborator", "Scope", "ScopedSink", "ResultInfo", "check_type_ref",
           "DIMENSION_TYPES"]
