"""A loopback lab: one simulator per rig-file device that has a ``driver`` binding.

::

    with Lab.from_config(rig["devices"], time_scale=100) as lab:
        lab.resources            # {"table1": "TCPIP::127.0.0.1::40123::SOCKET", ...}
        lab.faults("table1").trip_interlock()
        table = lab.driver("table1")       # the real driver, bound to the simulator

Each simulator speaks the binding's dialect on 127.0.0.1 (port 0 → a free port, reported in
``resources``), with physics chosen by the dialect's kind, replaced per device with
``physics={id: Physics}`` (e.g. an :class:`~rigs.simulators.physics.FmuPhysics`; a list of them,
one per axis, for a multi-axis table, like the default physics of a device with ``axes = N``). The
lab
always shuts down: context manager, ``atexit``, and a watchdog that closes it when the
thread that created it ends.
"""

from __future__ import annotations

import atexit
import logging
import math
import threading
import weakref
from typing import Any, Callable, Mapping

from inertest_dsl.errors import ConfigError
from rigs.dialects import DialectSpec, resolve_dialect
from rigs.simulators.ascii_server import LineServer
from rigs.simulators.devices import ChamberDevice, DmmDevice, TableDevice
from rigs.simulators.faults import Faults
from rigs.simulators.imu_server import ImuStreamServer
from rigs.simulators.modbus_server import AsyncLoopThread, ModbusSimServer
from rigs.simulators.physics import (ChamberPhysics, Physics, PhysicsHost, RotaryAxisPhysics,
                                     SimClock, dmm_physics, imu_physics)

log = logging.getLogger(__name__)
_LIVE: "weakref.WeakSet[Lab]" = weakref.WeakSet()


def default_physics(spec: DialectSpec, device: Mapping[str, Any]) -> Physics | list[Physics]:
    """Physics for a device from its dialect kind, envelope and optional ``sim`` table (SI);
    a table with ``axes = N`` gets one axis physics per axis."""
    from rigs.drivers import quantity

    sim = dict(device.get("sim", {}))
    env = device.get("envelope", {})
    if spec.kind == "rate_table":
        axes = device.get("axes", 1)
        if isinstance(axes, int) and not isinstance(axes, bool) and axes > 1:
            one = {**device, "axes": 1}
            return [default_physics(spec, one) for _ in range(axes)]  # type: ignore[misc]
        return RotaryAxisPhysics(rate_max=quantity(env.get("rate", 400 * math.pi / 180)) or math.radians(400),
                                 accel_max=float(sim.get("accel", quantity(env.get("accel", "200 deg/s^2"))
                                                         or math.radians(200))))
    if spec.kind == "chamber":
        return ChamberPhysics(tau=float(sim.get("tau", 300.0)), tau_out=float(sim.get("tau_out", 600.0)),
                              ambient=float(sim.get("ambient", 296.15)),
                              ramp_max=float(sim.get("ramp_max", 5.0 / 60.0)))
    if spec.kind == "power_supply":
        from rigs.simulators.supply_device import SupplyPhysics

        return SupplyPhysics()
    if spec.kind == "shaker":  # the shaker FMU alone behind the controller
        from rigs.simulators.shaker_device import one_shaker_physics

        return one_shaker_physics("shaker", device)
    if spec.kind == "acoustic":  # the acoustic FMU alone behind the controller
        from rigs.simulators.acoustic_device import one_acoustic_physics

        return one_acoustic_physics("acoustic", device)
    if spec.kind == "dmm":
        sig = sim.get("signal")
        return dmm_physics(sig if callable(sig) else None)
    return imu_physics()


class Lab:
    """Running simulators for a set of rig-file devices."""

    def __init__(self, devices: Mapping[str, Mapping[str, Any]], *, time_scale: float = 1.0,
                 physics: Mapping[str, Physics] | None = None,
                 physics_factory: Callable[[str, DialectSpec, Mapping[str, Any]], Physics] | None = None,
                 source: str = "<rig file>") -> None:
        self.devices = {k: dict(v) for k, v in devices.items() if isinstance(v, Mapping) and "driver" in v}
        self.time_scale, self.source = float(time_scale), source
        self.clock = SimClock(time_scale)
        self._physics, self._factory = dict(physics or {}), physics_factory
        self.servers: dict[str, Any] = {}
        self.hosts: dict[str, PhysicsHost] = {}
        self.axis_hosts: dict[str, list[PhysicsHost]] = {}  # every axis of a multi-axis table
        self.dialects: dict[str, DialectSpec] = {}
        self._loop: AsyncLoopThread | None = None
        self._closed = False
        self._close_lock = threading.Lock()
        self._owner = threading.current_thread()

    @classmethod
    def from_config(cls, devices: Mapping[str, Mapping[str, Any]], *, time_scale: float = 1.0,
                    **kw: Any) -> "Lab":
        return cls(devices, time_scale=time_scale, **kw)

    # -------------------------------------------------------------- lifecycle
    def start(self) -> "Lab":
        try:
            for dev_id, dev in self.devices.items():
                self._start_one(dev_id, dev)
        except BaseException:
            self.close()
            raise
        _LIVE.add(self)
        threading.Thread(target=self._watch_owner, name="sim-lab-watchdog", daemon=True).start()
        return self

    def _start_one(self, dev_id: str, dev: dict[str, Any]) -> None:
        binding = dev["driver"]
        spec = resolve_dialect(binding, f"{self.source}: devices.{dev_id}")
        physics = self._physics.get(dev_id) or (self._factory(dev_id, spec, dev) if self._factory
                                                else default_physics(spec, dev))
        step = dev.get("sim", {}).get("max_step")
        hosts = [PhysicsHost(ph, self.clock, max_step=step)
                 for ph in (physics if isinstance(physics, list) else [physics])]
        host = hosts[0]
        faults = Faults()
        faults.host = host
        port = int(dev.get("sim", {}).get("port", 0))
        if spec.kind == "shaker":
            from rigs.simulators.shaker_device import ShakerDevice, ShakerServer

            server: Any = ShakerServer(spec, ShakerDevice(spec, host, faults,
                                                          profiles=binding.get("profiles")),
                                       port=port, name=dev_id)
        elif spec.kind == "acoustic":
            from rigs.simulators.acoustic_device import AcousticDevice, AcousticServer

            server = AcousticServer(spec, AcousticDevice(spec, host, faults), port=port,
                                    name=dev_id)
        elif spec.transport in ("scpi", "ascii"):
            if spec.kind == "rate_table" and dev.get("kind") == "centrifuge":
                from rigs.drivers import quantity
                from rigs.simulators.centrifuge_device import CentrifugeDevice

                model: Any = CentrifugeDevice(spec, host, faults, hosts=hosts,
                                              first_axis=int(binding.get("axis", 1)),
                                              max_rate=quantity(dev.get("sim", {}).get("max_rpm")))
            elif spec.kind == "rate_table":
                from rigs.drivers.table_servo import speaks_servo
                from rigs.simulators.servo_device import ServoTableDevice

                cls = ServoTableDevice if speaks_servo(spec) else TableDevice
                model = cls(spec, host, faults, hosts=hosts, first_axis=int(binding.get("axis", 1)))
            elif spec.kind == "power_supply":
                from rigs.simulators.supply_device import SupplyDevice

                model = SupplyDevice(spec, host, faults,
                                     load_ohm=float(dev.get("sim", {}).get("load_ohm", 100.0)))
            else:
                model = {"chamber": ChamberDevice, "dmm": DmmDevice}[spec.kind](spec, host, faults)
            server = LineServer(spec, model, port=port, name=dev_id)
        elif spec.transport == "modbus":
            if self._loop is None:
                self._loop = AsyncLoopThread()
            server = ModbusSimServer(spec, host, faults, loop=self._loop, port=port,
                                     device_id=int(binding.get("address", {}).get("device_id", 1))
                                     if isinstance(binding.get("address"), dict) else 1, name=dev_id)
        elif spec.transport == "udp":
            server = ImuStreamServer(spec, host, faults, port=port, name=dev_id)
        else:  # pragma: no cover - DialectSpec restricts transports
            raise ConfigError(f"{self.source}: devices.{dev_id}: no simulator for {spec.transport!r}")
        self.servers[dev_id] = server.start()
        self.hosts[dev_id], self.dialects[dev_id] = host, spec
        self.axis_hosts[dev_id] = hosts

    def close(self) -> None:
        """Stop every server and release every port (idempotent, thread-safe)."""
        with self._close_lock:
            if self._closed:
                return
            for dev_id, server in list(self.servers.items()):
                try:
                    server.close()
                except Exception:  # noqa: BLE001 - close everything we can
                    log.warning("closing simulator %s failed", dev_id, exc_info=True)
            if self._loop is not None:
                self._loop.close()
            self._closed = True       # only once every port is released
            _LIVE.discard(self)

    @property
    def closed(self) -> bool:
        return self._closed

    def _watch_owner(self) -> None:
        while not self._closed:
            self._owner.join(timeout=0.5)
            if not self._owner.is_alive():
                self.close()
                return

    def __enter__(self) -> "Lab":
        return self if self.servers else self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -------------------------------------------------------------- access
    @property
    def resources(self) -> dict[str, str]:
        return {dev_id: server.resource for dev_id, server in self.servers.items()}

    @property
    def ports(self) -> dict[str, int]:
        return {dev_id: server.port for dev_id, server in self.servers.items()}

    def faults(self, dev_id: str) -> Faults:
        return self.servers[dev_id].faults

    def driver(self, dev_id: str, **kw: Any) -> Any:
        """The real driver for ``dev_id``, bound to its simulator at the lab's time scale."""
        from rigs.drivers import make_driver

        kw.setdefault("time_scale", self.time_scale)
        return make_driver(self.devices[dev_id], resource=self.resources[dev_id],
                           device_id=dev_id, source=self.source, **kw)


@atexit.register
def _close_all() -> None:
    for lab in list(_LIVE):
        lab.close()


def serve(rigfile_devices: Mapping[str, Mapping[str, Any]], time_scale: float = 1.0,
          *, block: bool = True, out: Callable[[str], None] = print) -> Lab:
    """Start a lab for the rig file's devices, print ``id  resource`` lines, serve until Ctrl-C.

    With ``block=False`` the running lab is returned (the caller closes it).
    """
    lab = Lab.from_config(rigfile_devices, time_scale=time_scale).start()
    for dev_id, res in lab.resources.items():
        out(f"{dev_id}\t{lab.dialects[dev_id].name}\t{res}")
    if not block:
        return lab
    try:
        threading.Event().wait()
    except KeyboardInterrupt:
        pass
    finally:
        lab.close()
    return lab
