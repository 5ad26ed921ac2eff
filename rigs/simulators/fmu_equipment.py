"""FMU physics of the virtual lab's dynamic equipment: the centrifuge arm behind its controller.

Like :class:`~rigs.simulators.fmu_bridge.TableBridge`, these name the rotary-physics commands
and reads of the protocol servers onto the FMU rig's models, so the lab's DUT sees what the FMU
rig computes from the arm's true state (ω²R with the true radius, gravity, ramps).
"""

from __future__ import annotations

from typing import Any

from rigs.simulators.fmu_bridge import TableBridge, _Bridged


class CentrifugeBridge(_Bridged):
    """Rate-axis physics over the ``centrifuge`` FMU of the bridge's FmuRig (one axis).

    The FMU's status outputs reflect a command only after a doStep: at speed and at rest stay
    false until the model has been stepped past the last command.
    """

    t_command = -1.0

    def _arm(self):
        return self.bridge.rig.centrifuges[self.id]

    def command(self, name: str, value: Any) -> None:
        b = self.bridge
        with b.lock:
            b.sync()
            arm = self._arm()
            self.t_command = b.rig.t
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
            fresh = b.rig.t > self.t_command + 1e-9
            values = {"rate": arm.rate(), "angle": arm.angle(), "accel": float(arm.state[1]),
                      "at_speed": float(fresh and arm.rate_stable()),
                      "at_rest": float(fresh and arm.settled()),
                      "in_position": float(fresh and arm.settled())}
            return values[name]


class ServoTableBridge(TableBridge):
    """One positioner axis with servo mode and the crossing latch (the FMU rig's own).

    ``external_source`` n selects the n-th entry of the rig file's ``servo.sources``; mode
    ``external`` slaves the axis to that floated gyro (:meth:`FmuPositioner.servo_from`); any
    other mode or demand leaves servo mode first.
    """

    def __init__(self, *a: Any, **kw: Any) -> None:
        super().__init__(*a, **kw)
        self.source = 1

    def command(self, name: str, value: Any) -> None:
        b = self.bridge
        with b.lock:
            b.sync()
            p = b.rig.positioners[self.id]
            if name == "external_source":
                self.source = int(value)
                return
            if name == "crossing_arm":
                p.crossing_events(float(value), 0.0, axis=self.axis)
                return
            if name == "crossing_disarm":
                p.crossing_events(0.0, 0.0, axis=self.axis, enable=False)
                return
            if name == "mode" and str(value) == "external":
                decl = p.device.servo
                if decl is None or not 1 <= self.source <= len(decl.sources):
                    raise KeyError("external_source")
                dev_id = decl.sources[self.source - 1].split(".", 1)[0]
                p.servo_from(b.rig.instruments[dev_id], axis=self.axis, lock_window=0.0)
                return
            if self.axis in p.servos:
                p.leave_servo(self.axis)
                if name == "mode" and str(value) == "rate":
                    return                  # rate mode at the servo's last rate
        super().command(name, value)

    def read(self, name: str) -> float:
        if name == "servo_locked":
            with self.bridge.lock:
                self.bridge.sync()
                return float(self.axis in self.bridge.rig.positioners[self.id].servos)
        return super().read(name)

    def take_crossings(self) -> list[tuple[int, float, float, int]]:
        with self.bridge.lock:
            self.bridge.sync()
            return self.bridge.rig.positioners[self.id].read_crossings(self.axis)
