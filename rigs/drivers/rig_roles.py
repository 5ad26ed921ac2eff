"""What the executor gets for a role of a driver rig: each driver behind its capability protocol.

A command goes to the driver after the rig's safety poll (:meth:`DriverRig.monitor`); an
acquisition is framed by the rig's kinematic snapshots, so the record carries the measured
angles, rates and temperatures. :meth:`DriverRig.device` picks the adapter for a role.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from inertest_dsl.errors import CapabilityError
from inertest_dsl.rig import SampleBlock

if TYPE_CHECKING:
    from .rig import DriverRig


class ChannelRole:
    """A channel role on a driver acquirer, with method-side channel names."""

    def __init__(self, rig: DriverRig, dev_id: str, driver: Any, select: str | None,
                 aliases: Mapping[str, str]) -> None:
        self.rig, self.id, self.driver, self.select = rig, dev_id, driver, select
        native = list(driver.channels())
        self.to_native = {m: n for m, n in aliases.items() if n in native}
        self.to_native.update({n: n for n in native if n not in self.to_native.values()})

    def channels(self) -> Sequence[str]:
        names = list(self.to_native)
        if self.select is None:
            return names
        return [c for c in names if c == self.select or c.startswith(self.select + "_")]

    def acquire(self, duration: float, interval: float | None = None,
                channels: Sequence[str] | None = None) -> SampleBlock:
        chans = list(channels) if channels else list(self.channels())
        native = [self.to_native[c] for c in chans]
        before = self.rig.kinematic_snapshot()
        block = self.driver.acquire(duration, interval, native)
        after = self.rig.kinematic_snapshot()
        data = {c: np.asarray(block.channels[n]) for c, n in zip(chans, native)}
        return SampleBlock(t=block.t, channels=data,
                           context=self.rig.context(block.t, before, after))


class TrackedRole:
    """A driver behind a role: every call goes to the driver, commands after a safety poll."""

    def __init__(self, rig: DriverRig, dev_id: str, drv: Any) -> None:
        self._rig, self._id, self._drv = rig, dev_id, drv

    def __getattr__(self, name: str) -> Any:
        return getattr(self._drv, name)


class PositionerRole(TrackedRole):
    """RotaryAxis + RateAxis + Settling over a table driver, ``axis`` passed through."""

    def move_to(self, angle: float, rate: float | None = None, axis: int = 0) -> None:
        self._rig.monitor()
        self._drv.move_to(angle, rate, axis=axis)
        self._rig.follow_fields()

    def set_rate(self, rate: float, axis: int = 0) -> None:
        self._rig.monitor()
        self._drv.set_rate(rate, axis=axis)

    def stop(self, axis: int | None = None) -> None:
        self._drv.stop(axis)

    def servo_from(self, source: Any, axis: int = 0, lock_window: float = 60.0) -> None:
        """Servo mode from the analog input the source's pickoff is wired to (the rig file's
        ``servo.sources``: input n is the n-th entry)."""
        decl = self._rig.rigfile.devices[self._id].servo
        fn = getattr(self._drv, "servo_from", None)
        if decl is None or fn is None:
            raise CapabilityError(f"{self._id}: no servo mode on this driver", rig="driver",
                                  command="servo", status="capability")
        src = getattr(source, "id", None)
        inputs = [i for i, s in enumerate(decl.sources, 1) if s.split(".", 1)[0] == src]
        if not inputs:
            raise CapabilityError(f"{self._id}: '{src}' is not wired to the servo amplifier "
                                  f"(sources: {', '.join(decl.sources)})", rig="driver",
                                  command="servo", status="wiring")
        self._rig.monitor()
        fn(inputs[0], axis=axis, lock_window=lock_window)

    def angle(self, axis: int = 0) -> float:
        return self._drv.angle(axis)

    def rate(self, axis: int = 0) -> float:
        return self._drv.rate(axis)

    def settled(self) -> bool:
        fn = getattr(self._drv, "settled", None) or getattr(self._drv, "in_position", None)
        return bool(fn()) if fn else True

    def in_position(self) -> bool:
        return self.settled()

    def rate_stable(self) -> bool:
        fn = getattr(self._drv, "rate_stable", None)
        return bool(fn()) if fn else True


class ExciterRole(TrackedRole):
    """Exciter over a driver (DUT supply, coil supply, vibration controller): a safety poll
    before each command; a coil field is solved at the DUT's attitude."""

    def excite(self, kind: str, params: Mapping[str, Any]) -> None:
        from rigs.drivers.power_supply import ScpiSupplyBase

        if kind != "off":
            self._rig.monitor()
        if isinstance(self._drv, ScpiSupplyBase):
            self._drv.excite(kind, params, self._rig.body_attitude())
        else:
            self._drv.excite(kind, params)

    def off(self) -> None:
        self._drv.off()


class ChamberRole(TrackedRole):
    """ThermalChamber over a chamber driver; a new setpoint lifts the soak guard."""

    def set_temperature(self, setpoint: float, ramp: float | None = None) -> None:
        self._rig.guards.pop(self._id, None)
        self._rig.monitor()
        self._drv.set_temperature(setpoint, ramp)
