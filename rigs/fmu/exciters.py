"""The FMU rig's exciters: the ``Exciter`` protocol over one FMU model each.

An exciter turns ``excite(kind, params)`` (SI ``params`` from the plan's ``Excite`` step) into
FMU inputs, answers ``off()`` and the safe state, and contributes inputs to the DUT model
(:meth:`FmuExciter.dut_inputs`): the shaker's excitation, the acoustic pressure, the field in
body axes, the supply voltage. The rig asks every exciter for its DUT inputs whenever the pose or an exciter
changed, so a field commanded in body axes stays fixed in body axes while the DUT turns.

Exciter classes register by FMU model name with :func:`register_exciter`; the FMU rig builds
one per rig-file device whose ``fmu`` names a registered model. A class lists the excitation
``kinds`` it accepts and implements ``_<kind>(params)`` for each; any other kind is a one-line
``CapabilityError``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, ClassVar, Mapping

import numpy as np

from inertest_dsl.errors import CapabilityError, RigError
from inertest_dsl.rigfile import Device

from .slave import FmuInstance

if TYPE_CHECKING:
    from .rig import FmuRig

EXCITERS: dict[str, type["FmuExciter"]] = {}
"""FMU model name -> exciter class (the FMU rig's dispatch table)."""


def register_exciter(model: str):
    """Class decorator: ``cls`` drives the FMU model ``model`` as an ``Exciter``."""

    def deco(cls: type["FmuExciter"]) -> type["FmuExciter"]:
        cls.model = model
        EXCITERS[model] = cls
        return cls

    return deco


class FmuExciter:
    """Base of the FMU exciters: kind dispatch, version counter, safe state.

    Subclasses set ``kinds`` and implement ``_<kind>(params)``, ``off()``, ``refresh()``
    (read the FMU outputs after a step) and optionally ``dut_inputs`` and ``start_values``.
    """

    model: ClassVar[str] = ""
    kinds: ClassVar[tuple[str, ...]] = ()
    settle_timeout: ClassVar[float] = 60.0  # s of virtual time for a command to settle

    def __init__(self, rig: "FmuRig", dev_id: str, device: Device, fmu: FmuInstance,
                 start: Mapping[str, Any]) -> None:
        self.rig, self.id, self.device, self.fmu = rig, dev_id, device, fmu
        self.start = dict(start)
        self.version = 0  # bumped on every change the DUT inputs depend on
        self.active = False
        self.refresh()

    @classmethod
    def start_values(cls, device: Device, seed: int) -> dict[str, Any]:
        """Start values the rig adds to the rig-file parameters (envelope-derived defaults)."""
        return {"par_rng_seed": seed}

    # ------------------------------------------------------------ Exciter protocol
    def excite(self, kind: str, params: Mapping[str, Any]) -> None:
        if kind == "off":
            self.off()
            return
        fn = getattr(self, f"_{kind}", None) if kind in self.kinds else None
        if fn is None:
            raise CapabilityError(f"{self.id} ({self.model}) cannot '{kind}' (it can: "
                                  f"{', '.join(self.kinds + ('off',))})", rig="fmu",
                                  command=kind, status="capability")
        fn(params)
        self.active = True
        self.version += 1

    def off(self) -> None:
        raise NotImplementedError

    # ------------------------------------------------------------ rig side
    def refresh(self) -> None:
        """Read the FMU outputs after a step (the rig calls it)."""

    def settled(self) -> bool:
        return True

    def dut_inputs(self, C_b_l: np.ndarray) -> dict[str, float]:
        """DUT-model inputs (``accel_single_axis`` names) for the body attitude ``C_b_l``."""
        return {}

    def safe_state(self) -> None:
        self.off()

    def _settle(self, what: str) -> None:
        self.rig.advance_until(self.settled, timeout=self.settle_timeout, what=f"{self.id} {what}")


def make_exciter(rig: "FmuRig", dev_id: str, device: Device, model: str,
                 start: dict[str, Any], seed: int) -> FmuExciter:
    """Instantiate the FMU of ``model`` and its registered exciter class."""
    cls = EXCITERS.get(model)
    if cls is None:  # the rig only calls this for registered models
        raise RigError(f"no exciter for FMU model '{model}'", rig="fmu", command="device")
    for k, v in cls.start_values(device, seed).items():
        start.setdefault(k, v)
    fmu = FmuInstance(model, start, dev_id)
    rig.instances.append(fmu)
    return cls(rig, dev_id, device, fmu, start)


__all__ = ["EXCITERS", "FmuExciter", "make_exciter", "register_exciter"]
