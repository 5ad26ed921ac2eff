"""A file of procedures without a sequence: each procedure called once with its defaults."""

from __future__ import annotations

import dataclasses

from pathlib import Path

from .. import ast as A
from ..rigfile import RigFile
from ..source import DiagnosticSink, SourceText
from ..units import dims_of_dimension
from .calls import call
from .library import ProcedureDef
from .limits import check_step_limits
from .observability import check_observability
from .plan_build import build_plan
from .result import CheckResult
from .roles import bind_by_kind, bind_roles, role_kind_for, synthetic_rig
from .elaborate import Elaborator
from .scope import Scope, ScopedSink
from .sources import source_of
from .values import ROLE_TYPES, Q, RoleRef


def check_library(method: A.Method, src: SourceText, sink: DiagnosticSink, rig: RigFile | None,
                  procedures: dict[str, ProcedureDef]) -> CheckResult:
    """A file of procedures: call each in turn with its defaults and roles of the right kind."""
    roles: dict[str, A.Role] = {}
    for proc in method.procedures:
        used = _axes_used(proc.body)
        for prm in proc.params:
            if prm.type.name in ROLE_TYPES and prm.name not in roles:
                n = used.get(prm.name, 1)
                args = (A.Arg(prm.span, "axes", A.Number(prm.span, float(n), True)),) \
                    if n > 1 else ()
                roles[prm.name] = A.Role(prm.span, prm.name,
                                         role_kind_for(prm.type.name, rig, n), args)
    role_tuple = tuple(roles.values())
    lib_rig = bind_by_kind(role_tuple, rig) if rig is not None else synthetic_rig(role_tuple)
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
        call(elab, A.Call(proc.span, proc.id, tuple(args), proc.id_span), scope,
             target=proc.id.replace(".", "_"), index=None)
    check_step_limits(elab.steps["sequence"], lib_rig, bindings,
                      lambda s: ScopedSink(sink, source_of(s, src)))
    obs = check_observability(elab.steps["sequence"], {}, lib_rig.site.model_dump(), elab,
                              lambda s: ScopedSink(sink, source_of(s, src)))
    result = CheckResult(sink, method, None, obs, is_library=True)
    if sink.ok() and method.procedures:
        result.plan = build_plan(method, src, lib_rig, bindings, {}, elab, [],
                                 title=f"procedures of {Path(src.name).name}")
    return result


def _axes_used(node, out: dict[str, int] | None = None) -> dict[str, int]:
    """Role -> number of positioner axes the statements under ``node`` name (``table.axis(inner)``
    needs two, ``middle`` three), so that the library check binds a positioner that has them."""
    out = {} if out is None else out
    if isinstance(node, A.DeviceCmd) and node.axis:
        n = 3 if node.axis == "middle" else 2 if node.axis in ("inner", "outer") else 1
        out[node.role] = max(out.get(node.role, 1), n)
    if isinstance(node, (list, tuple)):
        for x in node:
            _axes_used(x, out)
    elif dataclasses.is_dataclass(node):
        for f in dataclasses.fields(node):
            v = getattr(node, f.name)
            if isinstance(v, (list, tuple)) or dataclasses.is_dataclass(v):
                _axes_used(v, out)
    return out


def _placeholder(type_name: str):
    if type_name == "estimate":
        from .values import ResultRef

        return ResultRef("_placeholder")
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
