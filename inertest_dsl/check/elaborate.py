"""Statements -> plan steps: names and scopes, dimensions, control flow, loop expansion.

The elaborator walks the AST with a static environment. Every value it can compute (quantities,
loop variables, defaults) becomes an SI float in a step; values only known at run time
(estimates) stay references. Errors go to the sink with the location of the statement.

The statements are spread along the data flow: control flow and the plain statements here,
device commands in :mod:`.commands` (the command table), mount/orient and the DUT's pose in
:mod:`.pose`, procedure calls in :mod:`.calls`. Every emitted step is checked against the
device envelope and placed on the time line by the rules the command table gives its class.
"""

from __future__ import annotations

import math

import numpy as np

from .. import ast as A
from .. import catalogue
from .. import plan as P
from ..estimates import estimator_ids
from ..rigfile import RigFile
from ..source import DiagnosticSink, SourceText, Span
from . import calls, commands, parallel, pose, servo
from .envelope import EnvelopeChecker
from .library import ProcedureDef
from .roles import Binding
from .scope import ResultInfo, Scope, ScopedSink
from .timing import Timing
from .values import ALL_TYPES, DIMENSION_TYPES, Evaluator, Q, ResultRef, RoleRef, type_name

MAX_STEPS = 200_000
MAX_REVOLUTION = 120.0  # s: longer revolutions are not rounded (30-imu §2.3 default)
PREDICATES = {"settled", "in_position", "rate_stable", "soaked", "at_speed", "level_reached",
              "field_settled"}


class Elaborator:
    """Builds the step lists of a method bound to a rig."""

    def __init__(self, method: A.Method, src: SourceText, sink: DiagnosticSink, rig: RigFile,
                 bindings: dict[str, Binding], procedures: dict[str, ProcedureDef]) -> None:
        self.method, self.src, self.sink, self.rig = method, src, sink, rig
        self.bindings = bindings
        self.procedures = procedures
        self.envelope = EnvelopeChecker(rig, bindings, self)
        self.timing = Timing(rig, bindings)
        self.steps: dict[str, list] = {"setup": [], "sequence": [], "teardown": []}
        self.results: dict[str, ResultInfo] = {}
        self.method_results: set[str] = set()  # names the method's own sections assign
        self.inner_results: dict[tuple, ResultInfo] = {}  # (call, name) the method also uses
        self.n_calls = 0
        # call id -> {parameter: span of its argument}: an estimator's advice on an argument
        # is located there (observability.py)
        self.call_args: dict[int, dict[str, Span]] = {}
        self.n_parallel = 0  # parallel blocks with concurrent branches so far (their ids)
        self.parallel_depth = 0  # > 0 while a branch of a parallel block is elaborated
        self.mounts: dict[str, tuple[str, np.ndarray]] = {}  # dut -> (role, C_b_p)
        self.servo: dict[tuple[str, int], tuple] = {}  # (role, axis) in servo mode -> geometry
        self.kinematics_cache: dict = {}
        self.count = 0
        self.too_many = False
        self.globals: dict = {}
        self.failed: set[str] = set()  # result names whose call failed (no cascades)
        self._where: dict[tuple, P.Where] = {}
        self._estimators: list[str] | None = None

    def estimator_ids(self) -> list[str]:
        """Registered estimator ids (looked up once per check)."""
        if self._estimators is None:
            self._estimators = estimator_ids()
        return self._estimators

    # ------------------------------------------------------------ helpers
    def where(self, scope: Scope, span: Span) -> P.Where:
        # trusted internal data: no pydantic validation (P.trusted is model_construct), and a
        # statement in a loop shares one (frozen) Where (hot path)
        key = (scope.source.name, span.line, span.column)
        w = self._where.get(key)
        if w is None:
            w = self._where[key] = P.trusted(P.Where, file=key[0], line=key[1], column=key[2])
        return w

    def emit(self, scope: Scope, span: Span, step_cls, spans: dict | None = None,
             **kw) -> P._Step | None:
        """Build a step, check it against the envelope and place it on the time line."""
        if self.count >= MAX_STEPS:
            if not self.too_many:
                scope.sink.error("E254", f"the method expands to more than {MAX_STEPS} steps",
                                 span)
                self.too_many = True
            return None
        # the elaborator builds every field from checked values: no per-step validation
        step = P.trusted(step_cls, where=self.where(scope, span), section=scope.section,
                         call=scope.call, **kw)
        rules = commands.STEP_RULES.get(step_cls, commands.NO_RULES)
        if rules.envelope is not None:
            self.envelope.check(step, rules.envelope, span, scope.sink, spans)
        step = self.timing.place(step, rules.timing)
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

    def axis_index(self, role: str, name: str, s, scope: Scope) -> int | None:
        return pose.axis_index(self, role, name, s, scope)

    def call(self, c: A.Call, scope: Scope, target: str | None, index):
        """Elaborate a procedure call (see :func:`.calls.call`)."""
        return calls.call(self, c, scope, target, index)

    # ------------------------------------------------------------ blocks
    def block(self, block: A.Block | None, scope: Scope) -> None:
        if block is None:
            return
        for stmt in block.stmts:
            if self.too_many:
                return
            self.stmt(stmt, scope)

    def stmt(self, s: A.Stmt, scope: Scope) -> None:
        _HANDLERS[type(s)](self, s, scope)

    def _assign(self, s: A.Assign, scope: Scope) -> None:
        if isinstance(s.value, A.Call):
            index = None
            if s.index is not None:
                iv = self.ev(scope).eval(s.index, scope.env)
                index = iv.si if isinstance(iv, Q) else iv if isinstance(iv, str) else None
                if iv is not None and index is None:
                    scope.sink.error("E201", f"a result index must be a quantity, number or "
                                             f"string, got {type_name(iv)}", s.index.span)
            outputs = calls.call(self, s.value, scope, target=s.name, index=index)
            if outputs is None:
                scope.env[s.name] = None
                self.failed.add(s.name)
                return
            proc_id, outs = outputs
            info = self._result_info(s.name, scope, proc_id, outs, s.index is not None)
            if index is not None and scope.call is None:
                # a method's results are what criteria and the record see: one per index.
                # (Inside a procedure, repeats feed its estimator: a hysteresis point.)
                first = next((sp for k, sp in zip(info.keys, info.spans) if _same_key(k, index)),
                             None)
                if first is not None:
                    shown = iv.show() if isinstance(iv, Q) else repr(index)
                    when = "on more than one pass of this loop" if first == s.span else \
                        f"more than once (first at line {first.line})"
                    scope.sink.error("E219", f"'{s.name}[{shown}]' is assigned {when}: each "
                                             "index holds one result", s.index.span)
            info.keys.append(index)
            info.spans.append(s.span)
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

    def _result_info(self, name: str, scope: Scope, proc_id: str, outs: dict,
                     indexed: bool) -> ResultInfo:
        """The result ``name`` of ``scope``: the method's own results own their names (what
        criteria and the record see); a procedure body's result of a name the method also uses
        is kept apart (inertest_dsl.scopes), so neither shape is mistaken for the other."""
        info = self.results.get(name)
        if scope.call is None:
            if name not in self.method_results:
                self.method_results.add(name)
                info = self.results[name] = ResultInfo(proc_id, outs, indexed)
            return info
        if name in self.method_results:
            key = (scope.call, name)
            if key not in self.inner_results:
                self.inner_results[key] = ResultInfo(proc_id, outs, indexed)
            return self.inner_results[key]
        if info is None:
            info = self.results[name] = ResultInfo(proc_id, outs, indexed)
        return info

    def _callstmt(self, s: A.CallStmt, scope: Scope) -> None:
        calls.call(self, s.call, scope, target=None, index=None)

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

    def record_tags(self, args, scope: Scope, example: str) -> dict:
        """The ``as name(tag: value, ...)`` tags of a record: SI floats or strings."""
        ev = self.ev(scope)
        tags: dict = {}
        for arg in args:
            if arg.name is None:
                scope.sink.error("E211", f"record tags are named: '{example}'", arg.span)
                continue
            v = ev.eval(arg.value, scope.env)
            if isinstance(v, Q):
                tags[arg.name] = v.si
            elif isinstance(v, (str, bool)):
                tags[arg.name] = v if isinstance(v, str) else float(v)
            elif v is not None:
                scope.sink.error("E201", f"tag '{arg.name}' must be a quantity or a string, got "
                                         f"{type_name(v)}", arg.span)
        return tags

    def _record(self, s: A.Record, scope: Scope) -> None:
        ev = self.ev(scope)
        role = self.role_of(scope, s.role, s.span)
        d = ev.expect(s.duration, scope.env, "time", "the record duration")
        every = ev.expect(s.every, scope.env, "time", "the sample interval") if s.every else None
        tags = self.record_tags(s.args, scope, "as position(angle: a)")
        if role is None or d is None:
            return
        kind = catalogue.kind(role.kind)
        if kind is None:  # an unknown role kind: E233 said so
            return
        if not kind.records:
            scope.sink.error("E221", f"role '{role.role}' ({role.kind}) cannot record; record "
                                     "from a channel role", s.span)
            return
        seconds = d.si
        interval = every.si if every is not None else None
        rev = self.revolution_period()
        # (a window of more revolutions than a float counts is left as it is: E259 reports it)
        if rev is not None and not s.series and rev <= MAX_REVOLUTION \
                and math.isfinite(seconds / rev):
            # 30-imu §2.3: a rate-run window is a whole number of table revolutions, so the
            # horizontal Earth rate and once-per-rev table errors average out
            seconds = max(1, math.ceil(seconds / rev - 1e-9)) * rev
            if every is not None and every.si > 0 and math.isfinite(seconds / every.si):
                # point samples average the once-per-rev terms out only when they span the
                # whole revolutions exactly: a whole number of samples in the window, the
                # interval never shorter than asked
                interval = seconds / max(1, math.floor(seconds / every.si + 1e-9))
        self.emit(scope, s.span, P.Record, role=role.role, channel=s.channel, seconds=seconds,
                  interval=interval, series=s.series,
                  label=s.label, tags=tags, nominal=pose.nominal_kinematics(self, seconds))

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
        parallel.during(self, s, scope)

    def _parallel(self, s: A.Parallel, scope: Scope) -> None:
        parallel.parallel(self, s, scope)


def _same_key(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return abs(a - b) <= 1e-9 * max(1.0, abs(a), abs(b))
    return a == b


class _Missing:
    pass


_MISSING = _Missing()

#: statement class -> handler(elaborator, statement, scope)
_HANDLERS = {
    A.Assign: Elaborator._assign, A.CallStmt: Elaborator._callstmt, A.For: Elaborator._for,
    A.If: Elaborator._if, A.Wait: Elaborator._wait, A.WaitUntil: Elaborator._waituntil,
    A.Record: Elaborator._record, A.Prompt: Elaborator._prompt,
    A.Confirm: Elaborator._confirm, A.During: Elaborator._during,
    A.Parallel: Elaborator._parallel, A.DeviceCmd: commands.device_command,
    A.Mount: pose.mount, A.Orient: pose.orient, A.RecordCrossings: servo.record_crossings,
}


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
