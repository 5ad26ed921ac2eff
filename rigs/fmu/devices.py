"""The FMU rig's devices: protocol adapters over one FMU instance each.

:class:`FmuPositioner` (RotaryAxis, RateAxis, Settling over the ``positioner`` FMU),
:class:`FmuChamber` (ThermalChamber over ``climatic_chamber``), :class:`FmuInstrument` and
:class:`RoleChannel` (Acquirer over an instrument FMU, whose record windows
:mod:`rigs.fmu.window` steps). Commands go to the FMU inputs; the rig advances time.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Sequence

import numpy as np

from inertest_dsl import kinematics as K
from inertest_dsl.errors import CapabilityError
from inertest_dsl.rig import SampleBlock
from inertest_dsl.rigfile import Device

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
        self.refresh()

    def refresh(self) -> None:
        self.state = np.asarray(self._read(), dtype=float).reshape(self.n, 4)

    def moving(self) -> bool:
        return bool(np.any(np.abs(self.state[:, 1]) > 1e-12))

    def _axis(self, axis: int) -> int:
        if not 0 <= axis < self.n:
            raise CapabilityError(f"{self.id}: no axis {axis} (the device has {self.n})",
                                  rig="fmu", command="axis", status="axis")
        return axis + 1

    def move_to(self, angle: float, rate: float | None = None, axis: int = 0) -> None:
        k = self._axis(axis)
        self.fmu.set(**{f"cmd_mode_{k}": 0, f"cmd_angle_{k}": float(angle),
                        f"cmd_rate_{k}": float(rate or 0.0)})
        self.rig.advance_until(lambda: bool(self._status()[axis]), timeout=3600.0,
                               what=f"{self.id} move to {math.degrees(angle):.4g} deg")

    def set_rate(self, rate: float, axis: int = 0) -> None:
        k = self._axis(axis)
        self.fmu.set(**{f"cmd_mode_{k}": 1, f"cmd_rate_{k}": float(rate)})
        self.rig.advance_until(lambda: bool(self._status()[self.n + axis]), timeout=600.0,
                               what=f"{self.id} rate {math.degrees(rate):.4g} deg/s")

    def stop(self, axis: int | None = None) -> None:
        """Decelerate ``axis`` (every axis when None); returns when those axes are at rest."""
        axes = [self._axis(axis) - 1] if axis is not None else list(range(self.n))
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
        if model == "accel_single_axis":
            self._names = ["u"]
            self.set_inputs = fmu.setter("f_ref_b_x", "f_ref_b_y", "f_ref_b_z", "omega_b_x",
                                         "omega_b_y", "omega_b_z")
            self.set_temp = fmu.setter("T_case")
        else:
            self._names = ["rate_x", "rate_z", "i_x", "i_z"] if model == "dtg" else \
                ["accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"]
            self.set_inputs = fmu.setter("f_x", "f_y", "f_z", "w_x", "w_y", "w_z")
            self.set_temp = fmu.setter("T")
        self.read = fmu.getter(*self._names)
        self.read_T = fmu.getter("T_sensor") if model == "accel_single_axis" else None

    def channels(self) -> Sequence[str]:
        return list(self._names)

    def acquire(self, duration: float, interval: float | None = None,
                channels: Sequence[str] | None = None) -> SampleBlock:
        return self.rig.acquire(self, duration, interval, channels)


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


def _chain_axes(dev: Device) -> list[np.ndarray]:
    return K.default_chain(dev.axes, dev.axis_vector())

