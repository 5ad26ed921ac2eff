"""Servo mode of a table axis and angle-crossing records (E300-E306).

``table.axis(inner).servo from gyro.u_po`` slaves the axis to a gyro pickoff: the table then
turns at the rate that nulls the pickoff, -(e_I . Omega_E + drift) / (e_I . t), which the check
predicts with zero drift from the planned pose (for durations and the envelope).
``record crossings of table every 10 deg over 360 deg as servo(...)`` timestamps the crossings
of the axis angle through the marks. The rig file must declare the axis's servo mode
(``[devices.X.servo]``, with the pickoff channel among its ``sources``) and its crossing reader
(``[devices.X.crossing_reader]``, with the step among its ``steps``).
"""

from __future__ import annotations

import math

import numpy as np

from .. import ast as A
from .. import catalogue as C
from .. import kinematics as K
from .. import plan as P
from ..units import display
from . import pose
from .values import RoleRef

#: body axis each servo-source kind senses (x 0, y 1, z 2): a floated gyro's IA is case y
SENSE_AXIS = {"floated_gyro": 1}
MIN_INTERVALS = 5  # fewer crossing intervals per record cannot give a 5-term fit


NO_RIG = "(no rig file)"


def _declared(elab, device, what: str):
    """The device's servo / crossing-reader declaration; checked without a rig file, one on
    the last axis is assumed (any source, any step)."""
    decl = getattr(device, what)
    if decl is not None or elab.rig.path != NO_RIG:
        return decl
    from ..rigfile import AXIS_NAMES, CrossingReaderDecl, ServoDecl

    axis = AXIS_NAMES.get(device.axes, ("main",))[-1]
    return ServoDecl(axis=axis) if what == "servo" else \
        CrossingReaderDecl.model_construct(axis=axis, steps=(), timestamp_jitter=0.0,
                                           mark_accuracy=0.0)


def _driver_path(elab, scope, role: str, what: str, span, feature: str) -> bool:
    """A driver-bound positioner whose dialect does not declare ``feature`` (``servo``: an
    external-input mode; ``crossings``: a crossing latch): E306."""
    b = elab.bindings.get(role)
    if b is None or b.placeholder or b.device.driver is None:
        return False
    if feature in _dialect_features(b.device.driver):
        return False
    dialect = b.device.driver.dialect
    name = f"'{dialect}'" if isinstance(dialect, str) else "(inline)"
    missing = "external-input mode" if feature == "servo" else "crossing latch"
    scope.sink.error("E306", f"{what} is not supported by this dialect: role '{role}' is bound "
                             f"to device '{b.device_id}' through dialect {name} "
                             f"({elab.rig.where('devices', b.device_id)}), which declares no "
                             f"{missing}; use a dialect that does (acutrol-servo) or run it on "
                             "the virtual rig", span)
    return True


def _dialect_features(driver) -> frozenset[str]:
    """The binding's dialect features; imported from the drivers only here and only when they
    are installed (the core runs without them: then no dialect declares anything)."""
    try:
        from rigs.dialects import features
    except ImportError:
        return frozenset()
    try:
        return features(driver.model_dump(exclude_none=True))
    except Exception:  # noqa: BLE001 - a broken binding was reported when the rig file loaded
        return frozenset()


def _axis(elab, scope, s, role: RoleRef, declared: str, what: str) -> int | None:
    b = elab.bindings[role.role]
    if s.axis is None:
        return b.device.axis_number(declared)
    k = elab.axis_index(role.role, s.axis, s, scope)
    if k is not None and k != b.device.axis_number(declared):
        scope.sink.error("E300", f"axis '{s.axis}' of role '{role.role}' has no {what}: the rig "
                                 f"file declares it on axis '{declared}' "
                                 f"({elab.rig.where('devices', b.device_id, what)})", s.span)
        return None
    return k


def servo_geometry(elab, role: str, axis: int, sense: int):
    """(C_b^l with the axis at 0, axis unit vector in ENU, e_I . t) from the planned pose."""
    b = elab.bindings.get(role)
    m = next((m for m in elab.mounts.values() if m[0] == role), None)
    if b is None or m is None:
        return None
    axes = pose.chain_axes(b.device)
    angles, _ = elab.timing.state(role)
    angs = list(angles)
    angs[axis] = 0.0
    C0 = K.chain(axes, angs, m[1])
    A_ = np.eye(3)
    for j in range(axis):
        A_ = A_ @ K.rot(axes[j], angles[j])
    t_level = A_ @ np.asarray(axes[axis], dtype=float)
    gain = float((C0.T @ t_level)[sense])
    return C0, t_level, gain


def predicted_rate(C0: np.ndarray, t_level: np.ndarray, gain: float, angle: float,
                   sense: int, latitude: float) -> float:
    """Servo rate with zero drift: -(e_I . Omega_E) / (e_I . t) at the axis angle."""
    C = K.rot(t_level, angle) @ C0
    e_I = C[:, sense]
    return -float(e_I @ K.earth_rate_level(latitude)) / gain


def build_servo(elab, scope, s: A.DeviceCmd, role: RoleRef, vals: dict, axis: int,
                spans: dict) -> None:
    b = elab.bindings.get(role.role)
    if b is None or b.placeholder:
        return
    decl = _declared(elab, b.device, "servo")
    if decl is None:
        scope.sink.error("E300", f"role '{role.role}' (device '{b.device_id}') has no servo mode: "
                                 f"declare [devices.{b.device_id}.servo] in {elab.rig.path}",
                         s.span)
        return
    if _driver_path(elab, scope, role.role, "servo mode", s.span, "servo"):
        return
    k = _axis(elab, scope, s, role, decl.axis, "servo")
    if k is None:
        return
    src_name, _, chan = str(vals["source"]).partition(".")
    src = elab.role_of(scope, src_name, s.span)
    if src is None:
        return
    sb = elab.bindings.get(src.role)
    if sb is None or sb.placeholder:
        return
    channel = chan or sb.channel or ""
    wired = f"{sb.device_id}.{channel}"
    if wired not in decl.sources and elab.rig.path != NO_RIG:
        scope.sink.error("E301", f"'{vals['source']}' ({wired}) is not wired to the servo "
                                 f"amplifier of role '{role.role}' (sources: "
                                 f"{', '.join(decl.sources) or 'none'} in "
                                 f"{elab.rig.where('devices', b.device_id, 'servo')})", s.span)
        return
    sense = SENSE_AXIS.get(sb.device.kind, 1 if elab.rig.path == NO_RIG else None)
    if sense is None:
        scope.sink.error("E301", f"'{vals['source']}' is a {sb.device.kind}: servo mode needs a "
                                 f"gyro pickoff ({', '.join(SENSE_AXIS)})", s.span)
        return
    geo = servo_geometry(elab, role.role, k, sense)
    if geo is None:
        scope.sink.error("E270", f"servo mode needs the gyro mounted on role '{role.role}': a "
                                 f"'mount dut on {role.role}' must come first", s.span)
        return
    C0, t_level, gain = geo
    if abs(gain) < 1e-6:
        scope.sink.error("E302", "the gyro's input axis is perpendicular to the servo axis: its "
                                 "pickoff cannot drive the table (orient the input axis along "
                                 "the axis)", s.span)
        return
    angles, rates = elab.timing.state(role.role)
    lat = elab.rig.site.latitude or 0.0
    rate = predicted_rate(C0, t_level, gain, angles[k], sense, lat)
    if abs(rate) < 1e-9 and elab.rig.path == NO_RIG:
        rate = K.EARTH_RATE  # no site: any rate places the steps
    if abs(rate) < 1e-9:
        scope.sink.error("E302", "the gyro's input axis is perpendicular to Earth's axis here: "
                                 "the servo rate would be the drift alone and no duration can be "
                                 "planned (put the input axis toward the pole or the vertical)",
                         s.span)
        return
    elab.servo[(role.role, k)] = (sense, C0, t_level, gain, rate)
    elab.emit(scope, s.span, P.ServoAxis, spans=spans, role=role.role, axis=k, source=src.role,
              rate=rate, lock_window=decl.lock_window)


def record_crossings(elab, s: A.RecordCrossings, scope) -> None:
    ev = elab.ev(scope)
    role = elab.role_of(scope, s.role, s.role_span)
    step = ev.expect(s.step, scope.env, "angle", "the crossing step")
    over = ev.expect(s.over, scope.env, "angle", "the recorded angle")
    timeout = ev.expect(s.timeout, scope.env, "time", "the timeout") if s.timeout else None
    tags = elab.record_tags(s.args, scope, 'as servo(position: "S")')
    if role is None or step is None or over is None or (s.timeout and timeout is None):
        return
    if C.family(role.kind) != "positioner":
        scope.sink.error("E221", f"role '{role.role}' ({role.kind}) has no angle reader: record "
                                 "crossings of a positioner", s.role_span)
        return
    b = elab.bindings.get(role.role)
    if b is None or b.placeholder:
        return
    reader = _declared(elab, b.device, "crossing_reader")
    if reader is None:
        scope.sink.error("E303", f"role '{role.role}' (device '{b.device_id}') has no crossing "
                                 f"reader: declare [devices.{b.device_id}.crossing_reader] in "
                                 f"{elab.rig.path}", s.span)
        return
    if _driver_path(elab, scope, role.role, "crossing timestamps", s.span, "crossings"):
        return
    k = _axis(elab, scope, s, role, reader.axis, "crossing_reader")
    if k is None:
        return
    if reader.steps and not any(abs(step.si - x) <= 1e-9 * x for x in reader.steps):
        steps = ", ".join(display(x, "angle") for x in reader.steps)
        scope.sink.error("E304", f"crossing step {display(step.si, 'angle')} is not a step of the "
                                 f"angle reader of role '{role.role}' (steps: {steps} in "
                                 f"{elab.rig.where('devices', b.device_id, 'crossing_reader')})",
                         s.step.span if hasattr(s.step, "span") else s.span)
        return
    n = over.si / step.si
    if n < MIN_INTERVALS - 1e-9 or abs(n - round(n)) > 1e-6:
        scope.sink.error("E304", f"the recorded angle must be a whole number (>= {MIN_INTERVALS}) "
                                 f"of crossing steps; {display(over.si, 'angle')} is {n:.4g} "
                                 f"steps of {display(step.si, 'angle')}",
                         s.over.span if hasattr(s.over, "span") else s.span)
        return
    servo = elab.servo.get((role.role, k))
    angles, rates = elab.timing.state(role.role)
    if servo is not None and abs(rates[k] - servo[4]) > 1e-9 * abs(servo[4]):
        servo = None  # a move, rate or stop since the servo statement left servo mode
    lat = elab.rig.site.latitude or 0.0
    nominal: dict = {}
    if servo is not None:
        sense, C0, t_level, gain, rate = servo
        nominal = {**{f"C0_{i + 1}{j + 1}": float(C0[i, j]) for i in range(3) for j in range(3)},
                   "t_e": float(t_level[0]), "t_n": float(t_level[1]), "t_u": float(t_level[2]),
                   "sense": float(sense)}
    else:
        rate = rates[k]
    if abs(rate) < 1e-12:
        scope.sink.error("E305", f"axis {k} of role '{role.role}' does not turn here: put it in "
                                 "servo mode ('servo from <gyro>') or rate mode before recording "
                                 "crossings", s.span)
        return
    # first mark after the present angle, in the direction of motion
    a0 = angles[k]
    first = (math.floor(a0 / step.si) + 1) * step.si if rate > 0 else \
        (math.ceil(a0 / step.si) - 1) * step.si
    seconds = (abs(first - a0) + over.si) / abs(rate)
    limit = timeout.si if timeout is not None else 1.5 * seconds + 600.0
    if timeout is not None and timeout.si < seconds:
        scope.sink.error("E305", f"timeout {display(timeout.si, 'time')} is shorter than the "
                                 f"predicted {display(seconds, 'time')} for "
                                 f"{display(over.si, 'angle')} at "
                                 f"{display(abs(rate), 'angular_rate')}", s.timeout.span
                         if hasattr(s.timeout, "span") else s.span)
        return
    nominal.update({"rate": rate, "start": first, "duration": seconds})
    elab.emit(scope, s.span, P.RecordCrossings, role=role.role, axis=k, step=step.si,
              angle=over.si, timeout=limit, label=s.label, tags=tags, nominal=nominal)
    angles[k] = a0 + math.copysign(abs(first - a0) + over.si, rate)


def servo_timing(t, step: P.ServoAxis) -> float:
    _, rates = t.state(step.role)
    rates[step.axis] = step.rate
    return step.lock_window


def crossings_timing(t, step: P.RecordCrossings) -> float:
    return float(step.nominal.get("duration", 0.0))


def servo_envelope(c, step: P.ServoAxis) -> None:
    lim = c.env.get("rate")
    if lim is not None and abs(step.rate) > lim:
        c.limit("E204", "servo rate", abs(step.rate), "angular_rate", "rate")


__all__ = ["SENSE_AXIS", "build_servo", "crossings_timing", "predicted_rate", "record_crossings",
           "servo_envelope", "servo_geometry", "servo_timing"]
