"""The FMU rig's exciters: the ``Exciter`` protocol over one FMU model each.

An exciter turns ``excite(kind, params)`` (SI ``params`` from the plan's ``Excite`` step) into
FMU inputs, answers ``off()`` and the safe state, and contributes inputs to the DUT model
(:meth:`FmuExciter.dut_inputs`): the shaker's excitation, the acoustic pressure, the field in
body axes, the supply voltage, an extra acceleration. The rig asks every exciter for its DUT
inputs whenever the pose or an exciter changed, so a field commanded in body axes stays fixed
in body axes while the DUT turns.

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


@register_exciter("helmholtz")
class FmuCoils(FmuExciter):
    """Three-axis Helmholtz coils: ``field B along <body axis>`` held fixed in body axes.

    The coil frame is the rig's lab frame (pair 1 east, 2 north, 3 up). The currents solve
    I_k = (B^l_k - B_amb,k) / K_k with the *nominal* coil constants and the nominal ambient
    field taken as nulled (``par_coil_constant_k`` of the rig file); the model's true constants
    (``par_coil_constant_error_k``) and residual ambient field (``par_B_amb_k``) make the true
    field the DUT sees.
    """

    kinds = ("field",)

    def __init__(self, *a, **kw) -> None:
        self._read = None
        self.B_body: np.ndarray | None = None  # the commanded field in body axes, T
        self._C_key: bytes | None = None
        super().__init__(*a, **kw)

    def refresh(self) -> None:
        if self._read is None:
            self._read = self.fmu.getter(*[f"true_B_{k}" for k in (1, 2, 3)],
                                         *[f"meas_I_{k}" for k in (1, 2, 3)],
                                         "sts_field_settled")
        v = self._read()
        B = np.asarray(v[:3], dtype=float)
        if getattr(self, "B_lab", None) is None or not np.array_equal(B, self.B_lab):
            self.version += 1
        self.B_lab = B
        self.I_meas = np.asarray(v[3:6], dtype=float)
        self._settled = bool(v[6])

    def settled(self) -> bool:
        return self._settled

    def constants(self) -> np.ndarray:
        return np.array([float(self.start.get(f"par_coil_constant_{k}", 1e-4)) for k in (1, 2, 3)])

    def _field(self, params: Mapping[str, Any]) -> None:
        B = float(params["field"])
        axis = np.asarray(params["axis"], dtype=float)
        self.B_body = B * axis / np.linalg.norm(axis)
        self._C_key = None
        self.follow(self.rig.body_attitude(), settle=True)

    def follow(self, C_b_l: np.ndarray, settle: bool = False) -> None:
        """Re-solve the currents so that the body-axis field stays fixed (after a move)."""
        if self.B_body is None:
            return
        key = np.asarray(C_b_l).tobytes()
        if key == self._C_key:
            return
        self._C_key = key
        I = (np.asarray(C_b_l) @ self.B_body) / self.constants()
        self.fmu.set(**{f"cmd_I_{k + 1}": float(I[k]) for k in range(3)})
        if settle:
            self._settle("field")

    def off(self) -> None:
        self.B_body = None
        self._C_key = None
        self.fmu.set(cmd_I_1=0.0, cmd_I_2=0.0, cmd_I_3=0.0)
        self.active = False
        self.version += 1
        self._settle("off")

    def dut_inputs(self, C_b_l: np.ndarray) -> dict[str, float]:
        self.follow(C_b_l)
        Bb = np.asarray(C_b_l).T @ self.B_lab
        return {"B_b_x": float(Bb[0]), "B_b_y": float(Bb[1]), "B_b_z": float(Bb[2])}


@register_exciter("power_supply")
class FmuSupply(FmuExciter):
    """The DUT's programmable supply: ``voltage V`` and ``off``. It starts at the rig file's
    ``cmd_V`` (the DUT's nominal supply), which is also its safe level."""

    kinds = ("voltage",)

    def __init__(self, *a, **kw) -> None:
        self._read = None
        super().__init__(*a, **kw)
        self.safe_voltage = float(self.start.get("cmd_V", 0.0))

    def refresh(self) -> None:
        if self._read is None:
            self._read = self.fmu.getter("true_V", "meas_V", "sts_settled")
        v = self._read()
        if getattr(self, "V_true", None) != float(v[0]):
            self.version += 1
        self.V_true, self.V_meas, self._settled = float(v[0]), float(v[1]), bool(v[2])

    def settled(self) -> bool:
        return self._settled

    def _voltage(self, params: Mapping[str, Any]) -> None:
        self.fmu.set(cmd_V=float(params["voltage"]), cmd_on=True)
        self._settle("voltage")

    def off(self) -> None:
        self.fmu.set(cmd_on=False)
        self.active = False
        self.version += 1
        self._settle("off")

    def safe_state(self) -> None:
        """Back to the safe level (the DUT stays powered at it)."""
        self.fmu.set(cmd_V=self.safe_voltage, cmd_on=True)
        self.version += 1
        self._settle("safe level")

    def dut_inputs(self, C_b_l: np.ndarray) -> dict[str, float]:
        return {"V_supply": self.V_true, "power_on": self.V_true > 0.0}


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


__all__ = ["EXCITERS", "FmuCoils", "FmuExciter", "FmuSupply", "make_exciter",
           "register_exciter"]
