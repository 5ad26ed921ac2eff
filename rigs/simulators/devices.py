"""Device models behind the line-protocol simulators: modes, interlocks, error queues.

A device model receives dialect *verbs* with their parsed arguments (device units), keeps
the controller state a real unit has (mode, interlocks, error queue, acquisition state),
drives its :class:`~rigs.simulators.physics.PhysicsHost` in SI and answers reply fields in
device units. Refusals raise :class:`SimError`; the server turns them into the dialect's
NAK and/or an error-queue entry.
"""

from __future__ import annotations

import collections
import re
import threading
from typing import Any

from rigs.dialects import DialectSpec
from rigs.dialects.units import from_si, to_si
from rigs.simulators.faults import Faults
from rigs.simulators.physics import PhysicsHost


class SimError(Exception):
    def __init__(self, kind: str, text: str | None = None) -> None:
        super().__init__(kind if text is None else f"{kind}: {text}")
        self.kind, self.text = kind, text


class LineDevice:
    """Base: identity, the error queue, unit helpers, verb dispatch to ``do_<verb>``."""

    def __init__(self, dialect: DialectSpec, host: PhysicsHost, faults: Faults) -> None:
        self.d, self.host, self.faults = dialect, host, faults
        self.errors: collections.deque[tuple[str, str]] = collections.deque(maxlen=20)
        self.lock = threading.RLock()
        self._modes_rev = {v.lower(): k for k, v in dialect.modes.items()}

    # -------------------------------------------------------------- helpers
    def si(self, verb: str, args: dict[str, str]) -> float:
        return to_si(float(args["value"]), self.d.commands[verb].unit)

    def dev(self, verb: str, value_si: float) -> float:
        return from_si(value_si, self.d.commands[verb].unit)

    def mode_name(self, word: str) -> str:
        return self._modes_rev.get(word.strip().lower(), word.strip().lower())

    def push_error(self, kind: str, text: str | None = None) -> tuple[str, str]:
        e = self.d.errors
        code = e.sim_codes.get(kind, kind)
        entry = (code, text or e.codes.get(code, code))
        self.errors.append(entry)
        return entry

    def error_fields(self) -> dict[str, Any]:
        if self.errors:
            code, text = self.errors.popleft()
        else:
            code = self.ok_code()
            text = self.d.errors.codes.get(code, "No error")
        return {"code": code, "text": text}

    def ok_code(self) -> str:
        e = self.d.errors
        if "sim_ok" in self.d.options:
            return str(self.d.options["sim_ok"])
        return next((c for c in e.codes if re.search(e.no_error, c)), "0")

    def identity_text(self) -> str:
        i = self.d.identity
        return ",".join(i.get(k, "") for k in ("vendor", "model", "serial", "firmware"))

    # -------------------------------------------------------------- dispatch
    def handle(self, verb: str, args: dict[str, str], is_query: bool) -> dict[str, Any] | None:
        with self.lock:
            if verb == "__errors__":
                return self.error_fields()
            if verb == "identify":
                return {"value": self.identity_text()}
            if not is_query and (err := self.faults.take_error()) is not None:
                raise SimError(*err)
            fn = getattr(self, f"do_{verb}", None)
            return fn(args) if fn is not None else None


class TableDevice(LineDevice):
    """Rate/position table controller: interlock chain, modes, demands refused when unsafe.

    A multi-axis controller has one physics host per axis (``hosts``); the ``{axis}`` field of a
    command picks it (dialect axis ``first_axis`` is ``hosts[0]``). Modes and interlock chains
    are per axis; an e-stop (``trip_interlock``) opens them all.
    """

    def __init__(self, dialect: DialectSpec, host: PhysicsHost, faults: Faults,
                 hosts: list[PhysicsHost] | None = None, first_axis: int = 1) -> None:
        super().__init__(dialect, host, faults)
        self.hosts = list(hosts) if hosts else [host]
        self.first_axis = int(first_axis)
        self.has_interlocks = "interlock_close" in dialect.commands
        self.has_modes = bool(dialect.modes) and "set_mode" in dialect.commands
        self.axis_closed = [not self.has_interlocks] * len(self.hosts)
        self.modes = ["off"] * len(self.hosts)
        faults.on_change.append(self._on_fault)

    @property
    def mode(self) -> str:
        return self.modes[0]

    @property
    def closed(self) -> bool:
        """Every axis's interlock chain closed."""
        return all(self.axis_closed)

    def _k(self, a: dict) -> int:
        """Index of the axis a command addresses (the first when it names none)."""
        if "axis" not in a:
            return 0
        k = int(a["axis"]) - self.first_axis
        if not 0 <= k < len(self.hosts):
            raise SimError("range", f"no axis {a['axis']}")
        return k

    def _off(self, k: int) -> None:
        self.modes[k] = "off"
        self.hosts[k].command("mode", "off")

    def _on_fault(self, faults: Faults) -> None:
        if faults.interlock_tripped:            # e-stop: mode off, interlocks open
            with self.lock:
                for k in range(len(self.hosts)):
                    self.axis_closed[k] = False
                    self._off(k)
        elif not self.has_interlocks:
            self.axis_closed = [True] * len(self.hosts)

    def _armed(self, k: int = 0) -> None:
        if self.faults.interlock_tripped or not self.axis_closed[k]:
            raise SimError("interlock")

    def do_lockout(self, a: dict) -> None: ...
    def do_interlock_reset(self, a: dict) -> None: ...

    def do_interlock_open(self, a: dict) -> None:
        k = self._k(a)
        self.axis_closed[k] = False
        self._off(k)

    def do_interlock_close(self, a: dict) -> None:
        if self.faults.interlock_tripped:
            raise SimError("interlock")
        self.axis_closed[self._k(a)] = True

    def do_set_mode(self, a: dict) -> None:
        k = self._k(a)
        mode = self.mode_name(a["mode"])
        if mode != "off":
            self._armed(k)
        self.modes[k] = mode
        self.hosts[k].command("mode", mode)

    def _need(self, mode: str, k: int) -> None:
        self._armed(k)
        if not self.has_modes:
            if self.modes[k] != mode:
                self.modes[k] = mode
                self.hosts[k].command("mode", mode)
        elif self.modes[k] != mode:
            raise SimError("mode")

    def do_move_to(self, a: dict) -> None:
        k = self._k(a)
        self._need("position", k)
        self.hosts[k].command("target_angle", self.si("move_to", a))

    def do_set_rate(self, a: dict) -> None:
        k = self._k(a)
        self._need("rate", k)
        self.hosts[k].command("target_rate", self.si("set_rate", a))

    def do_set_accel(self, a: dict) -> None:
        k = self._k(a)
        if float(a["value"]) <= 0:
            raise SimError("range")
        self.hosts[k].command("accel_limit", self.si("set_accel", a))

    def do_stop(self, a: dict) -> None:
        k = self._k(a)
        self.hosts[k].command("stop", 1)
        if not self.has_modes:
            self.modes[k] = "rate"

    def do_servo_on(self, a: dict) -> None:
        self._armed(self._k(a))

    def do_read_angle(self, a: dict) -> dict:
        return {"value": self.dev("read_angle", self.hosts[self._k(a)].read("angle"))}

    def do_read_rate(self, a: dict) -> dict:
        return {"value": self.dev("read_rate", self.hosts[self._k(a)].read("rate"))}

    def do_read_accel(self, a: dict) -> dict:
        return {"value": self.dev("read_accel", self.hosts[self._k(a)].read("accel"))}

    def do_interlock_status(self, a: dict) -> dict:
        k = self._k(a)
        return {"value": int(self.axis_closed[k] and not self.faults.interlock_tripped)}

    def do_in_position(self, a: dict) -> dict:
        return {"value": int(self.hosts[self._k(a)].read("in_position"))}


class ChamberDevice(LineDevice):
    """ASCII chamber controller (Espec, Thermotron, F4T SCPI)."""

    def __init__(self, dialect: DialectSpec, host: PhysicsHost, faults: Faults) -> None:
        super().__init__(dialect, host, faults)
        self.mode = "standby"
        self.status_word = dialect.errors.query is not None and \
            not dialect.errors.query.sends[0].upper().startswith(("SYST", ":SYST"))

    def _unsafe(self) -> None:
        if self.faults.interlock_tripped and self.d.errors.nak:
            raise SimError("interlock")

    def _t(self, verb: str, name: str) -> float:
        return self.dev(verb, self.host.read(name))

    def error_fields(self) -> dict[str, Any]:
        if self.status_word and self.faults.interlock_tripped and "interlock" in self.d.errors.sim_codes:
            code = self.d.errors.sim_codes["interlock"]
            return {"code": code, "text": self.d.errors.codes.get(code, "interlock")}
        return super().error_fields()

    def do_set_temperature(self, a: dict) -> dict:
        self._unsafe()
        lo, hi = self.d.options.get("low_alarm_degC", -100.0), self.d.options.get("high_alarm_degC", 200.0)
        if not lo <= to_si(float(a["value"]), "degC") - 273.15 <= hi:
            raise SimError("range")
        self.host.command("setpoint", self.si("set_temperature", a))
        return {"value": float(a["value"])}

    def do_set_ramp(self, a: dict) -> None:
        if "value" in a:
            self.host.command("ramp", self.si("set_ramp", a))

    def do_ramp_off(self, a: dict) -> None:
        self.host.command("ramp", 0.0)

    def _run(self, on: bool) -> None:
        if on:
            self._unsafe()
        self.mode = "run" if on else "standby"
        self.host.command("run", int(on))

    def do_run(self, a: dict) -> None:
        self._run(True)

    def do_stop(self, a: dict) -> None:
        self._run(False)

    def do_hold(self, a: dict) -> None: ...

    def do_set_mode(self, a: dict) -> dict:
        mode = self.mode_name(a["mode"])
        self._run(mode == "run")
        self.mode = mode
        return {"mode": a["mode"]}

    def do_read_mode(self, a: dict) -> dict:
        return {"value": self.d.modes.get(self.mode, self.mode.upper())}

    def do_read_temperature(self, a: dict) -> dict:
        unit = self.d.commands["read_temperature"].unit
        opt = self.d.options
        return {"value": self._t("read_temperature", "air_temperature"),
                "setpoint": self._t("read_temperature", "setpoint"),
                "high": opt.get("high_alarm_degC", 200.0) if unit == "degC" else 0.0,
                "low": opt.get("low_alarm_degC", -100.0) if unit == "degC" else 0.0}

    def do_read_out_temperature(self, a: dict) -> dict:
        return {"value": self._t("read_out_temperature", "out_temperature")}

    def do_read_setpoint(self, a: dict) -> dict:
        return {"value": self._t("read_setpoint", "setpoint")}

    def do_alarms(self, a: dict) -> dict:
        return {"value": 1 if self.faults.interlock_tripped else 0}


class DmmDevice(LineDevice):
    """Keysight-style timed acquisition: arm (INIT), trigger (*TRG/IMM), FETC? waits."""

    def __init__(self, dialect: DialectSpec, host: PhysicsHost, faults: Faults) -> None:
        super().__init__(dialect, host, faults)
        self.range, self.trig_source, self.samp_source = 10.0, "immediate", "immediate"
        self.count, self.dt = 1, 0.02
        self.armed = False
        self._done = threading.Event()
        self._data: list[float] = []
        self._done.set()

    def do_reset(self, a: dict) -> None:
        self.__init__(self.d, self.host, self.faults)  # type: ignore[misc]

    def do_configure_dc(self, a: dict) -> None:
        if "value" in a:
            if not 0 < float(a["value"]) <= 1000:
                raise SimError("range")
            self.range = float(a["value"])

    def do_trigger_source(self, a: dict) -> None:
        self.trig_source = self.mode_name(a["mode"])

    def do_sample_source(self, a: dict) -> None:
        self.samp_source = self.mode_name(a["mode"])

    def do_sample_timer(self, a: dict) -> None:
        dt = self.si("sample_timer", a)
        if not 1e-6 <= dt <= 3600:
            raise SimError("range")
        self.dt = dt

    def do_sample_count(self, a: dict) -> None:
        n = int(float(a["n"]))
        if not 1 <= n <= 1_000_000:
            raise SimError("range")
        self.count = n

    def do_init(self, a: dict) -> None:
        self.armed = True
        self._done.clear()
        if self.trig_source == "immediate":
            self._start()

    def do_trigger(self, a: dict) -> None:
        if not self.armed or self.trig_source != "bus":
            raise SimError("mode")
        self._start()

    def do_abort(self, a: dict) -> None:
        self.armed = False
        self._done.set()

    def _start(self) -> None:
        self.armed = False
        t0 = self.host.clock.now()
        threading.Thread(target=self._sample, args=(t0,), daemon=True).start()

    def _sample(self, t0: float) -> None:
        data, clock = [], self.host.clock
        exact = getattr(self.host.physics, "read_at", None)
        for k in range(self.count):
            t = t0 + k * self.dt
            clock.sleep(t - clock.now())
            data.append(exact("voltage", t) if exact else self.host.read("voltage"))
        self._data = data
        self._done.set()

    def do_fetch(self, a: dict) -> dict:
        if self._done.is_set() and not self._data:
            raise SimError("mode")
        self.lock.release()                      # let *TRG/ABOR through while waiting
        try:
            self._done.wait()
        finally:
            self.lock.acquire()
        clip = 1.2 * self.range
        return {"value": ",".join(f"{max(-clip, min(clip, v)):+.9E}" for v in self._data)}

    def do_read(self, a: dict) -> dict:
        return {"value": f"{self.host.read('voltage'):+.9E}"}

    def do_opc(self, a: dict) -> dict:
        return {"value": 1}
