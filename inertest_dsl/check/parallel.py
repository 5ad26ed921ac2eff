"""``parallel { ... }`` and ``during``: which statements may run together, and their plan steps.

Each statement of a ``parallel`` block is a *branch*; the branches start together and the
block ends when the last one ends (grammar/README.md, docs/execution.md). The plan brackets the
branches' steps with ``ParallelBegin`` (the number of steps of each branch) and
``ParallelEnd``; each branch's steps are placed on the time line from the block's start.

Checks (located at the branch's statement):

* E340 two branches use one device (one axis of a multi-axis table may run beside another);
* E341 a branch records while another moves the positioner or centrifuge carrying the DUT
  (the kinematics of the record would not be planned);
* E342 the body of a ``during`` commands the device that ``during`` holds;
* E343 ``during`` needs a command that holds a load (an excitation, a rate or a spin).

W257 (the block then runs its statements in order, the plan as for a plain block): a branch
holds a procedure call, an operator step (prompt, confirm, mount, orient), servo mode or a
crossing record, two branches record (one acquisition at a time), or the block is nested in a
branch of another.
"""

from __future__ import annotations

from typing import Any

from .. import ast as A
from .. import plan as P
from .values import RoleRef

MOTION = (P.MoveAxis, P.SetRate, P.StopAxis, P.Spin, P.ServoAxis)
HOLDING = {"sine", "sweep", "random", "field", "level", "voltage", "rate", "spin"}


# ------------------------------------------------------------------ what cannot run together
def _walk(stmt: Any):
    """The statement and every statement nested in it."""
    yield stmt
    for child in _children(stmt):
        yield from _walk(child)


def _children(stmt: Any) -> list:
    if isinstance(stmt, (A.For, A.During, A.Parallel)):
        return list(stmt.body.stmts) if stmt.body is not None else []
    if isinstance(stmt, A.If):
        out = list(stmt.then.stmts) if stmt.then is not None else []
        if isinstance(stmt.otherwise, A.Block):
            out += list(stmt.otherwise.stmts)
        elif isinstance(stmt.otherwise, A.If):
            out.append(stmt.otherwise)
        return out
    return []


def _in_order_reason(stmt: Any) -> str | None:
    """Why this statement (or one nested in it) cannot run beside other branches."""
    for s in _walk(stmt):
        if isinstance(s, A.CallStmt) or (isinstance(s, A.Assign) and isinstance(s.value, A.Call)):
            return f"line {s.span.line} calls a procedure (its estimator takes its rows in order)"
        if isinstance(s, (A.Prompt, A.Confirm, A.Mount, A.Orient)):
            return f"line {s.span.line} is an operator step"
        if isinstance(s, A.RecordCrossings) or (isinstance(s, A.DeviceCmd) and s.op == "servo"):
            return f"line {s.span.line} uses servo mode"
    return None


def _records(stmt: Any) -> int | None:
    return next((s.span.line for s in _walk(stmt) if isinstance(s, A.Record)), None)


def in_order_reason(stmts: list) -> str | None:
    """Why the branches of a block must run one after another, or None."""
    for stmt in stmts:
        why = _in_order_reason(stmt)
        if why is not None:
            return why
    lines = [ln for ln in (_records(s) for s in stmts) if ln is not None]
    if len(lines) > 1:
        return (f"the branches at lines {lines[0]} and {lines[1]} both record (the rig acquires "
                "one record at a time)")
    return None


# ------------------------------------------------------------------ elaboration
def parallel(elab, s: A.Parallel, scope) -> None:
    """Elaborate a ``parallel`` block (see the module docstring)."""
    stmts = list(s.body.stmts) if s.body is not None else []
    why = "it is inside a branch of another parallel block" if elab.parallel_depth else \
        in_order_reason(stmts)
    if why is not None:
        scope.sink.warning("W257", f"'parallel' runs its statements in order here: {why}",
                           s.span)
        elab.block(s.body, scope)
        return
    steps = elab.steps[scope.section]
    t0 = elab.timing.t
    elab.n_parallel += 1
    begin = elab.emit(scope, s.span, P.ParallelBegin, id=elab.n_parallel, branches=[])
    if begin is None:
        return
    i_begin = len(steps) - 1
    branches: list[tuple[Any, int, int]] = []
    ends = [t0]
    elab.parallel_depth += 1
    try:
        for stmt in stmts:
            elab.timing.t = t0
            start = len(steps)
            elab.stmt(stmt, scope)
            ends.append(elab.timing.t)
            if len(steps) > start:
                branches.append((stmt, start, len(steps)))
            if elab.too_many:
                return
    finally:
        elab.parallel_depth -= 1
        elab.timing.t = max(ends)
    if len(branches) < 2:  # nothing runs beside anything: a plain block
        del steps[i_begin]
        elab.count -= 1
        return
    _conflicts(elab, scope, [(stmt, steps[a:b]) for stmt, a, b in branches])
    begin.__dict__["branches"] = [b - a for _, a, b in branches]
    elab.emit(scope, s.span, P.ParallelEnd, id=elab.n_parallel)


def _device(elab, role: str) -> str:
    b = elab.bindings.get(role)
    return b.device_id if b is not None and not b.placeholder else f"role:{role}"


def _uses(elab, step: Any) -> list[tuple[str, Any, str]]:
    """(device, axis or '*', role) of every device the step commands or waits on."""
    role = getattr(step, "role", None)
    if role is None:
        return []
    dev = _device(elab, role)
    if isinstance(step, (P.MoveAxis, P.SetRate, P.ServoAxis)):
        return [(dev, step.axis, role)]
    if isinstance(step, P.StopAxis):
        return [(dev, "*" if step.axis is None else step.axis, role)]
    return [(dev, "*", role)]


def _conflicts(elab, scope, branches: list[tuple[Any, list]]) -> None:
    carriers = {_device(elab, role) for role, _ in elab.mounts.values()}
    seen: list[tuple[int, dict, str | None, str | None]] = []  # earlier branches
    for stmt, steps in branches:
        uses: dict[tuple[str, Any], str] = {}
        moved = next((st.role for st in steps if isinstance(st, MOTION)
                      and _device(elab, st.role) in carriers), None)
        recorded = next((st.role for st in steps if isinstance(st, P.Record)), None)
        for st in steps:
            for dev, axis, role in _uses(elab, st):
                uses.setdefault((dev, axis), role)
        for line, other, other_moved, other_recorded in seen:
            clash = next(((k, r) for k, r in uses.items() if any(
                k[0] == o[0] and (k[1] == o[1] or "*" in (k[1], o[1])) for o in other)), None)
            if clash is not None:
                (dev, axis), role = clash
                name = dev.removeprefix("role:")
                b = elab.bindings.get(role)
                where = "" if axis == "*" or b is None or b.device.axes < 2 else \
                    f", axis {axis + 1}"
                scope.sink.error("E340", f"this branch and the branch at line {line} both use "
                                         f"'{role}' (device '{name}'{where}): the branches of a "
                                         "parallel block command distinct devices (or distinct "
                                         "axes of one table)", stmt.span)
                break
            pair = (recorded, other_moved) if recorded and other_moved else \
                (other_recorded, moved) if other_recorded and moved else None
            if pair is not None:
                rec, mover = pair
                scope.sink.error("E341", f"a branch records '{rec}' while another moves "
                                         f"'{mover}', which carries the DUT (this branch and "
                                         f"the one at line {line}): the kinematics of the "
                                         "record are not planned; record after the parallel "
                                         "block", stmt.span)
                break
        seen.append((stmt.span.line, uses, moved, recorded))


def during(elab, s: A.During, scope) -> None:
    """``during role.cmd { body }``: the load is on while the body runs, then off (or the axis
    stopped). E343 for a command that holds no load, E342 when the body commands its device."""
    from . import commands

    role = scope.env.get(s.cmd.role)
    if s.cmd.op not in HOLDING:
        cmd = f"{s.cmd.role}.{s.cmd.op}"
        scope.sink.error("E343", f"'during' needs a command that holds a load while its body "
                                 f"runs (an excitation, a rate or a spin), not '{cmd}'",
                         s.cmd.span)
        commands.device_command(elab, s.cmd, scope)
        elab.block(s.body, scope)
        return
    commands.device_command(elab, s.cmd, scope)
    steps = elab.steps[scope.section]
    start = len(steps)
    elab.block(s.body, scope)
    if not isinstance(role, RoleRef):
        return
    dev = _device(elab, role.role)
    held = f"{s.cmd.role}.{s.cmd.op}"
    for st in steps[start:]:
        if getattr(st, "role", None) is not None and _device(elab, st.role) == dev:
            name, line = dev.removeprefix("role:"), st.where.line
            scope.sink.error("E342", f"the body of 'during {held}' commands '{st.role}' "
                                     f"(device '{name}') at line {line}, the device 'during' "
                                     "holds", s.cmd.span)
            break
    if s.cmd.op in ("rate", "spin"):
        elab.emit(scope, s.span, P.StopAxis, role=role.role, axis=None)
    else:
        elab.emit(scope, s.span, P.Excite, role=role.role, kind="off")


def planned_duration(steps: list) -> float:
    """The plan's estimated duration: the sum of its step durations, a parallel block counting
    from its start to its join (the sum, in the same order, when there is none)."""
    if not any(isinstance(s, P.ParallelBegin) for s in steps):
        return sum(s.duration for s in steps)
    total, it = 0.0, iter(steps)
    for s in it:
        if isinstance(s, P.ParallelBegin):
            inner = [next(it) for _ in range(sum(s.branches))]
            total += max((x.t_start + x.duration for x in inner), default=s.t_start) - s.t_start
        else:
            total += s.duration
    return total


__all__ = ["during", "in_order_reason", "parallel", "planned_duration"]
