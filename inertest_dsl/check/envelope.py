"""Envelope check of every commanded value against the bound device (E204–E209).

:class:`EnvelopeChecker` finds the device bound to a step's role and hands an
:class:`EnvelopeCheck` to the step's envelope rule (one function per verb below, chosen by the
command table); a rule names the envelope key it compares with and the operand the caret marks.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from .. import catalogue as C
from .. import plan as P
from ..rigfile import RigFile
from ..source import Span
from ..units import display
from . import envelope_load, envelope_vib
from .roles import Binding


#: single-axis DUT kinds whose rate range limits the rate about their input axis only (a floated
#: gyro on a centrifuge arm turns about its output axis at the arm rate by design)
INPUT_AXIS = {"floated_gyro": "omega_y"}


@dataclass
class EnvelopeCheck:
    """One step against one device envelope: what a rule needs to report a violation."""

    rig: RigFile
    sink: object
    role: str
    device_id: str
    env: dict
    whole: Span
    spans: dict
    params: dict | None = None  # the device's rig-file parameters (model start values)
    driver: dict | None = None  # the device's driver binding (drivers' own limits), if any
    vibration: list | None = None  # excitations on during a record (envelope_load.Vibration)
    poses: object = None  # () -> (f^b, C_b^l) samples of the record window, or None
    reported: bool = False  # a record's E235 was reported

    def span(self, operand: str | None) -> Span:
        return self.spans.get(operand, self.whole) if operand else self.whole

    def where(self, key: str) -> str:
        return self.rig.where("devices", self.device_id, key)

    def limit(self, code: str, what: str, value: float, dim: str, key: str,
              operand: str | None = None, kind: str = "limit") -> None:
        """Report ``value`` above the envelope maximum ``key`` (the caller compared)."""
        self.sink.error(code, f"{what} {display(value, dim)} exceeds the {kind} "
                              f"{display(self.env[key], dim)} of role '{self.role}' (device "
                              f"'{self.device_id}' in {self.where(key)})", self.span(operand))

    def range(self, code: str, what: str, value: float, dim: str, key: str,
              operand: str | None = None) -> None:
        """Report ``value`` outside the envelope range ``key``."""
        lo, hi = self.env[key]
        if not (lo - 1e-12 <= value <= hi + 1e-12):
            self.sink.error(code, f"{what} {display(value, dim)} is outside the range "
                                  f"[{display(lo, dim)}, {display(hi, dim)}] of role "
                                  f"'{self.role}' (device '{self.device_id}' in "
                                  f"{self.where(key)})", self.span(operand))


class EnvelopeChecker:
    """Compares steps with ``[devices.X.envelope]``; messages name the limit and the rig line."""

    def __init__(self, rig: RigFile, bindings: dict[str, Binding], elab=None) -> None:
        self.rig = rig
        self.bindings = bindings
        self.elab = elab  # the elaborator: the time line and the DUT's pose (loads under E235)
        self.loads = envelope_load.LoadTracker()

    def check(self, step: P._Step, rule, whole: Span, sink, spans: dict | None = None) -> None:
        """Check one step with its envelope ``rule``; ``spans`` maps operands to their spans."""
        b = self.bindings.get(getattr(step, "role", None))  # type: ignore[arg-type]
        if b is None:
            return
        t = self.elab.timing.t if self.elab is not None else 0.0
        if isinstance(step, P.Excite) and self.elab is not None:
            par = bool(self.elab.parallel_depth)
            self.loads.excite(step, None if b.placeholder else b.device, t, par)
            self.loads.recheck(step.role, par)
        env = b.device.envelope
        if not env:
            return
        drv = b.device.driver.model_dump(exclude_none=True) if b.device.driver else None
        c = EnvelopeCheck(self.rig, sink, b.role, b.device_id, env, whole, spans or {},
                          dict(b.device.parameters), drv)
        if isinstance(step, P.Record) and self.elab is not None and env.get("input_range"):
            c.vibration = self.loads.during(t, t + step.seconds)
            if not c.vibration and not self.elab.parallel_depth:
                rule(c, step)
                return
            poses = envelope_load.record_poses(self.elab, step.seconds)
            c.poses = lambda: poses
            rule(c, step)
            if self.elab.parallel_depth and not c.reported and step.nominal \
                    and step.tags.get("over_range") != "confirmed":
                # a later branch of the block may excite during this record
                self.loads.pending.append((c, t, t + step.seconds))
            return
        rule(c, step)


G0 = 9.80665
CAPACITY = re.compile(r"^\s*(\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)\s*(?:g\s*[*· ]\s*kg|kg\s*[*· ]\s*g)\s*$")


def payload_rating(driver: dict | None) -> tuple[float, float] | None:
    """(payload kg, capacity kg·m/s²) of a centrifuge's driver binding (``payload = "2 kg"``,
    ``capacity = "150 g*kg"``), or None when it declares none or cannot be read (the driver
    reports a malformed binding when it opens)."""
    if not driver or "payload" not in driver or "capacity" not in driver:
        return None
    from ..units import split_quantity, to_si

    q = split_quantity(str(driver["payload"]))
    m = CAPACITY.match(str(driver["capacity"]))
    try:
        payload = float(to_si(q[0], q[1])) if q is not None else float("nan")
    except Exception:  # noqa: BLE001 - not a mass: the driver says so in one line
        return None
    if m is None or not payload > 0:
        return None
    return payload, float(m.group(1)) * G0


# ---------------------------------------------------------------- rules, one per verb

def move(c: EnvelopeCheck, step: P.MoveAxis) -> None:
    env = c.env
    if "angle" in env:
        c.range("E205", "angle", step.angle, "angle", "angle", "angle")
    if step.rate is not None and "rate" in env and abs(step.rate) > env["rate"] + 1e-15:
        c.limit("E204", "rate", abs(step.rate), "angular_rate", "rate", "rate", "rate limit")


def rate(c: EnvelopeCheck, step: P.SetRate) -> None:
    if "rate" in c.env and abs(step.rate) > c.env["rate"] + 1e-15:
        c.limit("E204", "rate", abs(step.rate), "angular_rate", "rate", "rate", "rate limit")


def spin(c: EnvelopeCheck, step: P.Spin) -> None:
    env = c.env
    if "acceleration" in env and "radius" in env:
        a = step.rate ** 2 * env["radius"]
        if a > env["acceleration"] + 1e-9:
            c.limit("E206", "centripetal acceleration", a, "acceleration", "acceleration")
    rating = payload_rating(c.driver)
    if rating is not None and "radius" in env:
        a = step.rate ** 2 * env["radius"]
        payload, capacity = rating
        if a > capacity / payload * (1 + 1e-9):
            c.sink.error("E320", f"centripetal acceleration {display(a, 'acceleration')} exceeds "
                                 f"the arm's capacity {capacity / G0:g} g*kg with the "
                                 f"{payload:g} kg payload ({display(capacity / payload, 'acceleration')}) "
                                 f"of role '{c.role}' (device '{c.device_id}' in "
                                 f"{c.where('driver')})", c.span(None))
    if "rate" in env and abs(step.rate) > env["rate"]:
        c.limit("E204", "rate", abs(step.rate), "angular_rate", "rate", None, "rate limit")


def temperature(c: EnvelopeCheck, step: P.SetTemperature) -> None:
    env = c.env
    if "temperature" in env:
        c.range("E207", "temperature", step.setpoint, "temperature", "temperature", "setpoint")
    if step.ramp is not None and "ramp" in env and step.ramp > env["ramp"] + 1e-15:
        c.limit("E208", "ramp", step.ramp, "temperature_rate", "ramp", "ramp", "ramp limit")


def excite(c: EnvelopeCheck, step: P.Excite) -> None:
    """Shaker, coil and acoustic commands: each parameter against its envelope key."""
    env, p = c.env, step.params
    for key in ("frequency", "f_start", "f_stop"):
        f = p.get(key)
        if isinstance(f, float) and "frequency" in env:
            c.range("E209", "frequency", f, "frequency", "frequency")
    amp = p.get("amplitude")
    if isinstance(amp, float) and "acceleration" in env:
        peak = amp * (math.sqrt(2) if p.get("qualifier") == "rms" else 1.0)
        peak = peak / 2 if p.get("qualifier") == "pkpk" else peak
        if peak > env["acceleration"] + 1e-9:
            c.limit("E209", "acceleration amplitude", peak, "acceleration", "acceleration")
    peak = p.get("peak")
    if isinstance(peak, float) and "acceleration" in env and peak > env["acceleration"]:
        c.limit("E209", "shock peak", peak, "acceleration", "acceleration")
    fld = p.get("field")
    if isinstance(fld, float) and "field" in env and abs(fld) > env["field"]:
        c.limit("E209", "field", abs(fld), "magnetic_field", "field")
    lvl = p.get("level")
    if isinstance(lvl, float) and "level" in env and lvl > env["level"]:
        c.limit("E209", "sound level", lvl, "sound_level", "level")
    if isinstance(fld, float) and "current" in env:
        _coil_current(c, fld)
    volt = p.get("voltage")
    if isinstance(volt, float) and "voltage" in env:
        c.range("E209", "supply voltage", volt, "voltage", "voltage", "voltage")
    if step.kind in ("sine", "sweep", "random", "shock"):
        envelope_vib.shaker(c, step)


def _coil_current(c: EnvelopeCheck, field: float) -> None:
    """A field held fixed in body axes may fall on any coil pair as the DUT turns: the current
    of the weakest pair (smallest coil constant) is what the field may need."""
    consts = [float(v) for k, v in (c.params or {}).items()
              if k.startswith("par_coil_constant_") and "error" not in k
              and isinstance(v, (int, float)) and not isinstance(v, bool) and float(v) > 0]
    if not consts:
        return
    current = abs(field) / min(consts)
    if current > c.env["current"] * (1 + 1e-9):
        c.sink.error("E209", f"field {display(abs(field), 'magnetic_field')} needs a coil "
                             f"current of {display(current, 'current')} on the weakest pair, "
                             f"above the limit {display(c.env['current'], 'current')} of role "
                             f"'{c.role}' (device '{c.device_id}' in {c.where('current')})",
                     c.span("field"))


def record(c: EnvelopeCheck, step: P.Record) -> None:
    """The DUT's own envelope: what it sees while it records, and a usable sample rate."""
    env = c.env
    for key in ("sample_rate", "input_range", "rate_range"):
        v = env.get(key)
        if v is not None and not v > 0:
            dim = C.ENVELOPE_KEYS[key].dimension
            c.sink.error("E236", f"role '{c.role}' records from device '{c.device_id}', whose "
                                 f"{key} {display(v, dim)} ({c.where(key)}) must be positive",
                         c.whole)
    n = step.nominal
    if not n:
        return
    lim = env.get("input_range")
    if lim and lim > 0 and step.tags.get("over_range") != "confirmed":
        # an over-range step (tag over_range: "confirmed", after a confirm) exceeds it by design
        f = max(abs(n.get("f_x", 0.0)), abs(n.get("f_y", 0.0)), abs(n.get("f_z", 0.0)))
        if f > lim * (1 + 1e-9):
            c.limit("E235", "the DUT's specific force", f, "acceleration", "input_range",
                    None, "input range")
            c.reported = True
        elif c.vibration:
            c.reported = envelope_load.check_record(c, c.vibration, c.poses())
    lim = env.get("rate_range")
    if lim and lim > 0:
        dev = c.rig.devices.get(c.device_id)
        axis = INPUT_AXIS.get(dev.kind) if dev is not None else None
        w = abs(n.get(axis, 0.0)) if axis else max(
            abs(n.get("omega_x", 0.0)), abs(n.get("omega_y", 0.0)), abs(n.get("omega_z", 0.0)))
        if w > lim * (1 + 1e-9):
            what = "the DUT's rate about its input axis" if axis else "the DUT's angular rate"
            c.limit("E235", what, w, "angular_rate", "rate_range", None, "rate range")


__all__ = ["EnvelopeCheck", "EnvelopeChecker", "excite", "move", "rate", "record", "spin",
           "temperature"]
