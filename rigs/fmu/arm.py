"""The FMU rig's centrifuge: ``RateAxis`` and ``Settling`` over the ``centrifuge`` FMU.

The arm runs in rate mode (``spin``), its readbacks and true state come from the model; the rig
computes what a DUT mounted on the arm sees (:func:`inertest_dsl.kinematics.centrifuge_pose`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from inertest_dsl import kinematics as K
from inertest_dsl.errors import CapabilityError
from inertest_dsl.rigfile import Device

from .slave import FmuInstance

if TYPE_CHECKING:
    from .rig import FmuRig

STAGE_RATE = math.radians(30.0)  # rad/s, fixture-stage indexing without a commanded rate
POLL = 0.1  # s, time step while the stage turns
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


def arm_pose_series(rig: "FmuRig", arm: "FmuCentrifuge", dt: np.ndarray):
    """f^b, ω^b of the DUT on the arm at times ``dt`` after now (arm angle advancing at the
    present rate): per sample, so that the Earth rate through a horizontal axis turns."""
    rate, rate_dot, theta, radius, stage_rate, stage_angle = arm.true
    tilt = float(arm.fmu.get("par_tilt")[0]) if rig._arm_tilt is None else rig._arm_tilt
    rig._arm_tilt = tilt
    site = rig.rigfile.site
    C_b = arm.mounted(rig.C_b_p)
    f = np.empty((len(dt), 3))
    w = np.empty((len(dt), 3))
    for j, d in enumerate(dt):
        f[j], w[j], _ = K.centrifuge_pose(rate, rate_dot, radius, theta + rate * d, C_b,
                                          site.gravity, site.latitude or 0.0, tilt,
                                          stage_angle + stage_rate * d, stage_rate)
    return f, w


class FmuCentrifuge:
    """RateAxis + Settling over the ``centrifuge`` FMU (one axis: the arm)."""

    n = 1

    def __init__(self, rig: "FmuRig", dev_id: str, device: Device, fmu: FmuInstance) -> None:
        self.rig, self.id, self.device, self.fmu = rig, dev_id, device, fmu
        self._read = fmu.getter(*_NAMES)
        self.stage_index = 0.0  # rad, the fixture stage's index (move_to)
        eps = float(fmu.get("par_mount_tilt")[0])
        # C6: the DUT's mount turned by eps about the stage's tangential axis
        self.mount_error = K.rot((0.0, 1.0, 0.0), eps) if eps else None
        self.refresh()

    def mounted(self, C_b_p: np.ndarray) -> np.ndarray:
        """The DUT's true mount on the stage: the planned ``C_b_p`` with the misalignment C6."""
        return C_b_p if self.mount_error is None else self.mount_error @ C_b_p

    def refresh(self) -> None:
        self.state = np.asarray(self._read(), dtype=float)
        self.state[6] += self.stage_index  # the stage angle: counter-rotation plus index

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

    def move_to(self, angle: float, rate: float | None = None, axis: int = 0) -> None:
        """Index the fixture stage on the arm to ``angle`` about the spin axis (a motorised
        stage; it may turn while the arm spins). The index adds to the counter-rotation."""
        self._axis(axis)
        rate = abs(rate) if rate else STAGE_RATE
        dt = abs(angle - self.stage_index) / rate
        self.state[6] += float(angle) - self.stage_index
        self.stage_index = float(angle)
        if dt > 0:
            self.rig.advance(dt, POLL)

    def stage_angle(self) -> float:
        """The fixture stage's index angle (rad)."""
        return self.stage_index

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
