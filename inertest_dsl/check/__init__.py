"""Check passes: method text + rig file -> diagnostics and, when clean, an immutable Plan."""

from __future__ import annotations

import gc
from collections import ChainMap
from pathlib import Path

from .. import ast as A
from ..errors import ConfigError
from ..parse import parse_method
from ..rigfile import RigFile, load_rig
from ..source import DiagnosticSink, SourceText, Span
from .criteria import compile_criteria
from .elaborate import Elaborator, check_type_ref
from .library import ProcedureDef, load_uses, stdlib
from .library_file import check_library
from .limits import check_step_limits
from .observability import check_observability
from .plan_build import build_plan
from .result import CheckResult
from .roles import bind_roles, synthetic_rig
from .scope import Scope, ScopedSink
from .sources import source_of
from .values import ROLE_TYPES, Evaluator, RoleRef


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
    """Parse and check method text; a plan when every check passes."""
    enabled = gc.isenabled()
    if enabled:  # a check allocates a plan's worth of objects that all live on: collecting
        gc.disable()  # them meanwhile (a tenth of a check) would find nothing to free
    try:
        return _check_source(src, rig)
    except RecursionError:  # past the per-body limits of syntax_limits.py, through calls
        sink = DiagnosticSink(src)
        sink.error("E110", "the method nests too deeply for the checker (blocks inside "
                           "procedure calls inside blocks ...); flatten it", Span(1, 1, 1, 2))
        return CheckResult(sink)
    finally:
        if enabled:
            gc.enable()


def _check_source(src: SourceText, rig: RigFile | None) -> CheckResult:
    sink = DiagnosticSink(src)
    method = parse_method(src, sink)
    if method is None:
        return CheckResult(sink)
    std, problems = stdlib()
    for d in problems:
        sink.items.append(d)
    # the library stays underneath (a ChainMap, same keys and order as a merged dict): only the
    # procedures the method calls are unpickled
    procedures: ChainMap[str, ProcedureDef] = ChainMap({}, std)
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
        return check_library(method, src, sink, rig, procedures)
    roles = method.rig
    rig = rig or synthetic_rig(roles)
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
    check_step_limits(steps, rig, bindings, lambda s: ScopedSink(sink, source_of(s, src)))
    obs = check_observability(steps, {}, site, elab,
                              lambda s: ScopedSink(sink, source_of(s, src)))
    result = CheckResult(sink, method, None, obs)
    if not sink.ok():
        return result
    plan = build_plan(method, src, rig, bindings, env, elab, criteria)
    # the plan evaluates the conditions (E200 ... there too): a plan only without errors
    result.plan = plan if sink.ok() else None
    return result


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
        sink.warning("W263", "the method states no purpose", head)
    if method.dut is not None:
        names = {f.name for f in method.dut.fields}
        if "model" not in names:
            sink.warning("W264", "the dut block names no model (PRG-10)", method.dut.span)
        if "serial" not in names:
            sink.warning("W264", "the dut block declares no serial (PRG-10)", method.dut.span)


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


__all__ = ["CheckResult", "check_file", "check_source", "ConfigError"]
