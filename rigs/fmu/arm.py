"""The FMU rig's centrifuge: ``RateAxis`` and ``Settling`` over the ``centrifuge`` FMU.

The arm runs in rate mode (``spin``), its readbacks and true state come from the model; the rig
computes what a DUT mounted on the arm sees (:func:`inertest_dsl.kinematics.centrifuge_pose`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from inertest_dsl.errors import CapabilityError
from inertest_dsl.rigfile import Device

from .slave import FmuInstance

if TYPE_CHECKING:
    from .rig import FmuRig

_NAMES = ("true_rate", "true_rate_dot", "true_angle", "true_radius", "meas_rate", "stage_rate",
          "stage_angle", "sts_at_speed", "sts_stopped")


def centrifuge_start(device: Device, seed: int) -> dict[str, Any]:
    """Start values from the rig file's envelope (radius, rate ceiling, spin-up limit)."""
    env = device.envelope
    out: dict[str, Any] = {"par_rng_seed": seed}
    if env.get("radius"):
        out["par_radius"] = float(env["radius"])
    if env.get("rate"):
        out["par_rate_max"] = float(env["rate"])
    if env.get("accel"):
        out["par_rate_dot_max"] = float(env["accel"])
        out["par_rate_dot_stop"] = float(env["accel"])
    return out


class FmuCentrifuge:
    """RateAxis + Settling over the ``centrifuge`` FMU (one axis: the arm)."""

    n = 1

    def __init__(self, rig: "FmuRig", dev_id: str, device: Device, fmu: FmuInstance) -> None:
        self.rig, self.id, self.device, self.fmu = rig, dev_id, device, fmu
        self._read = fmu.getter(*_NAMES)
        self.state = np.zeros(len(_NAMES))
        self.refresh()

    def refresh(self) -> None:
        self.state = np.asarray(self._read(), dtype=float)

    # true state, for the rig's kinematics
    @property
    def true(self) -> tuple[float, float, float, float, float, float]:
        """(rate, rate_dot, angle, radius, stage_rate, stage_angle)."""
        s = self.state
        return float(s[0]), float(s[1]), float(s[2]), float(s[3]), float(s[5]), float(s[6])

    def moving(self) -> bool:
        return not bool(self.state[8])

    def _axis(self, axis: int | None) -> None:
        if axis not in (0, None):
            raise CapabilityError(f"{self.id}: no axis {axis} (a centrifuge has one)", rig="fmu",
                                  command="axis", status="axis")

    def set_rate(self, rate: float, axis: int = 0) -> None:
        self._axis(axis)
        self.fmu.set(cmd_mode=1, cmd_rate=float(rate))
        self.rig.advance_until(self.rate_stable, timeout=3600.0,
                               what=f"{self.id} spin {math.degrees(rate):.6g} deg/s")

    def stop(self, axis: int | None = None) -> None:
        self._axis(axis)
        self.fmu.set(cmd_mode=0)
        self.rig.advance_until(self.settled, timeout=3600.0, what=f"{self.id} stop")

    def rate(self, axis: int = 0) -> float:
        self._axis(axis)
        return float(self.state[4])

    def angle(self, axis: int = 0) -> float:
        self._axis(axis)
        return float(self.state[2])

    def counter_rotate(self, on: bool) -> None:
        """Counter-rotating stage on the arm at minus the arm rate (gyro tests)."""
        self.fmu.set(cmd_stage_mode=1 if on else 0)

    def settled(self) -> bool:
        return bool(self.state[8])

    def in_position(self) -> bool:
        return self.settled()

    def rate_stable(self) -> bool:
        return bool(self.state[7])

    def safe_state(self) -> None:
        if self.moving() or int(self.fmu.get("cmd_mode")[0]) != 0:
            self.stop()
