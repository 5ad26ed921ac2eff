"""FMU physics of the virtual lab's dynamic equipment: the centrifuge arm behind its controller.

Like :class:`~rigs.simulators.fmu_bridge.TableBridge`, these name the rotary-physics commands
and reads of the protocol servers onto the FMU rig's models, so the lab's DUT sees what the FMU
rig computes from the arm's true state (ω²R with the true radius, gravity, ramps).
"""

from __future__ import annotations

from typing import Any

from rigs.simulators.fmu_bridge import _Bridged


class CentrifugeBridge(_Bridged):
    """Rate-axis physics over the ``centrifuge`` FMU of the bridge's FmuRig (one axis)."""

    def _arm(self):
        return self.bridge.rig.centrifuges[self.id]

    def command(self, name: str, value: Any) -> None:
        b = self.bridge
        with b.lock:
            b.sync()
            arm = self._arm()
            if name == "mode":
                if str(value) != "rate":
                    arm.fmu.set(cmd_mode=0)       # off: decelerate to rest at the stop limit
                else:
                    arm.fmu.set(cmd_rate=arm.true[0], cmd_mode=1)  # hold the present rate
            elif name == "target_rate":
                arm.fmu.set(cmd_mode=1, cmd_rate=float(value))
            elif name == "accel_limit":
                arm.fmu.set(cmd_rate_dot=abs(float(value)))
            elif name == "stop":
                arm.fmu.set(cmd_mode=0)
            elif name == "target_angle":
                raise KeyError(name)              # the arm is not positioned
            else:
                raise KeyError(name)

    def read(self, name: str) -> float:
        b = self.bridge
        with b.lock:
            b.sync()
            arm = self._arm()
            values = {"rate": arm.rate(), "angle": arm.angle(), "accel": float(arm.state[1]),
                      "at_speed": float(arm.rate_stable()), "at_rest": float(arm.settled()),
                      "in_position": float(arm.settled())}
            return values[name]
