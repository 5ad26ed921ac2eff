"""FMU physics behind the virtual lab: one FmuRig, seen by each protocol server as a Physics.

The spine's FMU models (positioner, chamber, instrument) and its rig kinematics run here in
simulated time; the table, chamber, DMM and IMU-stream servers read and command them through
the :class:`~rigs.simulators.physics.Physics` protocol. The instrument is stepped at its own
sample period while a stream or an acquisition needs samples, and its outputs are kept in a
short buffer, so every frame or DMM reading is a fresh sample taken at its own time.
"""

from __future__ import annotations

import bisect
import threading
from typing import Any, Mapping

from inertest_dsl.rigfile import RigFile
from rigs.fmu import build
from rigs.fmu.rig import FmuRig
from rigs.fmu.servo import SERVO_STEP
from rigs.simulators.ascii_server import LineServer

COARSE = 1.0  # s: equipment step while nothing samples the instrument
HOLD = 30.0  # s of lab time: fine steps continue this long after the last sample request
HOLD_TIMED = 1.0  # s: the same after a timed acquisition's sample (a DMM knows its window)


class FmuBridge:
    """Owns the FmuRig; thread-safe; advances to the lab clock on every access."""

    def __init__(self, rig: FmuRig) -> None:
        self.rig = rig
        self.lock = threading.RLock()
        self.closed = False  # after close() no server thread may touch the freed FMUs
        self.clock: Any = None
        self.inst = next(iter(rig.instruments.values()), None)
        self.fs = self.inst.fs if self.inst is not None else 100.0
        self.sampling = False
        self.sample_until = -1.0  # lab time up to which the instrument is stepped at 1/fs
        self.keep = int(self.fs * 30)  # samples kept (30 s)
        self.times: list[float] = []
        self.values: list[list[float]] = []

    @classmethod
    def from_rig(cls, rigfile: RigFile, seed: int = 1, truth_file: str | None = None,
                 truth: Mapping[str, Mapping[str, Any]] | None = None) -> "FmuBridge":
        for dev in rigfile.devices.values():
            if dev.fmu:
                build.build_fmu(dev.fmu.rsplit("/", 1)[-1].removesuffix(".fmu"))
        return cls(FmuRig(rigfile, truth=truth, seed=seed, truth_file=truth_file))

    def attach(self, clock: Any) -> None:
        """Use the lab's simulated clock as the time base."""
        self.clock = clock

    def now(self) -> float:
        return self.clock.now() if self.clock is not None else self.rig.t

    def sync(self, t: float | None = None) -> None:
        t = self.now() if t is None else t
        with self.lock:
            if self.closed:
                raise RuntimeError("the FMU bridge is closed")
            rig = self.rig
            # fine steps only while someone samples: a soak between records is stepped
            # coarsely, so that a x100 lab does not need 10^4 model steps per wall second
            # through hours of soak (it fell behind under load and the queries timed out)
            # a fine step is always whole (1/fs, on the instrument's sample grid) and may end
            # past t: a sample is the step mean over its full aperture, as the model defines
            # it. Cut short at some server's "now", a step's mean of a 1 kHz vibration was
            # nearly the instantaneous value (one such DMM reading moved a 6-s record's
            # rectified mean by 17 %).
            coarse = self._coarse()
            while rig.t < t - 1e-9:
                fine = self.sampling and rig.t < self.sample_until
                h = (1.0 / self.fs) if fine else min(coarse, t - rig.t)
                rig.advance(h, h)
                if self.inst is not None and fine:
                    self.times.append(rig.t)
                    self.values.append({d: list(i.read()) for d, i in rig.instruments.items()})
            if len(self.times) > 2 * self.keep:
                del self.times[: -self.keep], self.values[: -self.keep]

    def _coarse(self) -> float:
        """The equipment step while nothing samples: COARSE, longer on a fast lab clock (at most
        ~1000 steps per wall second), the servo step while an axis runs in servo mode (its
        integration and crossing times do not depend on the step)."""
        scale = float(getattr(self.clock, "time_scale", 1.0))
        h = max(COARSE, scale * 1e-3)
        if any(p.servos for p in self.rig.positioners.values()):
            h = max(h, SERVO_STEP)
        return h

    def sample_at(self, t: float, dev_id: str | None = None, hold: float = HOLD) -> list[float]:
        """Outputs of instrument ``dev_id`` (the first when None) at the first sample at or
        after ``t``; fine steps go on ``hold`` s of lab time after ``t``."""
        with self.lock:
            if not self.sampling:
                self.sampling = True
            if self.sample_until < self.rig.t:  # the first request after a pause: from here
                self.sample_until = self.rig.t
            self.sample_until = max(self.sample_until, t + hold)
            self.sync(t)
            i = bisect.bisect_left(self.times, t - 1e-9)
            dev_id = dev_id or self.inst.id
            return self.values[i][dev_id] if i < len(self.times) else \
                list(self.rig.instruments[dev_id].read())

    def mount(self, fixture_role: str, C_b_p) -> None:
        """The virtual operator: a remount changes the model's mounting rotation."""
        with self.lock:
            self.sync()
            self.rig.mount(fixture_role, C_b_p)

    def physics_for(self, devices: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
        """Physics objects for every lab device that the FmuRig also models."""
        out: dict[str, Any] = {}
        for dev_id in devices:
            if dev_id in self.rig.positioners:
                pos = self.rig.positioners[dev_id]
                n, cls = pos.n, TableBridge
                if pos.device.servo is not None or pos.device.crossing_reader is not None:
                    from rigs.simulators.fmu_equipment import ServoTableBridge as cls
                out[dev_id] = cls(self, dev_id) if n == 1 else \
                    [cls(self, dev_id, k) for k in range(n)]
            elif dev_id in self.rig.chambers:
                out[dev_id] = ChamberBridge(self, dev_id)
            elif dev_id in self.rig.instruments:
                out[dev_id] = InstrumentBridge(self, dev_id, _timed(devices[dev_id]))
            elif dev_id in self.rig.centrifuges:
                from rigs.simulators.fmu_equipment import CentrifugeBridge

                out[dev_id] = CentrifugeBridge(self, dev_id)
            elif dev_id in self.rig.exciters and self.rig.exciters[dev_id].model in (
                    "power_supply", "helmholtz"):
                from rigs.simulators.fmu_supply_bridge import CoilBridge, SupplyBridge

                cls = SupplyBridge if self.rig.exciters[dev_id].model == "power_supply" \
                    else CoilBridge
                out[dev_id] = cls(self, dev_id)
            elif dev_id in self.rig.exciters and self.rig.exciters[dev_id].model == "shaker":
                from rigs.simulators.shaker_device import ShakerBridge

                out[dev_id] = ShakerBridge(self, dev_id)
            elif dev_id in self.rig.exciters and \
                    self.rig.exciters[dev_id].model == "acoustic_chamber":
                from rigs.simulators.acoustic_device import AcousticBridge

                out[dev_id] = AcousticBridge(self, dev_id)
        return out

    def close(self) -> None:
        """Free the FMUs once no server thread is inside them; later requests fail cleanly
        (a handler of a timed-out request can still be queued on a device's lock)."""
        with self.lock:
            self.closed = True
            self.rig.close()


class _Bridged:
    """A device's physics names onto the bridge; every read and command syncs the bridge to the
    lab clock itself, so its :class:`PhysicsHost` does not advance it first (one catch-up per
    access)."""

    syncs_on_access = True

    def __init__(self, bridge: FmuBridge, dev_id: str) -> None:
        self.bridge, self.id = bridge, dev_id

    def advance(self, dt: float) -> None:
        self.bridge.sync()


class TableBridge(_Bridged):
    """Rotary-axis physics names onto one axis of the positioner FMU's cmd_/meas_ variables.

    The FMU's status outputs reflect a command only after a doStep, so ``in_position`` stays
    false until the model has been stepped past the last command.
    """

    def __init__(self, bridge: FmuBridge, dev_id: str, axis: int = 0) -> None:
        super().__init__(bridge, dev_id)
        self.axis = axis
        self.t_command = -1.0

    def command(self, name: str, value: Any) -> None:
        b = self.bridge
        with b.lock:
            b.sync()
            self.t_command = b.rig.t
            p = b.rig.positioners[self.id]
            k = self.axis + 1
            if name == "mode":
                mode = {"position": 0, "rate": 1}.get(str(value), 2)
                if mode == 0:
                    p.fmu.set(**{f"cmd_angle_{k}": p.angle(self.axis)})
                p.fmu.set(**{f"cmd_mode_{k}": mode})
            elif name == "target_angle":
                p.fmu.set(**{f"cmd_mode_{k}": 0, f"cmd_angle_{k}": float(value),
                             f"cmd_rate_{k}": 0.0})
            elif name == "target_rate":
                p.fmu.set(**{f"cmd_mode_{k}": 1, f"cmd_rate_{k}": float(value)})
            elif name == "accel_limit":
                p.fmu.set(**{f"cmd_accel_{k}": abs(float(value))})
            elif name == "stop":
                p.fmu.set(**{f"cmd_mode_{k}": 2})
            else:
                raise KeyError(name)

    def read(self, name: str) -> float:
        b = self.bridge
        with b.lock:
            b.sync()
            p = b.rig.positioners[self.id]
            if name == "angle":
                return p.angle(self.axis)
            if name == "rate":
                return p.rate(self.axis)
            if name == "accel":
                return 0.0
            if name == "in_position":
                return float(b.rig.t > self.t_command + 1e-9
                             and bool(p.axis_in_position(self.axis)))
        raise KeyError(name)


class ChamberBridge(_Bridged):
    def __init__(self, bridge: FmuBridge, dev_id: str) -> None:
        super().__init__(bridge, dev_id)
        self.sp, self.ramp, self.running = 298.15, 0.0, True

    def command(self, name: str, value: Any) -> None:
        b = self.bridge
        with b.lock:
            b.sync()
            c = b.rig.chambers[self.id]
            if name == "setpoint":
                self.sp = float(value)
            elif name == "ramp":
                self.ramp = abs(float(value or 0.0))
            elif name == "run":
                self.running = bool(value)
            else:
                raise KeyError(name)
            c.fmu.set(cmd_T_set=self.sp if self.running else -1.0,
                      cmd_ramp=self.ramp or (c.device.envelope.get("ramp") or 1.0 / 60.0))

    def read(self, name: str) -> float:
        b = self.bridge
        with b.lock:
            b.sync()
            c = b.rig.chambers[self.id]
            return {"air_temperature": c.air_temperature(), "out_temperature": c.out_temperature(),
                    "setpoint": self.sp, "active_setpoint": self.sp,
                    "running": float(self.running)}[name]


class InstrumentBridge(_Bridged):
    """DMM (``voltage``) or IMU stream (``accel_x`` ..., ``temperature`` in degC).

    ``timed``: read by timed acquisitions (a DMM), so the fine steps stop soon after the last
    sample instead of carrying on as for a stream that may ask again at any moment.
    """

    def __init__(self, bridge: FmuBridge, dev_id: str, timed: bool = False) -> None:
        super().__init__(bridge, dev_id)
        self.hold = HOLD_TIMED if timed else HOLD

    def _value(self, vals: list[float], name: str) -> float:
        inst = self.bridge.rig.instruments[self.id]
        names = list(inst.channels())
        if name == "voltage":
            return vals[0]
        if name == "temperature":
            T = self.bridge.rig.dut_sensor_temperature() or self.bridge.rig._dut_temperature()
            return T - 273.15
        return vals[names.index(name)]

    def command(self, name: str, value: Any) -> None:
        pass

    def read(self, name: str) -> float:
        return self._value(self.bridge.sample_at(self.bridge.now(), self.id, self.hold), name)

    def read_at(self, name: str, t: float) -> float:
        return self._value(self.bridge.sample_at(t, self.id, self.hold), name)


def lone_model_bridge(dev_id: str, device: Mapping[str, Any], fmu: str,
                      seed: int = 1) -> FmuBridge:
    """A bridge over one rig-file device's ``fmu`` model alone (a controller simulator served
    without the whole lab's FMU rig, ``inertest lab serve`` without ``--fmu``)."""
    table = {k: v for k, v in device.items() if k not in ("driver", "sim")}
    table["fmu"] = fmu
    rig = RigFile(name=f"{dev_id}-{fmu}", path=f"<simulator {dev_id}>", sha256="", text="",
                  devices={dev_id: table}, roles={})
    build.build_fmu(fmu)
    return FmuBridge(FmuRig(rig, seed=seed))


class LoneModelServer(LineServer):
    """A controller's line server whose device runs on a :func:`lone_model_bridge`: closing the
    server also frees that FMU rig."""

    def close(self) -> None:
        try:
            super().close()
        finally:
            close = getattr(self.device.host.physics, "close", None)
            if close is not None:
                close()


def _timed(device: Mapping[str, Any]) -> bool:
    """A device read by timed acquisitions: its driver's dialect is a DMM's."""
    binding = device.get("driver") if isinstance(device, Mapping) else None
    if not isinstance(binding, Mapping):
        return False
    try:
        from rigs.dialects import resolve_dialect

        return resolve_dialect(dict(binding)).kind == "dmm"
    except Exception:  # noqa: BLE001 - the lab reports a bad binding when it starts the server
        return False
