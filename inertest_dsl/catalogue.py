"""The device-kind catalogue: everything the core knows about a kind of laboratory device.

One entry per device kind says which method roles it can fill, which language verbs a role of
that kind accepts (and the verbs' operand types), which envelope keys describe it and in which
dimension, which FMU model and variable conventions simulate it, and when it is made safe. The
rig-file loader, the checker, the fake rig and the dialect validator read this module; nothing
else lists device kinds.

Three words stay apart: a **device kind** (``rate_table``, this catalogue), a driver binding's
**transport** (``scpi``, how bytes reach the device) and a dialect's **device class**
(``rate_table | chamber | dmm | imu``, which driver speaks the dialect).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Literal

# ---------------------------------------------------------------- verbs of the language

@dataclass(frozen=True)
class Operand:
    """One operand of a device verb: its name in the AST, its type and how messages call it."""

    name: str
    type: str  # a dimension name (``angular_rate``), or string, body_axis, amplitude (a
    # quantity with pk/pkpk/rms), rate_or_acceleration, spectrum (a name or band levels)
    what: str


@dataclass(frozen=True)
class Verb:
    """A device statement of the language (``move head to 90 deg``)."""

    name: str
    operands: tuple[Operand, ...] = ()

    def operand(self, name: str) -> Operand | None:
        return next((o for o in self.operands if o.name == name), None)


def _verb(name: str, *operands: tuple[str, str, str]) -> Verb:
    return Verb(name, tuple(Operand(*o) for o in operands))


VERBS: dict[str, Verb] = {v.name: v for v in (
    _verb("move", ("angle", "angle", "the angle"), ("rate", "angular_rate", "the rate")),
    _verb("rate", ("rate", "angular_rate", "the rate"), ("duration", "time", "the duration")),
    _verb("stop"),
    _verb("servo", ("source", "string", "the servo source")),
    # the spin level is a rate or a centripetal acceleration: its builder decides
    _verb("spin", ("level", "rate_or_acceleration", "the level"),
          ("duration", "time", "the duration")),
    _verb("sine", ("frequency", "frequency", "the frequency"),
          ("amplitude", "amplitude", "the amplitude"), ("duration", "time", "the duration")),
    _verb("sweep", ("f_start", "frequency", "the start frequency"),
          ("f_stop", "frequency", "the stop frequency"),
          ("amplitude", "amplitude", "the amplitude"),
          ("sweep_rate", "sweep_rate", "the sweep rate")),
    _verb("random", ("profile", "string", "the profile"),
          ("amplitude", "amplitude", "the amplitude"), ("duration", "time", "the duration")),
    _verb("shock", ("shape", "string", "the pulse shape"), ("peak", "acceleration", "the peak"),
          ("duration", "time", "the pulse duration")),
    _verb("off"),
    _verb("field", ("field", "magnetic_field", "the field"), ("axis", "body_axis", "the axis")),
    # the spectrum is a shape name or a list of band levels: its builder decides
    _verb("level", ("level", "sound_level", "the level"),
          ("spectrum", "spectrum", "the band spectrum"), ("duration", "time", "the duration")),
    _verb("voltage", ("voltage", "voltage", "the voltage"), ("duration", "time", "the duration")),
    _verb("temperature", ("setpoint", "temperature", "the setpoint"),
          ("ramp", "temperature_rate", "the ramp")),
    _verb("soak", ("within", "temperature", "the tolerance"), ("over", "time", "the window"),
          ("timeout", "time", "the timeout")),
)}

# ---------------------------------------------------------------- envelope keys

@dataclass(frozen=True)
class EnvelopeKey:
    """``[devices.X.envelope]`` key: its dimension and whether it is a ``[min, max]`` range."""

    name: str
    dimension: str
    shape: Literal["range", "max"]


ENVELOPE_KEYS: dict[str, EnvelopeKey] = {k.name: k for k in (
    EnvelopeKey("angle", "angle", "range"),
    EnvelopeKey("rate", "angular_rate", "max"),
    EnvelopeKey("accel", "angular_acceleration", "max"),
    EnvelopeKey("angle_accuracy", "angle", "max"),
    EnvelopeKey("temperature", "temperature", "range"),
    EnvelopeKey("ramp", "temperature_rate", "max"),
    EnvelopeKey("stability", "temperature", "max"),
    EnvelopeKey("acceleration", "acceleration", "max"),
    EnvelopeKey("radius", "length", "max"),
    EnvelopeKey("frequency", "frequency", "range"),
    EnvelopeKey("force", "force", "max"),
    EnvelopeKey("displacement", "length", "max"),
    EnvelopeKey("velocity", "velocity", "max"),
    EnvelopeKey("moving_mass", "mass", "max"),
    EnvelopeKey("field", "magnetic_field", "max"),
    EnvelopeKey("level", "sound_level", "max"),
    EnvelopeKey("sample_rate", "frequency", "max"),
    EnvelopeKey("input_range", "acceleration", "max"),
    EnvelopeKey("rate_range", "angular_rate", "max"),
    EnvelopeKey("voltage", "voltage", "range"),
    EnvelopeKey("current", "current", "max"),
)}

# ---------------------------------------------------------------- FMU conventions

@dataclass(frozen=True)
class FmuConvention:
    """How the shipped FMU of a kind names its variables (``{k}`` is the 1-based axis).

    ``commands`` are inputs the rig sets, ``readings`` what a driver would also read,
    ``truth`` the simulated true state, ``status`` the predicates; ``par_*`` are start values.
    """

    model: str
    commands: tuple[str, ...] = ()
    readings: tuple[str, ...] = ()
    truth: tuple[str, ...] = ()
    status: tuple[str, ...] = ()


_POSITIONER_FMU = FmuConvention(
    "positioner", commands=("cmd_mode_{k}", "cmd_angle_{k}", "cmd_rate_{k}", "cmd_accel_{k}"),
    readings=("meas_angle_{k}", "meas_rate_{k}"),
    truth=("true_angle_{k}", "true_rate_{k}", "true_accel_{k}"),
    status=("sts_in_position_{k}", "sts_rate_stable_{k}"))
_CHAMBER_FMU = FmuConvention(
    "climatic_chamber", commands=("cmd_T_set", "cmd_ramp"),
    readings=("meas_T_air", "meas_T_out", "meas_T_set"),
    truth=("true_T_air", "true_T_out", "true_T_wall"), status=("sts_ramp_done",))
_ACCEL_FMU = FmuConvention(
    "accel_single_axis", commands=("f_ref_b_x", "f_ref_b_y", "f_ref_b_z", "omega_b_x",
                                   "omega_b_y", "omega_b_z", "T_case"),
    readings=("u", "T_sensor"))
_GYRO_FMU = FmuConvention(
    "rate_gyro", commands=("omega_b_x", "omega_b_y", "omega_b_z", "f_b_x", "f_b_y", "f_b_z",
                           "T_case", "power_on", "run_index"),
    readings=("u", "T_sensor"), status=("saturated",))
_FLOATED_GYRO_FMU = FmuConvention(
    "floated_gyro", commands=("f_x", "f_y", "f_z", "w_x", "w_y", "w_z", "T", "mode", "i_cmd"),
    readings=("i_tm", "omega_ind", "u_po"), truth=("omega_float", "beta"))
_CENTRIFUGE_FMU = FmuConvention(
    "centrifuge", commands=("cmd_mode", "cmd_rate", "cmd_rate_dot", "cmd_stage_mode"),
    readings=("meas_rate",),
    truth=("true_rate", "true_rate_dot", "true_angle", "true_radius", "stage_rate",
           "stage_angle"),
    status=("sts_at_speed", "sts_stopped"))
_HELMHOLTZ_FMU = FmuConvention(
    "helmholtz", commands=("cmd_I_{k}",), readings=("meas_I_{k}",), truth=("true_I_{k}",
                                                                            "true_B_{k}"),
    status=("sts_field_settled",))
_SUPPLY_FMU = FmuConvention(
    "power_supply", commands=("cmd_V", "cmd_on"), readings=("meas_V", "meas_I"),
    truth=("true_V",), status=("sts_settled",))
_IMU_FMU = FmuConvention(
    "imu_triads", commands=("f_x", "f_y", "f_z", "w_x", "w_y", "w_z", "T"),
    readings=("accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"))
_OPTICAL_FMU = FmuConvention(
    "optical_gyro", commands=("f_x", "f_y", "f_z", "w_x", "w_y", "w_z", "T"),
    readings=("omega_out", "counts"), truth=("dtheta", "h_nom"))
_DTG_FMU = FmuConvention(
    "dtg", commands=("f_x", "f_y", "f_z", "w_x", "w_y", "w_z", "T"),
    readings=("rate_x", "rate_z", "i_x", "i_z"))
_GYRO_BLOCK_FMU = FmuConvention(
    "gyro_block", commands=("f_x", "f_y", "f_z", "w_x", "w_y", "w_z", "T"),
    readings=("gyro_x", "gyro_y", "gyro_z"))

# ---------------------------------------------------------------- device kinds

Family = Literal["positioner", "centrifuge", "exciter", "chamber", "supply", "monitor",
                 "stand", "channel"]

#: safe-state order by family: exciters stop first, then what turns, then the chamber
SAFE_ORDER: dict[str, int] = {"exciter": 0, "centrifuge": 0, "positioner": 1, "stand": 1,
                              "chamber": 2, "supply": 3, "monitor": 4, "channel": 4}


@dataclass(frozen=True)
class DeviceKind:
    """One kind of device.

    Attributes
    ----------
    name : str
        The kind as written in a rig file (``kind = "rate_table"``) and, when ``role_kind``, in
        a method's rig block (``table : rate_table``).
    family : str
        What the kind is (positioner, chamber, channel...): fake rigs and the safe-state order
        go by family.
    serves : frozenset of str
        Method role kinds a device of this kind can fill (a rate table can stand in for a
        rotary table).
    verbs : tuple of str
        Language verbs (:data:`VERBS`) a role of this kind accepts.
    param_types : tuple of str
        Procedure parameter types a role of this kind can be passed as (``rotary_axis``).
    envelope : tuple of str
        The envelope keys (:data:`ENVELOPE_KEYS`) that describe the kind.
    aliases : tuple of str
        Other role-kind names that mean this kind in a method (``channel`` is a ``daq``).
    role_kind : bool
        Whether a method may declare a role of this kind.
    fmu : FmuConvention or None
        The shipped FMU model and its variable names.
    dialect_class : str or None
        The dialect device class whose drivers speak to it.
    """

    name: str
    family: Family
    serves: frozenset[str]
    verbs: tuple[str, ...] = ()
    param_types: tuple[str, ...] = ()
    envelope: tuple[str, ...] = ()
    aliases: tuple[str, ...] = ()
    role_kind: bool = True
    fmu: FmuConvention | None = None
    dialect_class: str | None = None

    @property
    def safe_order(self) -> int:
        return SAFE_ORDER[self.family]

    @property
    def records(self) -> bool:
        """A role of this kind can ``record``."""
        return self.family == "channel"

    @property
    def carries_dut(self) -> bool:
        """A DUT can be mounted on it (``mount dut on head``)."""
        return self.family == "positioner"


_POS_ENV = ("angle", "rate", "accel", "angle_accuracy")
_SHAKE_ENV = ("frequency", "acceleration", "force", "displacement", "velocity", "moving_mass")
_TABLE_VERBS = ("move", "rate", "stop", "servo")
_TABLE_PARAMS = ("rotary_axis", "positioner", "rate_axis")
_EXCITE = ("sine", "sweep", "random", "shock", "off")
_CHANNEL_ROLES = frozenset({"voltmeter", "daq", "channel", "imu"})


def _k(name: str, family: Family, serves=(), **kw) -> DeviceKind:
    return DeviceKind(name, family, frozenset(serves) | {name} if kw.get("role_kind", True)
                      else frozenset(serves), **kw)


def _table(name: str, serves: set[str], params: tuple[str, ...] = ()) -> DeviceKind:
    """A rotary/rate table: every table kind has the same verbs, envelope and FMU model."""
    return _k(name, "positioner", serves, verbs=_TABLE_VERBS, param_types=_TABLE_PARAMS + params,
              envelope=_POS_ENV, fmu=_POSITIONER_FMU, dialect_class="rate_table")


KINDS: dict[str, DeviceKind] = {k.name: k for k in (
    _k("dividing_head", "positioner", {"rotary_table"}, verbs=("move", "stop"),
       param_types=("rotary_axis", "positioner"), envelope=_POS_ENV, fmu=_POSITIONER_FMU,
       dialect_class="rate_table"),
    _table("rotary_table", {"dividing_head", "table_1axis", "rate_table"}),
    _table("table_1axis", {"rotary_table", "dividing_head", "rate_table"}),
    _table("table_2axis", {"rotary_table", "rate_table"}, ("servo_table", "two_axis_table")),
    _table("table_3axis", {"rotary_table", "rate_table", "table_2axis"},
           ("servo_table", "two_axis_table")),
    _table("rate_table", {"rotary_table", "table_1axis"}),
    # move: index the fixture stage on the arm (about the spin axis), e.g. 45 deg steps
    _k("centrifuge", "centrifuge", verbs=("spin", "stop", "move"), param_types=("centrifuge",),
       envelope=("rate", "acceleration", "radius", "accel"), fmu=_CENTRIFUGE_FMU,
       dialect_class="rate_table"),
    _k("shaker", "exciter", verbs=_EXCITE, param_types=("shaker",), envelope=_SHAKE_ENV,
       dialect_class="shaker"),
    _k("vibro_centrifuge", "exciter", {"centrifuge", "shaker"}, verbs=("spin",) + _EXCITE,
       param_types=("shaker",), envelope=("rate", "radius") + _SHAKE_ENV),
    _k("shock_machine", "exciter", {"shaker"}, verbs=_EXCITE, param_types=("shaker",),
       envelope=("acceleration",)),
    _k("helmholtz", "exciter", verbs=("field", "off"), param_types=("coils",),
       envelope=("field", "current"), fmu=_HELMHOLTZ_FMU, dialect_class="power_supply"),
    _k("rocking_stand", "stand", envelope=("angle", "rate")),
    _k("acoustic", "exciter", verbs=("level", "off"), param_types=("acoustic",),
       envelope=("level", "frequency"), dialect_class="acoustic"),
    _k("climatic_chamber", "chamber", verbs=("temperature", "soak"), param_types=("chamber",),
       envelope=("temperature", "ramp", "stability"), fmu=_CHAMBER_FMU,
       dialect_class="chamber"),
    _k("power_supply", "supply", verbs=("voltage", "off"), param_types=("supply",),
       envelope=("voltage", "current"), fmu=_SUPPLY_FMU, dialect_class="power_supply"),
    _k("daq", "channel", _CHANNEL_ROLES, param_types=("channel",), envelope=("sample_rate",),
       aliases=("channel",), dialect_class="dmm"),
    _k("voltmeter", "channel", _CHANNEL_ROLES, param_types=("channel",),
       envelope=("sample_rate",), dialect_class="dmm"),
    _k("ambient_monitor", "monitor"),
    _k("accelerometer", "channel", _CHANNEL_ROLES, role_kind=False, param_types=("channel",),
       envelope=("input_range", "sample_rate"), fmu=_ACCEL_FMU, dialect_class="imu"),
    _k("imu", "channel", _CHANNEL_ROLES, param_types=("channel",),
       envelope=("input_range", "rate_range", "sample_rate"), fmu=_IMU_FMU, dialect_class="imu"),
    _k("gyro", "channel", _CHANNEL_ROLES, role_kind=False, param_types=("channel",),
       envelope=("rate_range", "sample_rate"), fmu=_GYRO_FMU, dialect_class="imu"),
    _k("floated_gyro", "channel", _CHANNEL_ROLES, role_kind=False, param_types=("channel",),
       envelope=("rate_range", "sample_rate"), fmu=_FLOATED_GYRO_FMU),
    # optical gyros: one FMU model, gyro_type 0 (fibre-optic) or 1 (ring laser) by the kind
    _k("fog", "channel", _CHANNEL_ROLES, role_kind=False, param_types=("channel",),
       envelope=("rate_range", "sample_rate"), fmu=_OPTICAL_FMU, dialect_class="imu"),
    _k("rlg", "channel", _CHANNEL_ROLES, role_kind=False, param_types=("channel",),
       envelope=("rate_range", "sample_rate"), fmu=_OPTICAL_FMU, dialect_class="imu"),
    # two-axis dynamically tuned gyro in torque feedback (sensitive axes x, z; spin axis y)
    _k("dtg", "channel", _CHANNEL_ROLES, role_kind=False, param_types=("channel",),
       envelope=("input_range", "rate_range", "sample_rate"), fmu=_DTG_FMU,
       dialect_class="imu"),
    # block (triad) of mechanical gyros, each with its own axes and drifts; channels gyro_x/y/z
    _k("gyro_block", "channel", _CHANNEL_ROLES, role_kind=False, param_types=("channel",),
       envelope=("input_range", "rate_range", "sample_rate"), fmu=_GYRO_BLOCK_FMU,
       dialect_class="imu"),
)}

#: device kinds in catalogue order (the rig file's ``kind`` values)
DEVICE_KINDS: tuple[str, ...] = tuple(KINDS)

#: role-kind alias -> the device kind it names
ALIASES: dict[str, str] = {a: k.name for k in KINDS.values() for a in k.aliases}

#: dialect device classes (``kind`` of a dialect file), in the order the dialects list them
DIALECT_CLASSES: tuple[str, ...] = ("rate_table", "chamber", "dmm", "imu", "power_supply",
                                    "shaker", "acoustic")

#: transports of a driver binding (``driver = { transport = "scpi", ... }``)
TRANSPORTS: tuple[str, ...] = ("scpi", "ascii", "modbus", "udp")


@dataclass(frozen=True)
class ParamType:
    """A procedure parameter type that takes a role (``head : rotary_axis``)."""

    name: str
    default_kind: str  # the role kind assumed when a library file is checked without a rig
    what: str = ""


PARAM_TYPES: dict[str, ParamType] = {p.name: p for p in (
    ParamType("rotary_axis", "dividing_head", "a positioner axis that turns to angles"),
    ParamType("rate_axis", "rate_table", "a positioner axis that turns at rates"),
    ParamType("positioner", "rotary_table", "any positioner"),
    ParamType("two_axis_table", "table_2axis", "a two- or three-axis table"),
    ParamType("servo_table", "table_2axis", "a table with an axis in servo mode and an angle "
                                            "reader (servo-mode gyro schemes)"),
    ParamType("channel", "daq", "a measurement channel"),
    ParamType("chamber", "climatic_chamber", "a climatic chamber"),
    ParamType("centrifuge", "centrifuge", "a centrifuge"),
    ParamType("shaker", "shaker", "a shaker or shock machine"),
    ParamType("coils", "helmholtz", "a Helmholtz coil set"),
    ParamType("acoustic", "acoustic", "an acoustic source"),
    ParamType("supply", "power_supply", "a programmable power supply of the DUT"),
    ParamType("role", "acoustic", "a role of any kind"),
)}


def kind(name: str) -> DeviceKind | None:
    """The device kind named ``name`` (a rig-file kind or a role-kind alias), else None."""
    k = KINDS.get(name)
    return k if k is not None else KINDS.get(ALIASES.get(name, ""))


@functools.cache
def role_kinds() -> tuple[str, ...]:
    """Names a method's rig block may use as role kinds."""
    return tuple(k.name for k in KINDS.values() if k.role_kind) + tuple(ALIASES)


@functools.cache
def devices_for_role(role_kind: str) -> frozenset[str]:
    """Device kinds that can fill a role of ``role_kind``."""
    return frozenset(k.name for k in KINDS.values() if role_kind in k.serves)


@functools.cache
def roles_with_verb(verb: str) -> frozenset[str]:
    """Role kinds whose roles accept ``verb``."""
    return frozenset(r for r in role_kinds() if verb in kind(r).verbs)  # type: ignore[union-attr]


@functools.cache
def roles_for_param(param_type: str) -> frozenset[str]:
    """Role kinds that can be passed as a procedure parameter of ``param_type``."""
    if param_type == "role":
        return frozenset(role_kinds())
    return frozenset(r for r in role_kinds()
                     if param_type in kind(r).param_types)  # type: ignore[union-attr]


def family(name: str) -> str | None:
    """The family of a device kind or role-kind alias (``rate_table`` -> ``positioner``)."""
    k = kind(name)
    return k.family if k is not None else None


@functools.cache
def kinds_of_family(*families: str) -> frozenset[str]:
    return frozenset(k.name for k in KINDS.values() if k.family in families)


def safe_state_order(kinds: dict[str, str]) -> list[str]:
    """Device ids sorted for ``safe_state``: exciters, then positioners, then chambers."""
    return sorted(kinds, key=lambda d: SAFE_ORDER.get(family(kinds[d]) or "", 9))


@functools.cache
def kinds_of_dialect_class(device_class: str) -> frozenset[str]:
    return frozenset(k.name for k in KINDS.values() if k.dialect_class == device_class)


__all__ = ["ALIASES", "DEVICE_KINDS", "DIALECT_CLASSES", "DeviceKind", "ENVELOPE_KEYS",
           "EnvelopeKey", "FmuConvention", "KINDS", "Operand", "PARAM_TYPES", "ParamType",
           "SAFE_ORDER", "TRANSPORTS", "VERBS", "Verb", "devices_for_role", "family", "kind",
           "kinds_of_dialect_class", "kinds_of_family", "role_kinds", "roles_for_param",
           "roles_with_verb", "safe_state_order"]
