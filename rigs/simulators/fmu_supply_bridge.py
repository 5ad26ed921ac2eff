"""FMU physics of the virtual lab's supplies: the DUT supply and the Helmholtz coil outputs.

The supply server (:mod:`rigs.simulators.supply_device`) solves each output's operating point
and commands ``output_<n> = (V, I)``; these bridges put it into the FMU rig's models and read
the models' measured values back, so the lab's DUT sees the supply voltage and the coil field
that the FMU rig would compute (true coil constants, residual field, supply sensitivity).
"""

from __future__ import annotations

from typing import Any

from rigs.simulators.fmu_bridge import _Bridged


class SupplyBridge(_Bridged):
    """Output 1 of the supply is the ``power_supply`` FMU's output (cmd_V, cmd_on)."""

    def command(self, name: str, value: Any) -> None:
        b = self.bridge
        with b.lock:
            b.sync()
            if name != "output_1":
                return                        # other outputs of the unit drive nothing modelled
            v, _ = value
            ex = b.rig.exciters[self.id]
            ex.fmu.set(cmd_V=abs(float(v)), cmd_on=abs(float(v)) > 0.0)
            ex.version += 1

    def read(self, name: str) -> float:
        b = self.bridge
        with b.lock:
            b.sync()
            ex = b.rig.exciters[self.id]
            if name == "voltage_1":
                return ex.V_meas
            if name == "current_1":
                return float(ex.fmu.get("meas_I")[0])
            return 0.0


class CoilBridge(_Bridged):
    """Outputs 1..3 drive the ``helmholtz`` FMU's pairs (cmd_I_k, signed by the polarity)."""

    def command(self, name: str, value: Any) -> None:
        b = self.bridge
        with b.lock:
            b.sync()
            if not name.startswith("output_"):
                raise KeyError(name)
            k = int(name[7:])
            if k not in (1, 2, 3):
                return
            _, i = value
            b.rig.exciters[self.id].fmu.set(**{f"cmd_I_{k}": float(i)})

    def read(self, name: str) -> float:
        b = self.bridge
        with b.lock:
            b.sync()
            coils = b.rig.exciters[self.id]
            what, _, n = name.rpartition("_")
            k = int(n)
            if what == "current" and k in (1, 2, 3):
                return float(coils.I_meas[k - 1])
            return 0.0

