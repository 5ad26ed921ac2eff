"""The command table: one entry per device verb of the language.

An entry ties a catalogue verb (its operands and their types, :data:`catalogue.VERBS`) to the
plan step it builds, the envelope rule that checks the step against the bound device and the
timing rule that estimates its duration. Which role kinds accept a verb is the catalogue's
business (each device kind lists its verbs). Adding a verb: its :class:`catalogue.Verb`, the
verb in the kinds that accept it, one :class:`Command` here and its step class in ``plan.py``.

:data:`STEP_RULES` also gives the non-device steps (``wait``, ``record`` ...) their rules, so
the elaborator finds every step's envelope and timing rule in one place.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from .. import ast as A
from .. import catalogue as C
from .. import kinematics as K
from .. import plan as P
from ..units import dims_of_dimension, temperature_difference
from . import acoustic_driver, acoustic_spectrum
from . import envelope as E
from . import servo as S
from . import shaker_driver
from . import timing as T
from .values import Q, RoleRef


@dataclass(frozen=True)
class StepRule:
    """How a step is checked against the device envelope and how long it takes."""

    envelope: Callable | None  # (EnvelopeCheck, step) -> None
    timing: Callable | None  # (Timing, step) -> seconds


@dataclass(frozen=True)
class Command:
    """A device verb of the language on the check side.

    ``build(elab, scope, stmt, role, values, axis, spans)`` emits the step(s) from the
    evaluated operands (``values``: operand name -> checked value).
    """

    verb: str
    step: type[P._Step]
    build: Callable
    envelope: Callable | None
    timing: Callable | None

    @property
    def operands(self) -> tuple[C.Operand, ...]:
        return C.VERBS[self.verb].operands


# ---------------------------------------------------------------- step builders

def _si(v) -> float | None:
    return v.si if v is not None else None


def build_move(elab, scope, s: A.DeviceCmd, role: RoleRef, vals: dict, axis: int,
               spans: dict) -> None:
    rate = vals["rate"]
    if role.kind == "centrifuge" and shaker_driver.driver_bound(elab, role.role) is not None:
        scope.sink.error("E321", f"'{role.role}.move' indexes the fixture stage on the arm; the "
                                 f"centrifuge's driver has no stage command (only the simulated "
                                 f"centrifuge of the FMU rig has one)", s.span)
        return
    elab.emit(scope, s.span, P.MoveAxis, spans=spans, role=role.role, axis=axis,
              angle=vals["angle"].si, rate=abs(rate.si) if rate is not None else None)


def build_rate(elab, scope, s, role, vals, axis, spans) -> None:
    elab.emit(scope, s.span, P.SetRate, spans=spans, role=role.role, axis=axis,
              rate=vals["rate"].si, hold=_si(vals["duration"]))


def build_stop(elab, scope, s, role, vals, axis, spans) -> None:
    elab.emit(scope, s.span, P.StopAxis, role=role.role, axis=axis if s.axis else None)


def build_spin(elab, scope, s, role, vals, axis, spans) -> None:
    level = vals["level"]
    b = elab.bindings.get(role.role)
    env = b.device.envelope if b else {}
    # E230/E231 said so, or a check without a rig file: no radius to ask for
    unbound = b is None or b.placeholder or elab.rig.path == "(no rig file)"
    if not isinstance(level, Q):
        scope.sink.error("E201", "'spin' needs a rate (rpm, deg/s) or an acceleration (g)",
                         s.span)
        return
    if level.dims == dims_of_dimension("angular_rate"):
        rate = level.si
    elif level.dims == dims_of_dimension("acceleration"):
        radius = env.get("radius")
        if not radius and unbound:
            return
        if not radius:
            scope.sink.error("E234", f"'spin {level.show()}' needs the radius of role "
                                     f"'{role.role}' in the rig file envelope", s.span)
            return
        # a negative level turns the arm the other way (the same specific force)
        rate = (abs(level.si) / radius) ** 0.5 * (-1.0 if level.si < 0 else 1.0)
    else:
        scope.sink.error("E201", f"'spin' needs a rate or an acceleration, got a {level.dim}",
                         s.span)
        return
    d = vals["duration"]
    elab.emit(scope, s.span, P.Spin, role=role.role, rate=rate, hold=d.si if d else None)


def build_temperature(elab, scope, s, role, vals, axis, spans) -> None:
    elab.emit(scope, s.span, P.SetTemperature, spans=spans, role=role.role,
              setpoint=vals["setpoint"].si, ramp=_si(vals["ramp"]))


def build_soak(elab, scope, s, role, vals, axis, spans) -> None:
    w = vals["within"]
    timeout = vals["timeout"]
    elab.emit(scope, s.span, P.SoakUntilStable, role=role.role,
              tolerance=temperature_difference(w.si, w.unit), window=vals["over"].si,
              timeout=timeout.si if timeout is not None else 4 * 3600.0,
              target=elab.timing.setpoint.get(role.role))


def build_excite(elab, scope, s, role, vals, axis, spans) -> None:
    """Shaker, coil and acoustic verbs: SI parameters, the hold time from ``duration``."""
    params: dict = {}
    hold = None
    for k, v in vals.items():
        if k == "duration" and s.op != "shock":  # a shock's duration is its pulse length
            hold = v.si if v is not None else None
        elif isinstance(v, Q):
            params[k] = v.si
        elif isinstance(v, A.SignedAxis):
            vec = K.body_axis(v.name, v.negative)
            if vec is None:
                scope.sink.error("E271", f"unknown body axis '{v.text()}'", v.span)
                return
            params[k] = [float(x) for x in vec]
        elif isinstance(v, str):
            params[k] = v
    if s.op == "level":
        params.pop("spectrum", None)
        if vals.get("spectrum") is not None:
            lv = vals.get("level")
            sp = acoustic_spectrum.spectrum_params(elab, scope, vals["spectrum"],
                                                   s.args.get("spectrum"),
                                                   lv.si if isinstance(lv, Q) else None,
                                                   role.role, s.span)
            if sp is None:
                return
            params.update(sp)
    shaker_driver.check(elab, scope, s.op, role.role, params, spans, s.span)
    acoustic_driver.check(elab, scope, s.op, role.role, params, spans, s.span)
    elab.emit(scope, s.span, P.Excite, role=role.role, kind=s.op, params=params, hold=hold)


# ---------------------------------------------------------------- the table

COMMANDS: dict[str, Command] = {c.verb: c for c in (
    Command("move", P.MoveAxis, build_move, E.move, T.move),
    Command("rate", P.SetRate, build_rate, E.rate, T.rate),
    Command("stop", P.StopAxis, build_stop, None, T.stop),
    Command("servo", P.ServoAxis, S.build_servo, S.servo_envelope, S.servo_timing),
    Command("spin", P.Spin, build_spin, E.spin, T.spin),
    Command("sine", P.Excite, build_excite, E.excite, T.hold),
    Command("sweep", P.Excite, build_excite, E.excite, T.hold),
    Command("random", P.Excite, build_excite, E.excite, T.hold),
    Command("shock", P.Excite, build_excite, E.excite, T.hold),
    Command("off", P.Excite, build_excite, E.excite, T.hold),
    Command("field", P.Excite, build_excite, E.excite, T.hold),
    Command("level", P.Excite, build_excite, E.excite, T.hold),
    Command("voltage", P.Excite, build_excite, E.excite, T.hold),
    Command("temperature", P.SetTemperature, build_temperature, E.temperature, T.temperature),
    Command("soak", P.SoakUntilStable, build_soak, None, T.soak),
)}

assert set(COMMANDS) == set(C.VERBS), "every catalogue verb needs a command (and vice versa)"


def _rules() -> dict[type, StepRule]:
    """Step class -> rules; a class shared by several verbs dispatches on its ``kind``."""
    by_step: dict[type, list[Command]] = {}
    for cmd in COMMANDS.values():
        by_step.setdefault(cmd.step, []).append(cmd)
    out: dict[type, StepRule] = {}
    for cls, cmds in by_step.items():
        if len(cmds) == 1:
            out[cls] = StepRule(cmds[0].envelope, cmds[0].timing)
            continue
        by_kind = {c.verb: c for c in cmds}
        out[cls] = StepRule(
            lambda chk, step, by_kind=by_kind: (by_kind[step.kind].envelope or _none)(chk, step),
            lambda tim, step, by_kind=by_kind: (by_kind[step.kind].timing or _zero)(tim, step))
    return out


def _none(*_) -> None:
    return None


def _zero(*_) -> float:
    return 0.0


STEP_RULES: dict[type, StepRule] = {
    **_rules(),
    P.Wait: StepRule(None, T.wait),
    P.WaitUntil: StepRule(None, T.wait_until),
    P.Record: StepRule(E.record, T.record),
    P.RecordCrossings: StepRule(None, S.crossings_timing),
}
NO_RULES = StepRule(None, None)


# ---------------------------------------------------------------- device statements

def device_command(elab, s: A.DeviceCmd, scope) -> None:
    """``head.move 90 deg``: the role may take the verb, operands have their types."""
    role = elab.role_of(scope, s.role, s.role_span)
    if role is None:
        return
    cmd = COMMANDS.get(s.op)
    if C.kind(role.kind) is None:  # an unknown role kind: E233 said so
        return
    if cmd is None or role.kind not in C.roles_with_verb(s.op):
        scope.sink.error("E221", f"role '{role.role}' ({role.kind}) has no command '{s.op}'",
                         s.span)
        return
    vals = _operands(elab, s, scope)
    if vals is None:
        return
    axis = 0
    if s.axis is not None:
        axis = elab.axis_index(role.role, s.axis, s, scope)
        if axis is None:
            return
    spans = {k: n.span for k, n in s.args.items() if hasattr(n, "span")}
    cmd.build(elab, scope, s, role, vals, axis, spans)


def _operands(elab, s: A.DeviceCmd, scope) -> dict | None:
    """Evaluate each operand and check it against the catalogue's operand type."""
    ev = elab.ev(scope)
    verb = C.VERBS[s.op]
    vals: dict = {}
    ok = True
    for name, node in s.args.items():
        if node is None or isinstance(node, (str, A.SignedAxis)):
            vals[name] = node
            continue
        if isinstance(node, A.Amplitude):
            v = ev.eval(node.value, scope.env)
            if v is not None and not isinstance(v, Q):
                scope.sink.error("E201", "the amplitude must be a quantity", node.span)
                ok = False
            if node.qualifier is None:
                scope.sink.error("E272", "amplitude without qualifier: write pk, pkpk or rms "
                                         "(grammar/README.md)", node.span)
                ok = False
            vals[name] = v
            vals["qualifier"] = node.qualifier
            continue
        op = verb.operand(name)
        if op is None or op.type in ("rate_or_acceleration", "spectrum"):  # the builder decides
            v = ev.eval(node, scope.env)
            vals[name] = v
            if op is None and v is None:
                ok = False
            continue
        if op.type == "sound_level":
            # on an acoustic source a plain dB level is a sound pressure level (language.md §3)
            v = ev.eval(node, scope.env)
            if isinstance(v, Q) and v.dim == "level":
                v = Q(v.si, dims_of_dimension("sound_level"), "sound_level", v.unit)
            v = ev.conform(v, "sound_level", node.span, op.what) if v is not None else None
        else:
            v = ev.expect(node, scope.env, op.type, op.what)
        if v is None:
            ok = False
        vals[name] = v
    return vals if ok else None


__all__ = ["COMMANDS", "Command", "NO_RULES", "STEP_RULES", "StepRule", "device_command"]
