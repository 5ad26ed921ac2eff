"""FakeRig: a pure-Python, deterministic, instant rig for executor tests.

Devices implement the protocols of :mod:`inertest_dsl.rig` on a virtual clock:

* :class:`FakePositioner` — ``move_to(angle, rate=None, axis=0)`` (takes |Δ|/rate of virtual
  time), ``set_rate``, ``stop``, ``angle``, ``rate``, ``settled`` / ``in_position`` /
  ``rate_stable``;
* :class:`FakeChamber` — ``set_temperature`` (non-blocking ramp), ``air_temperature`` (the
  ramped setpoint), ``out_temperature`` (first-order lag of the air, exact on the virtual clock);
* :class:`FakeChannel` — ``channels`` / ``acquire``: readings f(setpoints) + seeded noise, with the
  context arrays ``angle:<device>:<k>``, ``rate:<device>:<k>`` and ``T_dut``.

The rig logs every command in order (``rig.log``, also its ``transactions()``), records
``safe_state()`` and ``close()`` calls, and injects faults: ``faults={"move": 2}`` raises
:class:`RigError` on the 2nd ``move`` command (kinds: move, rate, stop, temperature, acquire,
mount, safe_state, close). :func:`open_rig` is its ``inertest.rigs`` factory (``--path fake``).
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from inertest_dsl import catalogue
from inertest_dsl.errors import CapabilityError, RigError
from inertest_dsl.rig import SampleBlock

IMU_CHANNELS = ["accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"]


def fake_device_class(kind: str) -> str:
    """``positioner``, ``chamber`` or ``channel``: which fake stands in for ``kind``.

    ``kind`` is a catalogue device or role kind, or one of those three words. What turns
    (positioners, centrifuges) is a fake positioner; what is not a chamber is a channel.
    """
    if kind in ("positioner", "chamber", "channel"):
        return kind
    fam = catalogue.family(kind) or catalogue.family(
        catalogue.PARAM_TYPES[kind].default_kind if kind in catalogue.PARAM_TYPES else "")
    return {"positioner": "positioner", "centrifuge": "positioner",
            "chamber": "chamber"}.get(fam or "", "channel")


class FakeClock:
    """Virtual seconds; ``wait`` advances every device's state exactly."""

    def __init__(self, rig: "FakeRig") -> None:
        self._rig = rig
        self.t = 0.0

    def now(self) -> float:
        return self.t

    def wait(self, dt: float) -> None:
        if dt > 0:
            self._rig._advance(float(dt))


class FakePositioner:
    """RotaryAxis + RateAxis with ``n`` axes; moves take |Δangle| / rate of virtual time."""

    def __init__(self, rig: "FakeRig", name: str, axes: int = 1, max_rate: float = math.radians(30),
                 settles: bool = True) -> None:
        self.rig, self.name, self.n = rig, name, max(axes, 1)
        self.max_rate = max_rate
        self._angle = np.zeros(self.n)
        self._rate = np.zeros(self.n)
        self.settles = settles  # False: settled() never becomes true (wait-until timeouts)

    def _axis(self, axis: int) -> int:
        if not 0 <= axis < self.n:
            raise CapabilityError(f"{self.name}: no axis {axis} (the device has {self.n})",
                                  rig="fake", command="axis", status="axis")
        return axis

    def move_to(self, angle: float, rate: float | None = None, axis: int = 0) -> None:
        self._axis(axis)
        self.rig._command("move", self.name, angle=angle, rate=rate, axis=axis)
        r = abs(rate) if rate else self.max_rate
        dt = abs(angle - self._angle[axis]) / r if r > 0 else 0.0
        self._rate[axis] = 0.0
        self._angle[axis] = float(angle)
        self.rig.clock.wait(dt)

    def set_rate(self, rate: float, axis: int = 0) -> None:
        self._axis(axis)
        self.rig._command("rate", self.name, rate=rate, axis=axis)
        self._rate[axis] = float(rate)

    def stop(self, axis: int | None = None) -> None:
        self.rig._command("stop", self.name, axis=axis)
        for a in ([axis] if axis is not None else range(self.n)):
            self._rate[a] = 0.0

    def angle(self, axis: int = 0) -> float:
        return float(self._angle[axis])

    def rate(self, axis: int = 0) -> float:
        return float(self._rate[axis])

    def settled(self) -> bool:
        return self.settles and bool(np.all(self._rate == 0.0))

    def in_position(self) -> bool:
        return self.settled()

    def rate_stable(self) -> bool:
        return self.settles

    def _advance(self, dt: float) -> None:
        self._angle = self._angle + self._rate * dt

    def safe_state(self) -> None:
        self._rate[:] = 0.0


class FakeChamber:
    """ThermalChamber: the air follows the ramped setpoint, the OUT a first-order lag of the air.
    ``stuck=True`` keeps the air where it is (a soak that never ends)."""

    def __init__(self, rig: "FakeRig", name: str, T0: float = 298.15, tau: float = 60.0,
                 ramp: float = 1.0 / 60.0, stuck: bool = False) -> None:
        self.rig, self.name, self.tau, self.default_ramp, self.stuck = rig, name, tau, ramp, stuck
        self.T_air = self.T_out = float(T0)
        self.target = float(T0)
        self.ramp = ramp

    def set_temperature(self, setpoint: float, ramp: float | None = None) -> None:
        self.rig._command("temperature", self.name, setpoint=setpoint, ramp=ramp)
        self.target = float(setpoint)
        self.ramp = ramp or self.default_ramp

    def air_temperature(self) -> float:
        return self.T_air

    def out_temperature(self) -> float | None:
        return self.T_out

    def _advance(self, dt: float) -> None:
        # exact over sub-intervals: air moves linearly at the ramp, OUT lags it (tau)
        steps = max(1, int(math.ceil(dt / max(self.tau / 10.0, 1e-3))))
        h = dt / steps
        for _ in range(steps):
            if not self.stuck:
                gap = self.target - self.T_air
                step = math.copysign(min(abs(gap), self.ramp * h), gap) if self.ramp > 0 else gap
                self.T_air += step
            a = 1.0 - math.exp(-h / self.tau) if self.tau > 0 else 1.0
            self.T_out += (self.T_air - self.T_out) * a

    def safe_state(self) -> None:
        self.target = 298.15


def default_reading(rig: "FakeRig", channel: str, k: int) -> float:
    """A deterministic function of the setpoints: 1 V per rad of every positioner angle summed,
    plus 1 mV/K of chamber OUT temperature above 25 degC, plus the channel index in mV."""
    s = sum(float(p._angle.sum()) for p in rig.positioners.values())
    T = next((c.T_out for c in rig.chambers.values()), 298.15)
    return s + 1e-3 * (T - 298.15) + 1e-3 * k


class FakeChannel:
    """Acquirer: ``fs`` samples per second of ``reading(rig, channel, k)`` + N(0, sigma)."""

    def __init__(self, rig: "FakeRig", name: str, names: Sequence[str] = ("u",), fs: float = 100.0,
                 sigma: float = 1e-4,
                 reading: Callable[["FakeRig", str, int], float] = default_reading) -> None:
        self.rig, self.name, self._names, self.fs, self.sigma = rig, name, list(names), fs, sigma
        self.reading = reading

    def channels(self) -> Sequence[str]:
        return list(self._names)

    def acquire(self, duration: float, interval: float | None = None,
                channels: Sequence[str] | None = None) -> SampleBlock:
        self.rig._command("acquire", self.name, duration=duration, channels=list(channels or []))
        h = interval or 1.0 / self.fs
        n = max(int(round(duration / h)), 1)
        t0 = self.rig.clock.now()
        t = t0 + h * np.arange(1, n + 1)
        ctx: dict[str, np.ndarray] = {}
        for pid, p in self.rig.positioners.items():
            for k in range(p.n):
                ctx[f"angle:{pid}:{k}"] = p._angle[k] + p._rate[k] * (t - t0)
                ctx[f"rate:{pid}:{k}"] = np.full(n, p._rate[k])
        chans = {}
        for k, c in enumerate(self._names):
            if channels and c not in channels:
                continue
            chans[c] = self.reading(self.rig, c, k) + self.rig.rng.normal(0.0, self.sigma, n)
        self.rig.clock.wait(n * h)
        T = next((c.T_out for c in self.rig.chambers.values()), 298.15)
        ctx["T_dut"] = np.full(n, T)
        return SampleBlock(t=t, channels=chans, context=ctx)


class FakeRig:
    """Devices by role on a virtual clock, a command log, fault injection.

    ``roles`` maps role -> (device name, kind), kind one of the positioner kinds, ``chamber`` or
    ``channel`` (anything else is a channel). ``options`` passes keyword arguments per device name.
    """

    def __init__(self, roles: Mapping[str, tuple[str, str]], *, seed: int = 0,
                 faults: Mapping[str, int] | None = None,
                 options: Mapping[str, Mapping[str, Any]] | None = None) -> None:
        self.rng = np.random.default_rng(seed)
        self.clock = FakeClock(self)
        self.simulated = True
        self.truth: dict[str, dict[str, Any]] = {}
        self.guards: dict[str, tuple[float, float]] = {}
        self.on_mount: Callable[[str, np.ndarray], None] | None = None
        self.log: list[tuple[str, str, dict]] = []
        self.counts: dict[str, int] = {}
        self.faults = dict(faults or {})
        self.safe_state_calls = 0
        self.closed = 0
        self.mounts: list[tuple[str, np.ndarray]] = []
        self.positioners: dict[str, FakePositioner] = {}
        self.chambers: dict[str, FakeChamber] = {}
        self.channels_: dict[str, FakeChannel] = {}
        self.roles: dict[str, Any] = {}
        opts = {k: dict(v) for k, v in (options or {}).items()}
        for role, (dev, kind) in roles.items():
            if dev in self.positioners or dev in self.chambers or dev in self.channels_:
                pass
            elif fake_device_class(kind) == "positioner":
                self.positioners[dev] = FakePositioner(self, dev, **opts.get(dev, {}))
            elif fake_device_class(kind) == "chamber":
                self.chambers[dev] = FakeChamber(self, dev, **opts.get(dev, {}))
            else:
                self.channels_[dev] = FakeChannel(self, dev, **opts.get(dev, {}))
            self.roles[role] = (self.positioners.get(dev) or self.chambers.get(dev)
                                or self.channels_.get(dev))

    @classmethod
    def from_plan(cls, plan: Any, **kw: Any) -> "FakeRig":
        """Devices for every role binding of a checked plan (device names as bound)."""
        roles = {}
        options = {k: dict(v) for k, v in kw.pop("options", {}).items()}
        for b in plan.roles:
            o = options.setdefault(b.device, {})
            fake = fake_device_class(b.device_kind)
            if b.chain or fake == "positioner" or fake_device_class(b.kind) == "positioner":
                kind = "positioner"
                o.setdefault("axes", max(len(b.chain), 1))
            elif fake == "chamber" or fake_device_class(b.kind) == "chamber":
                kind = "chamber"
            else:
                kind = "channel"
                o.setdefault("names", IMU_CHANNELS if b.device_kind == "imu" and not b.channel
                             else [b.channel or "u"])
            roles[b.role] = (b.device, kind)
        return cls(roles, options=options, **kw)

    # ------------------------------------------------------------ commands and faults
    def _command(self, kind: str, device: str, **args: Any) -> None:
        self.counts[kind] = self.counts.get(kind, 0) + 1
        self.log.append((kind, device, args))
        if self.faults.get(kind) == self.counts[kind]:
            raise RigError(f"injected fault: {kind} #{self.counts[kind]} on '{device}'",
                           rig="fake", command=kind)

    def _advance(self, dt: float) -> None:
        for p in self.positioners.values():
            p._advance(dt)
        for c in self.chambers.values():
            c._advance(dt)
        self.clock.t += dt

    # ------------------------------------------------------------ Rig protocol
    def device(self, role: str) -> Any:
        dev = self.roles.get(role)
        if dev is None:
            raise RigError(f"role '{role}' is not bound on the fake rig", rig="fake", command="device")
        return dev

    def mount(self, role: str, C_b_p: np.ndarray) -> None:
        self._command("mount", role, C_b_p=np.asarray(C_b_p).tolist())
        self.mounts.append((role, np.asarray(C_b_p, dtype=float).reshape(3, 3)))
        if self.on_mount is not None:
            self.on_mount(role, self.mounts[-1][1])

    def ambient(self) -> dict[str, float]:
        return {}

    def guard_temperature(self, role: str, target: float, band: float) -> None:
        self.guards[role] = (float(target), float(band))

    def safe_state(self) -> None:
        """Every device first, then the (fault-injectable) ``safe_state`` command."""
        self.safe_state_calls += 1
        for p in self.positioners.values():
            p.safe_state()
        for c in self.chambers.values():
            c.safe_state()
        self._command("safe_state", "rig")

    def close(self) -> None:
        self.closed += 1
        self._command("close", "rig")

    def equipment(self) -> list[dict[str, Any]]:
        kinds = [("positioner", self.positioners), ("chamber", self.chambers),
                 ("channel", self.channels_)]
        return [{"device": name, "kind": kind, "model": "fake", "simulated": True}
                for kind, table in kinds for name in table]

    def transactions(self, since: int = 0) -> list[dict[str, Any]]:
        return [{"device": dev, "kind": kind, "command": kind, "args": dict(args)}
                for kind, dev, args in self.log[since:]]

    def commands(self, *kinds: str) -> list[tuple[str, str, dict]]:
        return [c for c in self.log if not kinds or c[0] in kinds]


def open_rig(rigfile: Any, *, seed: int | None = None, truth_file: str | None = None,
             time_scale: float = 1.0, build: bool = True,
             on_mount: Callable[[str, np.ndarray], None] | None = None,
             devices: Any = None) -> FakeRig:
    """``inertest.rigs`` factory: a FakeRig with one device per device the roles bind."""
    roles: dict[str, tuple[str, str]] = {}
    options: dict[str, dict[str, Any]] = {}
    for role, target in rigfile.roles.items():
        dev_id, _, channel = target.partition(".")
        dev = rigfile.devices.get(dev_id)
        if dev is None:
            continue
        o = options.setdefault(dev_id, {})
        kind = fake_device_class(dev.kind)
        if kind == "positioner":
            o.setdefault("axes", max(dev.axes, 1))
        elif kind == "channel":
            o.setdefault("names", list(dev.channels) or
                         (IMU_CHANNELS if dev.kind == "imu" else [channel or "u"]))
        roles[role] = (dev_id, kind)
    rig = FakeRig(roles, seed=0 if seed is None else seed, options=options)
    rig.on_mount = on_mount
    return rig
