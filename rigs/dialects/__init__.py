"""Vendor dialects as data: command templates, reply parsers, error queues, register maps.

A dialect is a TOML file in this folder (``acutrol.toml``, ``watlow-f4t.toml``, ...) or an
inline table in a rig file's ``driver`` binding. Both validate against :class:`DialectSpec`
(pydantic v2, unknown keys rejected); a bad dialect is a one-line ``ConfigError`` naming the
file and the key. Drivers (``rigs/drivers``) and loopback simulators (``rigs/simulators``)
read the *same* spec, so the tests exercise exactly the bytes a real unit would receive.

Templates are ``str.format`` strings over ``{value}`` (already converted from SI to the
command's ``unit``), ``{axis}``, ``{loop}``, ``{mode}``, ``{n}``. Reply parsers are regexes
with a named group ``value`` (more groups allowed), read in the command's ``unit``.
"""

from __future__ import annotations

import copy
import re
import string
import tomllib
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from inertest_dsl.catalogue import DIALECT_CLASSES, TRANSPORTS
from inertest_dsl.errors import ConfigError
from rigs.dialects.units import check_unit

DIALECT_DIR = Path(__file__).resolve().parent

#: verbs a dialect of each kind may define (a typo is an error, not a silently unused entry)
VERBS: dict[str, frozenset[str]] = {
    "rate_table": frozenset({
        "identify", "lockout", "unlock", "interlock_open", "interlock_reset", "interlock_close",
        "interlock_status", "set_mode", "move_to", "set_rate", "set_accel", "read_angle",
        "read_rate", "read_accel", "in_position", "stop", "estop", "home", "servo_on",
        "servo_off", "format",
        # centrifuges behind a rate-table controller
        "at_speed", "at_rest",
        # servo (external-input) mode and the crossing latch of a servo table
        "external_source", "servo_locked", "crossing_arm", "crossing_disarm", "crossing_read",
        "read_time"}),
    "chamber": frozenset({
        "identify", "set_temperature", "read_temperature", "read_setpoint",
        "read_out_temperature", "set_ramp", "run", "stop", "hold", "set_mode", "read_mode",
        "alarms", "keyprotect", "ramp_off"}),
    "dmm": frozenset({
        "identify", "reset", "clear", "configure_dc", "nplc", "trigger_source", "trigger_count",
        "sample_source", "sample_timer", "sample_count", "init", "trigger", "fetch", "abort",
        "opc", "read"}),
    "imu": frozenset({"identify", "start", "stop"}),
    "power_supply": frozenset({
        "identify", "reset", "clear", "select", "set_voltage", "set_current", "set_ovp",
        "ovp_on", "output_on", "output_off", "polarity", "read_voltage", "read_current",
        "ovp_tripped", "clear_protection"}),
    "shaker": frozenset({  # vibration controllers (rigs/drivers/shaker.py)
        "identify", "clear", "set_frequency", "set_level", "start_sine", "set_f_start",
        "set_f_stop", "set_sweep_rate", "start_sweep", "select_profile", "set_rms",
        "start_random", "shock_shape", "shock_peak", "shock_duration", "start_shock", "abort",
        "level_reached", "status", "read_control", "read_frequency"}),
    "acoustic": frozenset({  # sound-level controllers (rigs/drivers/acoustic.py)
        "identify", "clear", "set_band_low", "set_band_high", "set_band_count",
        "set_band_freq", "set_band_spl", "set_shape", "set_spl", "start", "abort",
        "level_reached", "status", "read_spl"}),
}


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Command(_Strict):
    """One verb: what to send, what comes back, in which device unit."""

    send: str | list[str]
    reply: str | None = None          # regex with a named group ``value``: this verb is a query
    unit: str | None = None           # device unit of {value} and of the parsed reply
    expect: str | None = None         # ack regex overriding io.ack ("" = empty acknowledgement)
    no_reply: bool = False            # the device answers nothing (plain SCPI write)
    idempotent: bool = True           # safe to resend after a transport error
    sim_reply: str | None = None      # template the simulator answers with (fields: value, ...)
    timeout_s: float | None = None
    verified: bool | None = None      # overrides the file-level flag for this verb
    note: str = ""

    @field_validator("unit")
    @classmethod
    def _unit(cls, v: str | None) -> str | None:
        return None if v is None else check_unit(v)

    @field_validator("reply", "expect")
    @classmethod
    def _regex(cls, v: str | None) -> str | None:
        if v is not None:
            re.compile(v)
        return v

    @property
    def sends(self) -> list[str]:
        return [self.send] if isinstance(self.send, str) else list(self.send)


class IoSpec(_Strict):
    """Framing and timing of a line-oriented transport."""

    write_termination: str = "\n"
    read_termination: str = "\n"
    prompt: str | None = None          # a line that ends every reply (Aerosmith ``>``)
    reply_prefix_bytes: int = 0        # bytes stripped from each reply (Acutrol TCP: 8)
    ack: str | None = None             # regex every non-query command answers with; None: silent
    encoding: str = "ascii"
    timeout_s: float = 2.0
    default_port: int | None = None
    after_mode_change_s: float = 0.0   # device seconds to wait after a mode command
    command_pause_s: float = 0.0       # device seconds between startup-sequence commands
    check_errors: Literal["always", "on_nak", "never"] = "on_nak"


class ErrorSpec(_Strict):
    """How the device reports errors: an error queue, inline NAK replies, or both."""

    query: Command | None = None       # reply groups ``code`` and/or ``text``
    no_error: str = r"^\+?0$"          # regex on the code (or the text) meaning "no error"
    nak: str | None = None             # regex recognising a refusal reply (groups code/text)
    sim_nak: str | None = None         # template the simulator sends on refusal ({code}, {text})
    interlock: str | None = None       # regex on "code text" that means an interlock
    codes: dict[str, str] = Field(default_factory=dict)        # code -> text
    sim_codes: dict[str, str] = Field(default_factory=dict)    # simulator: error kind -> code
    max_drain: int = 10


class RegisterSpec(_Strict):
    """One Modbus quantity: address, encoding, scaling, access."""

    address: int = Field(ge=0, le=65535)
    type: Literal["int16", "uint16", "int32", "uint32", "float32"] = "int16"
    scale: float = 1.0                 # implied decimals: engineering = raw / scale
    word_order: Literal["big", "little"] = "big"
    read: Literal["holding", "input"] = "holding"
    write: Literal["single", "multiple"] | None = None
    unit: str | None = None
    loop_stride: int = 0
    values: dict[str, int] = Field(default_factory=dict)   # enum tokens
    note: str = ""

    @field_validator("unit")
    @classmethod
    def _unit(cls, v: str | None) -> str | None:
        return None if v is None else check_unit(v)

    @property
    def width(self) -> int:
        return 1 if self.type in ("int16", "uint16") else 2


class AlarmSpec(_Strict):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)
    reg: str = Field(alias="register")
    ok_values: list[int]
    kind: Literal["fault", "interlock"] = "fault"
    text: str = ""


class SettleSpec(_Strict):
    tolerance: float = 0.001           # in the unit of read_angle
    hold_s: float = 0.5                # device seconds
    poll_s: float = 0.05
    timeout_s: float = 60.0
    in_position_value: str | None = None   # reply of ``in_position`` meaning "in position"


class DialectSpec(_Strict):
    """A vendor dialect. See the module docstring and ``docs/rig-files.md``."""

    name: str
    kind: Literal[DIALECT_CLASSES]  # type: ignore[valid-type]  # the device class
    transport: Literal[TRANSPORTS]  # type: ignore[valid-type]
    verified: bool
    source: str
    notes: str = ""
    aliases: list[str] = Field(default_factory=list)
    identity: dict[str, str] = Field(default_factory=dict)   # simulator identity fields
    io: IoSpec = IoSpec()
    modes: dict[str, str] = Field(default_factory=dict)
    commands: dict[str, Command] = Field(default_factory=dict)
    sequences: dict[str, list[str]] = Field(default_factory=dict)
    errors: ErrorSpec = ErrorSpec()
    registers: dict[str, RegisterSpec] = Field(default_factory=dict)
    actions: dict[str, list[tuple[str, int]]] = Field(default_factory=dict)
    alarms: list[AlarmSpec] = Field(default_factory=list)
    settle: SettleSpec = SettleSpec()
    options: dict[str, Any] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _cross_check(self) -> "DialectSpec":
        verbs = VERBS[self.kind]
        for verb in self.commands:
            if verb not in verbs:
                raise ValueError(f"commands.{verb}: unknown verb for kind {self.kind!r}")
        for seq, steps in self.sequences.items():
            for step in steps:
                if step not in self.commands:
                    raise ValueError(f"sequences.{seq}: {step!r} is not a defined command")
        for name, writes in self.actions.items():
            for reg, _ in writes:
                if reg not in self.registers:
                    raise ValueError(f"actions.{name}: register {reg!r} is not defined")
        for a in self.alarms:
            if a.reg not in self.registers:
                raise ValueError(f"alarms: register {a.reg!r} is not defined")
        for verb, cmd in self.commands.items():
            for t in cmd.sends:
                for _, field, _, _ in string.Formatter().parse(t):
                    if field is not None and field not in TEMPLATE_FIELDS:
                        raise ValueError(f"commands.{verb}.send: unknown field {{{field}}}")
        return self

    def command(self, verb: str) -> Command:
        try:
            return self.commands[verb]
        except KeyError:
            raise KeyError(f"dialect {self.name!r} has no command {verb!r}") from None

    def is_verified(self, verb: str) -> bool:
        cmd = self.commands.get(verb)
        return self.verified if cmd is None or cmd.verified is None else cmd.verified


TEMPLATE_FIELDS = frozenset({"value", "axis", "loop", "mode", "n", "text", "code"})


def _one_line(err: ValidationError, source: str) -> ConfigError:
    e = err.errors()[0]
    loc = ".".join(str(p) for p in e["loc"])
    msg = e["msg"].removeprefix("Value error, ")
    return ConfigError(f"{source}: {loc}: {msg}" if loc else f"{source}: {msg}")


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def validate_dialect(data: dict[str, Any], source: str = "<inline>") -> DialectSpec:
    """Validate a dialect table; a bad one raises a one-line ``ConfigError``."""
    try:
        return DialectSpec.model_validate(data)
    except ValidationError as err:
        raise _one_line(err, source) from None


def _index() -> dict[str, Path]:
    idx: dict[str, Path] = {}
    for path in sorted(DIALECT_DIR.glob("*.toml")):
        idx[path.stem] = path
        with path.open("rb") as fh:
            for alias in tomllib.load(fh).get("aliases", []):
                idx[alias] = path
    return idx


def available() -> list[str]:
    """Names of the shipped dialect files."""
    return sorted(p.stem for p in DIALECT_DIR.glob("*.toml"))


def _raw(name_or_path: str | Path) -> tuple[dict[str, Any], str]:
    path = Path(name_or_path)
    if path.suffix != ".toml":
        idx = _index()
        key = str(name_or_path)
        path = idx.get(key) or idx.get(key.replace("_", "-")) or DIALECT_DIR / f"{key}.toml"
    if not path.exists():
        raise ConfigError(f"{name_or_path}: dialect: unknown dialect (shipped: {', '.join(available())})")
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh), str(path)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def load_dialect(name_or_path: str | Path) -> DialectSpec:
    """Load a shipped dialect by name or alias (``acutrol``, ``watlow_f4t_modbus``) or a path."""
    data, source = _raw(name_or_path)
    return validate_dialect(data, source)


_SHORTHAND = ("registers", "actions", "alarms", "modes", "io", "errors", "settle")


def resolve_dialect(driver: dict[str, Any], source: str = "<rig file>") -> DialectSpec:
    """The dialect of a rig-file ``driver`` binding.

    ``dialect`` is a shipped name or an inline table; ``map`` overrides commands per verb
    (a string is shorthand for ``{send = ...}``), and ``registers``/``actions``/``alarms``/
    ``modes``/``io``/``errors``/``settle`` given next to it override the dialect's tables.
    """
    ref = driver.get("dialect")
    if isinstance(ref, dict):
        data, where = ref, f"{source}: driver.dialect"
    elif isinstance(ref, str):
        data, where = _raw(ref)[0], f"{source}: driver (dialect {ref!r})"
    else:
        raise ConfigError(f"{source}: driver.dialect: required (a name or an inline table)")
    over: dict[str, Any] = {}
    if "map" in driver:
        over["commands"] = {k: ({"send": v} if isinstance(v, str) else v)
                            for k, v in driver["map"].items()}
    for key in _SHORTHAND:
        if key in driver:
            over[key] = driver[key]
    return validate_dialect(_merge(data, over) if over else data, where)


def features(driver: dict[str, Any], source: str = "<rig file>") -> frozenset[str]:
    """What a binding's dialect can do beyond the basics of its class: ``servo`` (an
    external-input mode that slaves an axis to an analog input) and ``crossings`` (a latch of
    angle-crossing timestamps with a controller-time query)."""
    spec = resolve_dialect(driver, source)
    out = set()
    if "external" in spec.modes and "external_source" in spec.commands:
        out.add("servo")
    if all(v in spec.commands for v in ("crossing_arm", "crossing_read", "read_time")):
        out.add("crossings")
    return frozenset(out)


# ---------------------------------------------------------------- template helpers

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def template_regex(template: str) -> re.Pattern[str]:
    """A regex that matches what ``template.format(...)`` produces (used by simulators)."""
    out, seen = ["^"], set()
    for literal, field, spec, _ in string.Formatter().parse(template):
        out.append(r"\s*".join(re.escape(part) for part in literal.split(" ")))
        if field is None:
            continue
        pat = _NUM if (spec and spec[-1:] in "fgeEd") or field in ("value", "axis", "loop", "n") \
            else r"[A-Za-z_ ]+?"
        out.append(f"(?P<{field}>{pat})" if field not in seen else f"(?P={field})")
        seen.add(field)
    out.append(r"\s*$")
    return re.compile("".join(out), re.IGNORECASE)
