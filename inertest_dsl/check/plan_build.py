"""The plan of a checked method: its steps with the rig binding, DUT fields and conditions."""

from __future__ import annotations

import hashlib

from .. import ast as A
from .. import catalogue
from .. import plan as P
from ..rigfile import RigFile
from ..source import SourceText
from ..units import temperature_difference
from .elaborate import Elaborator
from .parallel import planned_duration
from .pose import chain_axes
from .roles import Binding
from .values import Evaluator, Q

NORMAL_CONDITIONS = [  # CND-10
    P.ConditionSpec(name="temperature", nominal=298.15, tolerance=10.0, unit="degC"),
    P.ConditionSpec(name="pressure", nominal=750 * 133.322387415, tolerance=30 * 133.322387415,
                    unit="mmHg"),
    P.ConditionSpec(name="humidity", nominal=0.65, tolerance=0.15, unit="%RH"),
]


def build_plan(method: A.Method, src: SourceText, rig: RigFile, bindings: dict[str, Binding],
               env: dict, elab: Elaborator, criteria: list, title: str | None = None) -> P.Plan:
    """The immutable plan of a checked method: steps, roles, DUT, conditions, criteria."""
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
                t = temperature_difference(tol.si, tol.unit)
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
    roles = [P.RoleBinding(role=r, kind=b.role_kind, device=b.device_id,
                           device_kind=b.device_kind, channel=b.channel,
                           chain=[[float(x) for x in a] for a in chain_axes(b.device)]
                           if catalogue.family(b.device_kind) == "positioner" else [],
                           radius=b.device.envelope.get("radius")
                           if catalogue.family(b.device_kind) == "centrifuge" else None)
             for r, b in bindings.items()]
    decision = method.decision
    steps = elab.steps
    total = planned_duration(steps["setup"] + steps["sequence"] + steps["teardown"])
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
