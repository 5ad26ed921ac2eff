"""Envelope check of every commanded value against the bound device (E204–E209)."""

from __future__ import annotations

import math

from .. import plan as P
from ..rigfile import Device, RigFile
from ..source import Span
from ..units import display


class EnvelopeChecker:
    """Compares steps with ``[devices.X.envelope]``; messages name the limit and the rig line."""

    def __init__(self, rig: RigFile, bindings: dict[str, tuple]) -> None:
        self.rig = rig
        self.bindings = bindings

    def _device(self, role: str) -> tuple[str, Device] | None:
        b = self.bindings.get(role)
        if b is None:
            return None
        return b[1], self.rig.devices[b[1]]

    def _limit(self, sink, code: str, what: str, value: float, dim: str, limit: float, key: str,
               role: str, dev_id: str, span: Span, kind: str = "limit") -> None:
        where = self.rig.where("devices", dev_id, key)
        sink.error(code, f"{what} {display(value, dim)} exceeds the {kind} {display(limit, dim)} "
                         f"of role '{role}' (device '{dev_id}' in {where})", span)

    def _range(self, sink, code: str, what: str, value: float, dim: str, rng, key: str, role: str,
               dev_id: str, span: Span) -> None:
        lo, hi = rng
        if not (lo - 1e-12 <= value <= hi + 1e-12):
            where = self.rig.where("devices", dev_id, key)
            sink.error(code, f"{what} {display(value, dim)} is outside the range "
                             f"[{display(lo, dim)}, {display(hi, dim)}] of role '{role}' "
                             f"(device '{dev_id}' in {where})", span)

    def check(self, step: P._Step, whole: Span, sink, spans: dict | None = None) -> None:
        """Check one step; ``spans`` maps operand names to their spans for the caret."""
        spans = spans or {}
        role = getattr(step, "role", None)
        if role is None:
            return
        found = self._device(role)
        if found is None:
            return
        dev_id, dev = found
        env = dev.envelope
        if isinstance(step, P.MoveAxis):
            if "angle" in env:
                self._range(sink, "E205", "angle", step.angle, "angle", env["angle"], "angle",
                            role, dev_id, spans.get("angle", whole))
            if step.rate is not None and "rate" in env and abs(step.rate) > env["rate"] + 1e-15:
                self._limit(sink, "E204", "rate", abs(step.rate), "angular_rate", env["rate"],
                            "rate", role, dev_id, spans.get("rate", whole), "rate limit")
        elif isinstance(step, P.SetRate):
            if "rate" in env and abs(step.rate) > env["rate"] + 1e-15:
                self._limit(sink, "E204", "rate", abs(step.rate), "angular_rate", env["rate"],
                            "rate", role, dev_id, spans.get("rate", whole), "rate limit")
        elif isinstance(step, P.Spin):
            span = whole
            if "acceleration" in env and "radius" in env:
                a = step.rate ** 2 * env["radius"]
                if a > env["acceleration"] + 1e-9:
                    self._limit(sink, "E206", "centripetal acceleration", a, "acceleration",
                                env["acceleration"], "acceleration", role, dev_id, span)
            if "rate" in env and abs(step.rate) > env["rate"]:
                self._limit(sink, "E204", "rate", abs(step.rate), "angular_rate", env["rate"],
                            "rate", role, dev_id, span, "rate limit")
        elif isinstance(step, P.SetTemperature):
            if "temperature" in env:
                self._range(sink, "E207", "temperature", step.setpoint, "temperature",
                            env["temperature"], "temperature", role, dev_id,
                            spans.get("setpoint", whole))
            if step.ramp is not None and "ramp" in env and step.ramp > env["ramp"] + 1e-15:
                self._limit(sink, "E208", "ramp", step.ramp, "temperature_rate", env["ramp"],
                            "ramp", role, dev_id, spans.get("ramp", whole), "ramp limit")
        elif isinstance(step, P.Excite):
            self._excite(step, env, role, dev_id, whole, sink)

    def _excite(self, step: P.Excite, env, role: str, dev_id: str, span: Span, sink) -> None:
        p = step.params
        for key in ("frequency", "f_start", "f_stop"):
            f = p.get(key)
            if isinstance(f, float) and "frequency" in env:
                self._range(sink, "E209", "frequency", f, "frequency", env["frequency"],
                            "frequency", role, dev_id, span)
        amp = p.get("amplitude")
        if isinstance(amp, float) and "acceleration" in env:
            peak = amp * (math.sqrt(2) if p.get("qualifier") == "rms" else 1.0)
            peak = peak / 2 if p.get("qualifier") == "pkpk" else peak
            if peak > env["acceleration"] + 1e-9:
                self._limit(sink, "E209", "acceleration amplitude", peak, "acceleration",
                            env["acceleration"], "acceleration", role, dev_id, span)
        peak = p.get("peak")
        if isinstance(peak, float) and "acceleration" in env and peak > env["acceleration"]:
            self._limit(sink, "E209", "shock peak", peak, "acceleration", env["acceleration"],
                        "acceleration", role, dev_id, span)
        fld = p.get("field")
        if isinstance(fld, float) and "field" in env and abs(fld) > env["field"]:
            self._limit(sink, "E209", "field", abs(fld), "magnetic_field", env["field"], "field",
                        role, dev_id, span)
        lvl = p.get("level")
        if isinstance(lvl, float) and "level" in env and lvl > env["level"]:
            self._limit(sink, "E209", "sound level", lvl, "sound_level", env["level"], "level",
                        role, dev_id, span)
