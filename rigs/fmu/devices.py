"""The FMU rig's devices: protocol adapters over one FMU instance each.

:class:`FmuPositioner` (RotaryAxis, RateAxis, Settling over the ``positioner`` FMU),
:class:`FmuChamber` (ThermalChamber over ``climatic_chamber``), :class:`FmuInstrument` and
:class:`RoleChannel` (Acquirer over an instrument FMU, whose record windows
:mod:`rigs.fmu.window` steps). Commands go to the FMU inputs; the rig advances time.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Iterator, Sequence

import numpy as np

from inertest_dsl import kinematics as K
from inertest_dsl.errors import CapabilityError, RigError
from inertest_dsl.rig import SampleBlock
from inertest_dsl.rigfile import Device

from .servo import SENSE_AXIS, CrossingReader, ServoLoop
from .slave import FmuInstance

if TYPE_CHECKING:
    from .rig import FmuRig


class VirtualClock:
    """Virtual time of the FMU rig."""

    def __init__(self, rig: "FmuRig") -> None:
        self._rig = rig

    def now(self) -> float:
        return self._rig.t

    def wait(self, dt: float) -> None:
        self._rig.advance(dt)


class FmuPositioner:
    """RotaryAxis + RateAxis over the ``positioner`` FMU."""

    def __init__(self, rig: "FmuRig", dev_id: str, device: Device, fmu: FmuInstance) -> None:
        self.rig, self.id, self.device, self.fmu = rig, dev_id, device, fmu
        self.n = max(device.axes, 1)
        self.axes = _chain_axes(device)
        names = [f"{p}_{k}" for k in range(1, self.n + 1)
                 for p in ("true_angle", "true_rate", "meas_angle", "meas_rate")]
        self._read = fmu.getter(*names)
        self._status = fmu.getter(*[f"sts_in_position_{k}" for k in range(1, self.n + 1)]
                                  + [f"sts_rate_stable_{k}" for k in range(1, self.n + 1)])
        self.state = np.zeros((self.n, 4))
        self.servos: dict[int, ServoLoop] = {}
        self.readers: dict[int, CrossingReader] = {}
        self.refresh()

    def refresh(self) -> None:
        self.state = np.asarray(self._read(), dtype=float).reshape(self.n, 4)
        for k, loop in self.servos.items():  # a servo axis is where the servo put it
            self.state[k] = (loop.theta, loop.rate, loop.theta, loop.rate)

    def moving(self) -> bool:
        return bool(np.any(np.abs(self.state[:, 1]) > 1e-12))

    def _axis(self, axis: int) -> int:
        if not 0 <= axis < self.n:
            raise CapabilityError(f"{self.id}: no axis {axis} (the device has {self.n})",
                                  rig="fmu", command="axis", status="axis")
        return axis + 1

    # ------------------------------------------------------------ servo mode, crossings
    def servo_from(self, source, axis: int = 0, lock_window: float = 60.0) -> None:
        """Slave ``axis`` to the pickoff of ``source`` (a floated gyro); returns when locked."""
        k = self._axis(axis) - 1
        inst = getattr(source, "inst", source)
        if getattr(inst, "model", None) not in SENSE_AXIS:
            raise CapabilityError(f"{self.id}: servo source must be a floated gyro pickoff "
                                  f"(got {getattr(inst, 'model', type(inst).__name__)})",
                                  rig="fmu", command="servo", status="capability")
        if self.rig.mount_role != self.id:
            raise RigError(f"{self.id}: servo mode needs the gyro mounted on this table",
                           rig="fmu", command="servo", status="mount")
        loop = ServoLoop(self.rig, self, k, inst)
        if abs(loop.gain(loop.theta)) < 1e-6:
            raise RigError(f"{self.id}: the gyro input axis is perpendicular to axis {axis}: "
                           "the pickoff cannot drive it", rig="fmu", command="servo",
                           status="geometry")
        self.servos[k] = loop
        inst.fmu.set(mode=2)  # the gyro's pickoff now feeds the servo amplifier
        self.fmu.set(**{f"cmd_mode_{k + 1}": 1, f"cmd_rate_{k + 1}": loop.rate})
        self.refresh()
        self.rig.advance(lock_window)

    def servo_step(self, h: float) -> None:
        """Advance every servo axis over ``h``; the FMU axis follows in rate mode."""
        for k, loop in self.servos.items():
            th0 = loop.theta
            loop.step(h)
            self.fmu.set(**{f"cmd_mode_{k + 1}": 1, f"cmd_rate_{k + 1}": (loop.theta - th0) / h})

    def leave_servo(self, axis: int | None = None) -> None:
        for k in ([axis] if axis is not None else list(self.servos)):
            loop = self.servos.pop(k, None)
            if loop is not None:  # the gyro back to its own mode (rig file, default feedback)
                loop.source.fmu.set(mode=int(loop.source.device.parameters.get("mode", 1)))

    def servo_locked(self) -> bool:
        return bool(self.servos)

    def crossing_events(self, step: float, start: float = 0.0, axis: int = 0,
                        enable: bool = True) -> None:
        """Arm (or disarm) the angle reader of ``axis`` at marks ``start + k * step``."""
        k = self._axis(axis) - 1
        if not enable:
            self.readers.pop(k, None)
            return
        reader = self.device.crossing_reader
        jitter = reader.timestamp_jitter if reader is not None else 0.0
        rng = np.random.default_rng(self.rig.seed * 7919 + k)
        self.readers[k] = CrossingReader(step, start, jitter, rng)

    def read_crossings(self, axis: int = 0) -> list[tuple[int, float, float, int]]:
        """The crossings logged since the last call: (k, mark angle, t, direction)."""
        k = self._axis(axis) - 1
        r = self.readers.get(k)
        if r is None:
            return []
        if r.overflow:
            raise RigError(f"{self.id}: crossing buffer overflow on axis {axis}", rig="fmu",
                           command="read_crossings", status="overflow")
        return [(c.k, c.angle, c.t, c.direction) for c in r.take()]

    def scan_crossings(self, t0: float, h: float, before: np.ndarray) -> None:
        for k, r in self.readers.items():
            loop = self.servos.get(k)
            a0 = float(before[k, 0])
            exact = None if loop is None else (lambda m, a0=a0, lp=loop: lp.time_to(a0, m))
            r.scan(t0, h, a0, float(before[k, 1]), float(self.state[k, 0]),
                   float(self.state[k, 1]), exact)

    def move_to(self, angle: float, rate: float | None = None, axis: int = 0) -> None:
        self.leave_servo(axis)
        k = self._axis(axis)
        self.fmu.set(**{f"cmd_mode_{k}": 0, f"cmd_angle_{k}": float(angle),
                        f"cmd_rate_{k}": float(rate or 0.0)})
        self.rig.advance_until(lambda: bool(self._status()[axis]), timeout=3600.0,
                               what=f"{self.id} move to {math.degrees(angle):.4g} deg")

    def set_rate(self, rate: float, axis: int = 0) -> None:
        self.leave_servo(axis)
        k = self._axis(axis)
        self.fmu.set(**{f"cmd_mode_{k}": 1, f"cmd_rate_{k}": float(rate)})
        self.rig.advance_until(lambda: bool(self._status()[self.n + axis]), timeout=600.0,
                               what=f"{self.id} rate {math.degrees(rate):.4g} deg/s")

    def stop(self, axis: int | None = None) -> None:
        """Decelerate ``axis`` (every axis when None); returns when those axes are at rest."""
        axes = [self._axis(axis) - 1] if axis is not None else list(range(self.n))
        self.leave_servo(axis)
        for a in axes:
            self.fmu.set(**{f"cmd_mode_{a + 1}": 2})
        self.rig.advance_until(lambda: not np.any(np.abs(self.state[axes, 1]) > 1e-12),
                               timeout=600.0, what=f"{self.id} stop")

    def angle(self, axis: int = 0) -> float:
        return float(self.state[axis, 2])

    def rate(self, axis: int = 0) -> float:
        return float(self.state[axis, 3])

    def settled(self) -> bool:
        return bool(all(self._status()[: self.n]))

    def axis_in_position(self, axis: int) -> bool:
        return bool(self._status()[axis])

    def in_position(self) -> bool:
        return self.settled()

    def rate_stable(self) -> bool:
        return bool(all(self._status()[self.n:]))

    def safe_state(self) -> None:
        self.leave_servo()
        self.readers.clear()
        if self.moving():
            self.stop()


class FmuChamber:
    """ThermalChamber over the ``climatic_chamber`` FMU."""

    def __init__(self, rig: "FmuRig", dev_id: str, device: Device, fmu: FmuInstance) -> None:
        self.rig, self.id, self.device, self.fmu = rig, dev_id, device, fmu
        self._read = fmu.getter("true_T_out", "meas_T_air", "meas_T_out", "sts_ramp_done")
        self.values = list(self._read())

    def refresh(self) -> None:
        self.values = list(self._read())

    def set_temperature(self, setpoint: float, ramp: float | None = None) -> None:
        ramp = ramp or self.device.envelope.get("ramp") or 1.0 / 60.0
        self.fmu.set(cmd_T_set=float(setpoint), cmd_ramp=float(ramp))

    def air_temperature(self) -> float:
        return float(self.values[1])

    def out_temperature(self) -> float | None:
        """The DUT's own temperature sensor when it has one, else the fixture."""
        t = self.rig.dut_sensor_temperature()
        return float(self.values[2]) if t is None else t

    def true_out(self) -> float:
        return float(self.values[0])

    def safe_state(self) -> None:
        self.set_temperature(self.device.safe_temperature or 298.15)


class FmuInstrument:
    """Acquirer over an instrument FMU; ``channels`` may be narrowed by the role binding."""

    def __init__(self, rig: "FmuRig", dev_id: str, device: Device, model: str,
                 fmu: FmuInstance, fs: float) -> None:
        self.rig, self.id, self.device, self.model, self.fmu, self.fs = rig, dev_id, device, model, fmu, fs
        if model == "floated_gyro":
            # the tracking-filter phasor, its frequency and the dose only when the rig file
            # lists them
            self._names = ["i_tm", "omega_ind", "u_po"] + [
                c for c in device.channels if c in ("vib_re", "vib_im", "vib_f", "vib_dose")]
            self.set_inputs = fmu.setter("f_x", "f_y", "f_z", "w_x", "w_y", "w_z")
            self.set_temp = fmu.setter("T")
        elif model == "accel_single_axis":
            # the vibration channels (u_mean, u_dre, ...) only when the rig file lists them
            self._names = [c for c in device.channels if c == "u" or c.startswith("u_")] or ["u"]
            self.set_inputs = fmu.setter("f_ref_b_x", "f_ref_b_y", "f_ref_b_z", "omega_b_x",
                                         "omega_b_y", "omega_b_z")
            self.set_temp = fmu.setter("T_case")
        elif model == "rate_gyro":
            self._names = ["u"]
            self.set_inputs = fmu.setter("f_b_x", "f_b_y", "f_b_z", "omega_b_x", "omega_b_y",
                                         "omega_b_z")
            self.set_temp = fmu.setter("T_case")
        elif model == "optical_gyro":
            self._names = ["omega_out", "counts"]
            self.set_inputs = fmu.setter("f_x", "f_y", "f_z", "w_x", "w_y", "w_z")
            self.set_temp = fmu.setter("T")
        else:
            self._names = {"dtg": ["rate_x", "rate_z", "i_x", "i_z"],
                           "gyro_block": ["gyro_x", "gyro_y", "gyro_z"]}.get(
                model, ["accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"])
            self.set_inputs = fmu.setter("f_x", "f_y", "f_z", "w_x", "w_y", "w_z")
            self.set_temp = fmu.setter("T")
        self.read = fmu.getter(*self._names)
        self.read_T = fmu.getter("T_sensor") if model in ("accel_single_axis", "rate_gyro") \
            else None
        self._set_run = fmu.setter("run_index") if model == "rate_gyro" else None
        self._extra_names = frozenset(fmu.variables())
        self._extra_last: dict = {}

    def mounted(self, count: int) -> None:
        """The DUT was (re)mounted for the ``count``-th time: models with per-mount draws
        (``rate_gyro``'s run-to-run scale factor and bias) take a new one."""
        if self._set_run is not None:
            self._set_run(count)

    def set_extra(self, values: dict) -> None:
        """Exciter inputs (field, supply, extra acceleration) the model has; unchanged ones
        are not sent again."""
        new = {k: v for k, v in values.items()
               if k in self._extra_names and self._extra_last.get(k) != v}
        if new:
            self.fmu.set(**new)
            self._extra_last.update(new)

    def channels(self) -> Sequence[str]:
        return list(self._names)

    def acquire(self, duration: float, interval: float | None = None,
                channels: Sequence[str] | None = None) -> SampleBlock:
        return self.rig.acquire(self, duration, interval, channels)

    def acquire_blocks(self, duration: float, interval: float | None = None,
                       channels: Sequence[str] | None = None,
                       block_samples: int = 65536) -> Iterator[SampleBlock]:
        """The record window as consecutive blocks (``BlockAcquirer``)."""
        return self.rig.acquire_blocks(self, duration, interval, channels, block_samples)

    def samples(self, duration: float, interval: float | None = None) -> int:
        from .window import window_samples

        return window_samples(self, duration, interval)


class RoleChannel:
    """A role bound to ``device.channel`` (``meter = "ak10.u"``) or a channel group."""

    def __init__(self, inst: FmuInstrument, select: str | None) -> None:
        self.inst, self.select = inst, select

    def channels(self) -> Sequence[str]:
        if self.select is None:
            return self.inst.channels()
        return [c for c in self.inst.channels() if c == self.select or c.startswith(self.select + "_")]

    def acquire(self, duration: float, interval: float | None = None,
                channels: Sequence[str] | None = None) -> SampleBlock:
        chans = list(channels) if channels else self.channels()
        return self.inst.acquire(duration, interval, chans)

    def acquire_blocks(self, duration: float, interval: float | None = None,
                       channels: Sequence[str] | None = None,
                       block_samples: int = 65536) -> Iterator[SampleBlock]:
        chans = list(channels) if channels else self.channels()
        return self.inst.acquire_blocks(duration, interval, chans, block_samples)

    def samples(self, duration: float, interval: float | None = None) -> int:
        return self.inst.samples(duration, interval)


def _chain_axes(dev: Device) -> list[np.ndarray]:
    return K.default_chain(dev.axes, dev.axis_vector())

