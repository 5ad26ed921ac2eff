"""Check passes: method text + rig file -> diagnostics and, when clean, an immutable Plan."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

from .. import ast as A
from .. import plan as P
from ..errors import ConfigError
from ..parse import parse_method
from ..rigfile import Device, RigFile, load_rig
from ..source import DiagnosticSink, SourceText, Span
from .criteria import compile_criteria
from .elaborate import Elaborator, Scope, ScopedSink, check_type_ref
from .library import ProcedureDef, load_uses, stdlib
from .observability import check_observability
from .roles import PARAM_ROLE_TYPES, ROLE_KINDS, bind_roles
from .values import ROLE_TYPES, Evaluator, Q, RoleRef

NORMAL_CONDITIONS = [  # CND-10
    P.ConditionSpec(name="temperature", nominal=298.15, tolerance=10.0, unit="degC"),
    P.ConditionSpec(name="pressure", nominal=750 * 133.322387415, tolerance=30 * 133.322387415,
                    unit="mmHg"),
    P.ConditionSpec(name="humidity", nominal=0.65, tolerance=0.15, unit="%RH"),
]
_ROLE_TO_DEVICE = {"channel": "daq"}


@dataclass
class CheckResult:
    """What ``inertest check`` and ``plan`` report."""

    sink: DiagnosticSink
    method: A.Method | None = None
    plan: P.Plan | None = None
    observability: dict = field(default_factory=dict)
    is_library: bool = False

    @property
    def ok(self) -> bool:
        return self.sink.ok()


def check_file(method_path: str | Path, rig_path: str | Path | None = None,
               rig: RigFile | None = None) -> CheckResult:
    """Read, parse and check ``method_path`` against a rig; never raises for user mistakes."""
    try:
        src = SourceText.from_path(method_path)
    except (OSError, UnicodeDecodeError) as e:
        sink = DiagnosticSink(SourceText(str(method_path), ""))
        sink.error("E001", f"cannot read {method_path}: {getattr(e, 'strerror', None) or e}",
                   Span.none())
        return CheckResult(sink)
    if rig is None and rig_path is not None:
        rig = load_rig(rig_path)  # ConfigError propagates: a one-line reason for the CLI
    return check_source(src, rig)


def check_source(src: SourceText, rig: RigFile | None) -> CheckResult:
    sink = DiagnosticSink(src)
    method = parse_method(src, sink)
    if method is None:
        return CheckResult(sink)
    std, problems = stdlib()
    for d in problems:
        sink.items.append(d)
    procedures: dict[str, ProcedureDef] = dict(std)
    procedures.update(load_uses(method, src, sink))
    for p in method.procedures:
        procedures[p.id] = ProcedureDef(p, src)
    is_library = method.sequence is None and method.setup is None and bool(method.procedures)
    _structure(method, sink, is_library)
    for p in method.parameters:
        check_type_ref(p.type, sink)
    for proc in method.procedures:
        for prm in proc.params:
            check_type_ref(prm.type, sink)
    if is_library:
        return _check_library(method, src, sink, rig, procedures)
    roles = method.rig
    rig = rig or _synthetic_rig(roles)
    bindings = bind_roles(roles, rig, sink)
    elab = Elaborator(method, src, sink, rig, bindings, procedures)
    env = _globals(method, roles, sink)
    elab.globals = env
    scopes = {}
    for section in ("setup", "sequence", "teardown"):
        scope = Scope(env=dict(env), source=src, sink=ScopedSink(sink, src), section=section)
        scopes[section] = scope
        elab.block(getattr(method, section), scope)
    seq_env = {**env, **scopes["sequence"].env}
    crit_scope = Scope(env=seq_env, source=src, sink=ScopedSink(sink, src), section="sequence")
    criteria = compile_criteria(method, elab, crit_scope)
    site = rig.site.model_dump()
    steps = elab.steps["setup"] + elab.steps["sequence"] + elab.steps["teardown"]
    obs = check_observability(steps, {}, site, elab, lambda s: ScopedSink(sink, _src_of(s, src)))
    result = CheckResult(sink, method, None, obs)
    if not sink.ok():
        return result
    result.plan = _build_plan(method, src, rig, bindings, env, elab, criteria)
    return result


def _src_of(step, src: SourceText) -> SourceText:
    if step.where.file == src.name:
        return src
    std, _ = stdlib()
    for pdef in std.values():
        if pdef.source.name == step.where.file:
            return pdef.source
    return src


def _structure(method: A.Method, sink: DiagnosticSink, is_library: bool) -> None:
    seen: dict[str, Span] = {}
    for name, span in method.sections:
        if name in ("reference", "use", "procedure"):
            continue
        if name in seen:
            sink.error("E261", f"'{name}' appears twice (first at line {seen[name].line})", span)
        else:
            seen[name] = span
    if is_library:
        return
    # missing-section errors point at the first header or section, not at a leading comment
    first = method.sections[0][1] if method.sections else Span.none()
    head = Span(first.line, first.column, first.line, first.column + 1) if first.line \
        else Span(1, 1, 1, 2)
    for name, what in (("method", "a title: method \"...\""), ("version", "a version: version 1.0.0")):
        if name not in seen:
            sink.error("E260", f"a method needs {what}", head)
    for name, code in (("dut", "E262"), ("rig", "E262"), ("sequence", "E262")):
        if name not in seen:
            sink.error(code, f"a method needs a '{name}' section", head)
    if method.unattended not in (None, "allowed", "forbidden"):
        sink.error("E265", f"'unattended {method.unattended}': write 'unattended allowed' or "
                           "'unattended forbidden'", next(sp for n, sp in method.sections
                                                          if n == "unattended"))
    if "purpose" not in seen:
        sink.warning("W263", "the method states no purpose (02-method-documents MTH/PRG-20)", head)
    if method.dut is not None:
        names = {f.name for f in method.dut.fields}
        if "model" not in names:
            sink.warning("W264", "the dut block names no model (PRG-10)", method.dut.span)
        if "serial" not in names:
            sink.warning("W264", "the dut block declares no serial (PRG-10)", method.dut.span)


def _synthetic_rig(roles: tuple[A.Role, ...]) -> RigFile:
    """Without a rig file: one envelope-free device per role, so names and units still check."""
    devices, bind = {}, {}
    for r in roles:
        kind = _ROLE_TO_DEVICE.get(r.kind, r.kind)
        if kind not in ROLE_KINDS:
            continue
        axes = next((int(a.value.value) for a in r.args if a.name == "axes"
                     and isinstance(a.value, A.Number)), 1)
        spindle = next((a.value.name for a in r.args if a.name == "spindle"
                        and isinstance(a.value, A.Var)), None)
        try:
            devices[r.name] = Device(kind=kind, axes=axes, spindle=spindle)
        except Exception:  # an unknown kind is reported by bind_roles
            continue
        bind[r.name] = r.name
    return RigFile(name="(no rig file)", devices=devices, roles=bind, path="(no rig file)")


def _globals(method: A.Method, roles: tuple[A.Role, ...], sink: DiagnosticSink) -> dict:
    env: dict = {}
    for r in roles:
        env[r.name] = RoleRef(r.name, r.kind)
    ev = Evaluator(sink)
    for p in method.parameters:
        if p.default is None:
            sink.error("E212", f"method parameter '{p.name}' needs a default value", p.span)
            env[p.name] = None
            continue
        v = ev.eval(p.default, env)
        if v is not None and p.type.name not in ROLE_TYPES:
            elem = p.type.arg.name if p.type.arg else None
            v = ev.conform(v, p.type.name, p.default.span, f"parameter '{p.name}'", elem)
        env[p.name] = v
    return env


def _check_library(method: A.Method, src: SourceText, sink: DiagnosticSink, rig: RigFile | None,
                   procedures: dict[str, ProcedureDef]) -> CheckResult:
    """A file of procedures: call each in turn with its defaults and roles of the right kind."""
    roles: dict[str, A.Role] = {}
    for proc in method.procedures:
        for prm in proc.params:
            if prm.type.name in ROLE_TYPES and prm.name not in roles:
                roles[prm.name] = A.Role(prm.span, prm.name, _role_kind_for(prm.type.name, rig), ())
    role_tuple = tuple(roles.values())
    lib_rig = _bind_by_kind(role_tuple, rig) if rig is not None else _synthetic_rig(role_tuple)
    bindings = bind_roles(role_tuple, lib_rig, sink)
    elab = Elaborator(method, src, sink, lib_rig, bindings, procedures)
    env = {r.name: RoleRef(r.name, r.kind) for r in role_tuple}
    scope = Scope(env=env, source=src, sink=ScopedSink(sink, src), section="sequence")
    for proc in method.procedures:
        args = [A.Arg(p.span, p.name, A.Var(p.span, p.name)) for p in proc.params
                if p.type.name in ROLE_TYPES]
        for p in proc.params:
            if p.default is None and p.type.name not in ROLE_TYPES:
                env[f"_{proc.id}.{p.name}"] = _placeholder(p.type.name)
                args.append(A.Arg(p.span, p.name, A.Var(p.span, f"_{proc.id}.{p.name}")))
        elab.call(A.Call(proc.span, proc.id, tuple(args), proc.id_span), scope,
                  target=proc.id.replace(".", "_"), index=None)
    obs = check_observability(elab.steps["sequence"], {}, lib_rig.site.model_dump(), elab,
                              lambda s: ScopedSink(sink, _src_of(s, src)))
    result = CheckResult(sink, method, None, obs, is_library=True)
    if sink.ok() and method.procedures:
        result.plan = _build_plan(method, src, lib_rig, bindings, {}, elab, [],
                                  title=f"procedures of {Path(src.name).name}")
    return result


def _placeholder(type_name: str):
    from ..units import dims_of_dimension

    if type_name == "temperature":
        return Q(343.15, dims_of_dimension("temperature"), "temperature", "K")
    if type_name == "int":
        return Q(1.0, (), "dimensionless", "", True)
    if type_name in ("string",):
        return "placeholder"
    try:
        return Q(1.0, dims_of_dimension(type_name), type_name, "")
    except KeyError:
        return Q(1.0, (), "dimensionless", "")


def _role_kind_for(ptype: str, rig: RigFile | None) -> str:
    kinds = PARAM_ROLE_TYPES.get(ptype, set())
    if rig is not None:
        for dev in rig.devices.values():
            if dev.kind in kinds:
                return dev.kind if dev.kind in ROLE_KINDS else ptype
    return {"rotary_axis": "dividing_head", "rate_axis": "rate_table", "positioner": "rotary_table",
            "channel": "daq", "chamber": "climatic_chamber", "coils": "helmholtz"}.get(
        ptype, sorted(kinds)[0] if kinds else "daq")


def _bind_by_kind(roles: tuple[A.Role, ...], rig: RigFile) -> RigFile:
    """Bind each procedure role to the rig's first device that can fill it."""
    bind = {}
    for r in roles:
        target = rig.roles.get(r.name)
        if target is None:
            for role_name, tgt in rig.roles.items():
                dev = rig.devices[tgt.split(".", 1)[0]]
                if dev.kind in ROLE_KINDS.get(r.kind, set()):
                    target = tgt
                    break
        if target is not None:
            bind[r.name] = target
    return rig.model_copy(update={"roles": bind})


def _build_plan(method: A.Method, src: SourceText, rig: RigFile, bindings: dict, env: dict,
                elab: Elaborator, criteria: list, title: str | None = None) -> P.Plan:
    dut_fields: dict = {}
    required: list[str] = []
    if method.dut is not None:
        for f in method.dut.fields:
            if f.value == "required":
                required.append(f.name)
            elif isinstance(f.value, (str, tuple)):
                dut_fields[f.name] = list(f.value) if isinstance(f.value, tuple) else f.value
            elif isinstance(f.value, (A.Quantity, A.Number)):
                dut_fields[f.name] = float(f.value.value)
    conditions: list[P.ConditionSpec] = []
    if method.conditions is not None:
        if method.conditions.profile in ("normal", "normal_conditions"):
            conditions = list(NORMAL_CONDITIONS)
        ev = Evaluator(elab.sink)
        for c in method.conditions.items:
            nom, tol = ev.eval(c.nominal, env), ev.eval(c.tolerance, env)
            if isinstance(nom, Q) and isinstance(tol, Q):
                t = tol.si - 273.15 if tol.unit.strip() == "degC" else tol.si
                conditions = [x for x in conditions if x.name != c.name]
                conditions.append(P.ConditionSpec(name=c.name, nominal=nom.si, tolerance=t,
                                                  unit=nom.unit))
    params = {}
    for k, v in env.items():
        if isinstance(v, Q):
            params[k] = v.si
        elif isinstance(v, list) and all(isinstance(x, Q) for x in v):
            params[k] = [x.si for x in v]
        elif isinstance(v, (str, bool)):
            params[k] = v
    from .roles import POSITIONERS
    from .statements import _chain_axes

    roles = [P.RoleBinding(role=r, kind=b[0], device=b[1], device_kind=b[2], channel=b[3],
                           chain=[[float(x) for x in a] for a in _chain_axes(rig.devices[b[1]])]
                           if b[2] in POSITIONERS else [])
             for r, b in bindings.items()]
    decision = method.decision
    steps = elab.steps
    total = sum(s.duration for s in steps["setup"] + steps["sequence"] + steps["teardown"])
    return P.Plan(
        title=title or method.title or "", version=method.version or "0.0.0",
        method_file=src.name, method_sha256=hashlib.sha256(src.text.encode()).hexdigest(),
        method_text=src.text, rig_file=rig.path, rig_sha256=rig.sha256,
        site=rig.site.model_dump(), dut_kind=method.dut.kind if method.dut else "",
        dut_fields=dut_fields, dut_required=required, roles=roles, conditions=conditions,
        unattended_allowed=method.unattended == "allowed",
        parameters=params, setup=steps["setup"], sequence=steps["sequence"],
        teardown=steps["teardown"], criteria=criteria,
        decision=decision.rule if decision else "simple",
        guard_k=decision.k if decision and decision.rule == "guard_band" else 2.0,
        duration=total,
        outputs={name: dict(info.outputs) for name, info in elab.results.items()})


__all__ = ["CheckResult", "check_file", "check_source", "ConfigError"]
