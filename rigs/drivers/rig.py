"""DriverRig: the rig file's driver-bound devices behind the executor's capability protocols.

The same executor and plan run here as on the FMU rig. What this rig adds for real equipment:

* the wall clock (optionally time-scaled to match an accelerated simulator);
* a **safety monitor** that polls interlocks, alarm/error queues and the envelope while the
  method waits, and raises before anything else is commanded;
* a **safe state** in catalogue order (exciters, positioners, chambers): every
  device is attempted whatever an earlier one raised, every failure is put in the transaction
  trace, then one :class:`RigError` names them all;
* table angles and rates, and the DUT temperature, measured around every acquisition, so the
  executor can compute the regressors from measured kinematics;
* one merged **transaction trace** of every command and reply, for the run record.

:func:`open_rig` is the ``inertest.rigs`` factory named ``drivers``.
"""

from __future__ import annotations

import math
import time
import tomllib
from typing import Any, Callable, Mapping

import numpy as np

from inertest_dsl import catalogue
from inertest_dsl import kinematics as K
from inertest_dsl.errors import CapabilityError, ConfigError, InertestError, RigError
from inertest_dsl.rigfile import POSITIONER_KINDS, RigFile

from . import make_driver
from .clock import WallClock
from .rig_roles import ChamberRole, ChannelRole, ExciterRole, PositionerRole, TrackedRole

MONITOR_PERIOD = 1.0  # device seconds between safety polls during waits
# channel names of the method (``accel_x``) -> names of a driver's stream (``acc_x``)
STREAM_ALIASES = {f"accel_{a}": f"acc_{a}" for a in "xyz"} | {f"gyro_{a}": f"gyr_{a}" for a in "xyz"}


class DriverRig:
    """Devices with a ``driver`` binding, built from the rig file (or simulator resources)."""

    def __init__(self, rig: RigFile, *, resources: Mapping[str, str] | None = None,
                 time_scale: float = 1.0, monitor_period: float = MONITOR_PERIOD,
                 on_mount: Callable[[str, np.ndarray], None] | None = None,
                 driver_options: Mapping[str, Mapping[str, Any]] | None = None,
                 simulated: bool = False, devices: Any = None) -> None:
        self.rigfile = rig
        self.simulated = bool(simulated)  # True when bound to the loopback lab's simulators
        self.truth: dict[str, dict[str, Any]] = {}  # real equipment hides nothing to compare
        self.events: list[dict[str, Any]] = []  # rig-level entries of the transaction trace
        self._merged: list[dict[str, Any]] = []  # the transaction trace collected so far
        self._trace_seen: dict[tuple[str, int], int] = {}  # entries read per driver trace
        self._events_seen = 0
        self._holders: list[tuple[tuple[str, int], Any]] | None = None
        self.drivers: dict[str, Any] = {}
        self.tripped: str | None = None
        self.on_mount = on_mount
        self.clock = _MonitoredClock(self, WallClock(time_scale), monitor_period)
        raw = tomllib.loads(rig.text).get("devices", {}) if rig.text else {}
        self.kinds: dict[str, str] = {}
        self.setpoints: dict[str, float] = {}
        try:
            for dev_id, dev in rig.devices.items():
                if devices is not None and dev_id not in devices:
                    continue  # the run's plan does not bind it: not connected, not commanded
                if dev.driver is None:
                    if dev.fmu is None:
                        continue
                    raise ConfigError(f"{rig.path}: devices.{dev_id}: this device is bound to an "
                                      "FMU; a driver rig needs a driver binding for every device")
                table = dict(raw.get(dev_id, {}))
                drv = make_driver(table, resource=(resources or {}).get(dev_id), device_id=dev_id,
                                  source=rig.path, clock=self.clock.inner, time_scale=time_scale,
                                  **dict((driver_options or {}).get(dev_id, {})))
                self.drivers[dev_id] = drv
                for opener in ("connect", "open"):
                    if hasattr(drv, opener):
                        getattr(drv, opener)()
                        break
                if hasattr(drv, "enable"):
                    drv.enable()  # the dialect's startup sequence; checks the interlocks
                self.kinds[dev_id] = dev.kind
        except BaseException:
            self.close()
            raise
        self.roles = {r: t.split(".", 1) for r, t in rig.roles.items()}
        self.guards: dict[str, tuple[float, float]] = {}  # chamber -> (target K, band K)
        self.mount_device: str | None = None   # where the DUT is mounted, and how
        self.C_b_p = np.eye(3)

    # ------------------------------------------------------------ shared time (parallel blocks)
    time_kind = "wall"

    def share_time(self, share: Any) -> None:
        """While a parallel block runs, a branch's waits let the other branches go on."""
        self.clock.inner.share = share

    def pass_time(self, dt: float, h_max: float) -> None:
        self.clock.wait(dt)

    def guard_temperature(self, role: str, target: float, band: float) -> None:
        """After a soak: the chamber must stay within ``band`` of ``target`` (CND-31 abort)."""
        target_dev = self.roles.get(role)
        if target_dev:
            self.guards[target_dev[0]] = (target, band)

    # ------------------------------------------------------------ Rig protocol
    def device(self, role: str) -> Any:
        target = self.roles.get(role)
        if target is None or target[0] not in self.drivers:
            raise RigError(f"role '{role}' has no driver-bound device in {self.rigfile.path}",
                           rig="driver", command="device")
        drv = self.drivers[target[0]]
        if hasattr(drv, "acquire"):
            declared = list(self.rigfile.devices[target[0]].channels)
            native = list(drv.channels())
            aliases = dict(STREAM_ALIASES)
            if declared and len(declared) == len(native) and not set(declared) & set(native):
                aliases.update(zip(declared, native))  # rig file names the driver's channels
            return ChannelRole(self, target[0], drv, target[1] if len(target) > 1 else None,
                               aliases)
        if self.kinds[target[0]] in POSITIONER_KINDS or self._arm(target[0]):
            return PositionerRole(self, target[0], drv)
        if hasattr(drv, "excite"):
            return ExciterRole(self, target[0], drv)
        if hasattr(drv, "set_temperature"):
            return ChamberRole(self, target[0], drv)
        if hasattr(drv, "excite"):
            return ExciterRole(self, target[0], drv)
        return TrackedRole(self, target[0], drv)

    def ambient(self) -> dict[str, float]:
        """No laboratory sensors on the driver path yet: nothing measured, nothing claimed."""
        return {}

    def mount(self, fixture_role: str, C_b_p: np.ndarray) -> None:
        """A remount is an operator action: the executor already asked and logged it.

        ``on_mount`` lets a virtual lab's simulated operator move the model accordingly.
        """
        target = self.roles.get(fixture_role)
        self.mount_device = target[0] if target else None
        self.C_b_p = np.asarray(C_b_p, dtype=float).reshape(3, 3)
        if self.on_mount is not None:
            self.on_mount(fixture_role, C_b_p)
        self.follow_fields()

    def body_attitude(self) -> np.ndarray:
        """C_b^l of the DUT from the mount and the demanded (else measured) positioner angles:
        what a field held in body axes is solved with."""
        dev_id = self.mount_device
        drv = self.drivers.get(dev_id or "")
        if drv is None or self.kinds[dev_id] not in POSITIONER_KINDS or not hasattr(drv, "angle"):
            return self.C_b_p
        dev = self.rigfile.devices[dev_id]
        n = getattr(drv, "axes", 1)
        targets = getattr(drv, "targets", {})
        angles = [targets.get(k) if targets.get(k) is not None else drv.angle(k)
                  for k in range(n)]
        return K.chain(K.default_chain(dev.axes, dev.axis_vector()), angles, self.C_b_p)

    def follow_fields(self) -> None:
        """After a move or a remount, every coil driver with a field re-solves its currents."""
        for drv in self.drivers.values():
            if getattr(drv, "B_body", None) is not None and hasattr(drv, "follow"):
                drv.follow(self.body_attitude())

    def safe_state(self) -> None:
        """Exciters first, then positioners, then chambers.

        Every device is attempted even when an earlier one fails, whatever it raises (pyvisa-py
        raises bare ``Exception``); each failure becomes a ``safe_state`` entry of
        :meth:`transactions`; then one ``RigError`` lists them all (``status="incomplete"``).
        """
        order = catalogue.safe_state_order(self.kinds)
        errors: list[str] = []
        for dev_id in order:
            t0 = time.monotonic()
            failures = self._make_safe(dev_id, self.drivers[dev_id])
            self.events.append({"device": dev_id, "t_start": t0, "t_end": time.monotonic(),
                                "kind": "safe_state", "command": "safe_state",
                                "reply": "failed" if failures else "safe", "attempt": 0,
                                "error": "; ".join(failures) or None})
            errors += [f"{dev_id}: {f}" for f in failures]
        if errors:
            raise RigError("safe state incomplete: " + "; ".join(errors), rig="driver",
                           command="safe_state", status="incomplete")

    def _make_safe(self, dev_id: str, drv: Any) -> list[str]:
        """One device's safe state; the list of what failed (never raises an ``Exception``)."""
        failures: list[str] = []
        if catalogue.family(self.kinds[dev_id]) == "chamber":
            standby = self.rigfile.devices[dev_id].safe_temperature or 298.15
            try:
                drv.set_temperature(standby)  # standby setpoint, control stays on
                return []
            except Exception as e:  # noqa: BLE001 - then at least switch the control off
                failures.append(f"standby setpoint: {type(e).__name__}: {e}")
        try:
            if hasattr(drv, "safe_state"):  # rate zero, mode off (tables); control off
                failures += list(drv.safe_state() or [])
            elif hasattr(drv, "stop"):
                drv.stop()
        except Exception as e:  # noqa: BLE001 - the next device must still be made safe
            failures.append(f"{type(e).__name__}: {e}")
        return failures

    def close(self) -> None:
        """Close every connection (idempotent)."""
        for drv in getattr(self, "drivers", {}).values():
            try:
                drv.close()
            except Exception:  # closing never hides the original error
                pass

    # ------------------------------------------------------------ safety
    def monitor(self) -> None:
        """Poll interlocks, alarms and error queues; raise the first violation.

        A violation is raised once: the executor then aborts, and teardown and the safe state
        must be able to command the equipment without tripping over the same finding.
        """
        if self.tripped is not None:
            return
        try:
            self._check_all()
        except InertestError as e:
            self.tripped = str(e)
            raise

    def _check_all(self) -> None:
        for dev_id, drv in self.drivers.items():
            for check in ("check_interlocks", "check_alarms", "check_envelope"):
                fn = getattr(drv, check, None)
                if fn is not None:
                    fn()
            env = self.rigfile.devices[dev_id].envelope
            if dev_id in self.guards:
                target, band = self.guards[dev_id]
                T = drv.air_temperature()
                if abs(T - target) > band:
                    raise CapabilityError(f"{dev_id}: air temperature {T - 273.15:.2f} degC drifted "
                                          f"out of {target - 273.15:.2f} ± {band:.2f} K after the "
                                          "soak", rig="driver", command="monitor",
                                          status="out_of_tolerance")
            if self.kinds[dev_id] == "climatic_chamber" and "temperature" in env:
                T = drv.air_temperature()
                lo, hi = env["temperature"]
                if not lo - 2.0 <= T <= hi + 2.0:
                    raise CapabilityError(f"{dev_id}: air temperature {T - 273.15:.1f} degC left "
                                          f"the envelope [{lo - 273.15:g}, {hi - 273.15:g}] degC",
                                          rig="driver", command="monitor", status="temperature")
            if self.kinds[dev_id] in POSITIONER_KINDS and "rate" in env and hasattr(drv, "rate"):
                w = abs(drv.rate())
                if w > 1.05 * env["rate"]:
                    raise CapabilityError(f"{dev_id}: rate {math.degrees(w):.2f} deg/s exceeds "
                                          f"the limit {math.degrees(env['rate']):g} deg/s",
                                          rig="driver", command="monitor", status="rate")

    def _arm(self, dev_id: str) -> bool:
        """A centrifuge: its rate (and arm angle) are measured around every acquisition."""
        return catalogue.family(self.kinds.get(dev_id, "")) == "centrifuge"

    # ------------------------------------------------------------ kinematics for the executor
    def kinematic_snapshot(self) -> dict[str, tuple[float, float, float]]:
        snap: dict[str, tuple[float, float, float]] = {}
        for dev_id, drv in self.drivers.items():
            if (self.kinds[dev_id] in POSITIONER_KINDS or self._arm(dev_id)) and \
                    hasattr(drv, "angle"):
                for k in range(getattr(drv, "axes", 1)):
                    snap[f"pos:{dev_id}:{k}"] = (self.clock.now(), drv.angle(k),
                                                 drv.rate(k) if hasattr(drv, "rate") else 0.0)
            elif self.kinds[dev_id] == "acoustic" and hasattr(drv, "read_spl") and \
                    getattr(drv, "active", None) and drv.io.has("read_spl"):
                # the control microphone around every acquisition: a channel of the record
                snap[f"spl:{dev_id}"] = (self.clock.now(), drv.read_spl(), 0.0)
            elif self.kinds[dev_id] == "climatic_chamber":
                T = drv.out_temperature()
                snap[f"T:{dev_id}"] = (self.clock.now(), T if T is not None else
                                       drv.air_temperature(), 0.0)
        return snap

    def context(self, t: np.ndarray, before: dict, after: dict) -> dict[str, np.ndarray]:
        ctx: dict[str, np.ndarray] = {}
        for key, (t0, a0, r0) in before.items():
            _, a1, r1 = after.get(key, (t0, a0, r0))
            if key.startswith("pos:"):
                dev, k = key[4:].rsplit(":", 1)
                rate = 0.5 * (r0 + r1)
                static = abs(rate) < 1e-9
                ang = np.full(len(t), 0.5 * (a0 + a1)) if static else a0 + rate * (t - t[0])
                ctx[f"angle:{dev}:{k}"] = ang
                ctx[f"rate:{dev}:{k}"] = np.full(len(t), rate)
            elif key.startswith("spl:"):
                ctx[key] = np.full(len(t), 0.5 * (a0 + a1))
            else:
                ctx["T_dut"] = np.full(len(t), 0.5 * (a0 + a1))
        return ctx

    def equipment(self) -> list[dict[str, Any]]:
        """REC-16: every device with its dialect, resource and reported identity."""
        out = []
        for dev_id, drv in self.drivers.items():
            entry: dict[str, Any] = {"device": dev_id, "kind": self.kinds[dev_id],
                                     "dialect": getattr(getattr(drv, "dialect", None), "name", None),
                                     "simulated": False}
            dev = self.rigfile.devices[dev_id]
            entry["declared_identity"] = dict(dev.identity)
            try:
                entry["identity"] = drv.identify() if hasattr(drv, "identify") else {}
            except InertestError as e:
                entry["identity_error"] = str(e)
            out.append(entry)
        return out

    def transactions(self, since: int = 0) -> list[dict[str, Any]]:
        """Every command and reply of every driver, in time order; from entry ``since`` on.

        The merged trace grows incrementally: each call converts and sorts only the entries
        the drivers recorded since the previous call (the executor asks after every step).
        """
        self._collect_transactions()
        return [dict(e) for e in self._merged[since:]]

    def _collect_transactions(self) -> None:
        if self._holders is None:  # the drivers are fixed once the rig is open
            self._holders = [((dev_id, n), holder) for dev_id, drv in self.drivers.items()
                             for n, holder in enumerate(_trace_holders(drv))]
        fresh: list[dict[str, Any]] = []
        for key, holder in self._holders:
            dev_id = key[0]
            dropped = getattr(holder, "trace_dropped", 0)  # a bounded trace trims its front
            start = max(0, self._trace_seen.get(key, 0) - dropped)
            new = holder.trace[start:]
            for tr in new:
                fresh.append({"device": dev_id, "t_start": tr.t_start, "t_end": tr.t_end,
                              "kind": tr.kind, "command": tr.command, "reply": tr.reply,
                              "attempt": tr.attempt, "error": tr.error})
            self._trace_seen[key] = dropped + start + len(new)
        fresh += [dict(e) for e in self.events[self._events_seen:]]
        self._events_seen = len(self.events)
        fresh.sort(key=lambda e: e["t_start"])
        self._merged += fresh


class _MonitoredClock:
    """The run clock of a driver rig: waits are sliced so the safety monitor keeps polling."""

    def __init__(self, rig: DriverRig, inner: WallClock, period: float) -> None:
        self.rig, self.inner, self.period = rig, inner, period
        self.time_scale = inner.time_scale

    def now(self) -> float:
        return self.inner.now()

    def wait(self, dt: float) -> None:
        end = self.inner.now() + dt
        while True:
            left = end - self.inner.now()
            if left <= 0:
                return
            self.inner.wait(min(left, self.period))
            self.rig.monitor()

    def to_wall(self, dt: float) -> float:
        return self.inner.to_wall(dt)


def _trace_holders(drv: Any) -> list:
    """The objects of a driver that keep a ``trace`` list (each list once)."""
    holders: list = []
    for holder in (drv, getattr(drv, "transport", None), getattr(getattr(drv, "io", None), "t", None)):
        tr = getattr(holder, "trace", None) if holder is not None else None
        if isinstance(tr, list) and all(tr is not h.trace for h in holders):
            holders.append(holder)
    return holders


def open_rig(rigfile: RigFile, *, seed: int | None = None, truth_file: str | None = None,
             time_scale: float = 1.0, build: bool = True,
             on_mount: Callable[[str, np.ndarray], None] | None = None,
             devices: Any = None) -> DriverRig:
    """``inertest.rigs`` factory ``drivers``: every device through its driver binding.

    A rig file bound to the virtual lab (``inertest lab serve --fmu --write-rig``) names the
    lab's simulated operator as ``resources.virtual_operator``: remounts are then forwarded to
    it (unless ``on_mount`` is given) and the rig reports ``simulated = True``. With
    ``devices`` (the plan's), only those devices are connected: a lab's other equipment is
    neither opened nor commanded.
    """
    virtual = rigfile.resources.get("virtual_operator")
    if on_mount is None and virtual is not None:
        from rigs.simulators.operator_server import remote_mount

        on_mount = remote_mount(virtual)
    return DriverRig(rigfile, resources=rigfile.resources, time_scale=time_scale,
                     on_mount=on_mount, simulated=virtual is not None, devices=devices)
