"""Rig files (TOML): site, devices with envelopes and bindings, role bindings.

Validated with pydantic; every problem becomes a one-line ``ConfigError`` naming the file, the
key and, where it can be found, the line.
"""

from __future__ import annotations

import hashlib
import math
import re
import tomllib
import warnings
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, \
    model_validator

from . import catalogue
from .errors import ConfigError
from .source import decode_utf8, read_bounded
from .units import UnitError, dims_of_dimension, split_quantity, unit_info

DEVICE_KINDS = catalogue.DEVICE_KINDS
POSITIONER_KINDS = catalogue.kinds_of_family("positioner")
ENVELOPE_KEYS = catalogue.ENVELOPE_KEYS
MAX_AXES = 8  # a positioner with more axes is a typo (and would size every per-axis table)
MAX_RIG_BYTES = 4 * 2**20
RESERVED_KEYS = ("path", "sha256", "text")  # filled in by the loader, not keys of the file


# thermal model of a chamber (air, fixture) and of a DUT's own sensor: key -> dimension
THERMAL_KEYS = {"chamber": {"start": "temperature", "tau_air": "time", "tau_fixture": "time"},
                "dut": {"tau": "time"}}


def _si(text: Any, dimension: str | None, where: str) -> float:
    """``text`` ("10 deg/s") in SI, checked to be of ``dimension``; None takes any unit (or
    none) and scales it without offset, as for a difference such as a noise σ."""
    if not isinstance(text, str):
        raise ValueError(f"{where}: expected a quantity string such as \"10 deg/s\", got {text!r}")
    q = split_quantity(text)
    if q is None:
        raise ValueError(f"{where}: {text!r} is not a number with a unit")
    value, unit = q
    try:
        info = unit_info(unit) if unit else None
    except UnitError:
        raise ValueError(f"{where}: unknown unit {unit!r} in {text!r}") from None
    si = value * info.factor + info.offset if info is not None else value
    if not math.isfinite(si):
        raise ValueError(f"{where}: {text!r} is too large (not a finite number)")
    if info is None:
        if dimension in ("dimensionless", None):
            return value
        raise ValueError(f"{where}: {text!r} has no unit; expected {_a(dimension)}")
    if dimension is None:
        return value * info.factor
    if info.dims != dims_of_dimension(dimension):
        raise ValueError(f"{where}: {text!r} is {_a(info.dimension)}, expected {_a(dimension)}")
    return si


def _a(dimension: str) -> str:
    """``an angular rate``, ``a time``."""
    w = dimension.replace("_", " ")
    return ("an " if w[:1] in "aeiou" else "a ") + w


class Site(BaseModel):
    """Site parameters, SI: latitude and azimuth in rad, gravity in m/s^2."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    latitude: float | None = None
    longitude: float | None = None
    height: float = 0.0
    gravity: float = 9.80665
    gravity_u: float = 1e-2
    azimuth: float = 0.0

    @field_validator("latitude", "longitude", "azimuth", mode="before")
    @classmethod
    def _angle(cls, v: Any, info) -> float:
        return _si(v, "angle", f"site.{info.field_name}")

    @field_validator("gravity", "gravity_u", mode="before")
    @classmethod
    def _g(cls, v: Any, info) -> float:
        return _si(v, "acceleration", f"site.{info.field_name}")

    @field_validator("height", mode="before")
    @classmethod
    def _h(cls, v: Any, info) -> float:
        return _si(v, "length", "site.height")


class DriverBinding(BaseModel):
    """``driver = { transport = "scpi", dialect = "acutrol", resource = "..." }``.

    The dialect says which driver speaks to the device and over which transport; ``transport``
    states it in the rig file for the reader. ``kind`` is its old name (accepted, with a
    :class:`RigFileWarning` from :func:`load_rig`).
    """

    model_config = ConfigDict(extra="allow", frozen=True)
    transport: Literal[catalogue.TRANSPORTS] | None = None  # type: ignore[valid-type]
    resource: str | None = None
    dialect: str | dict | None = None

    @model_validator(mode="before")
    @classmethod
    def _old_kind(cls, v: Any) -> Any:
        if isinstance(v, dict) and "kind" in v:  # load_rig has warned with the file's line
            v = dict(v)
            v.setdefault("transport", v.pop("kind"))
        return v


class Prior(BaseModel):
    """A model parameter's unit-to-unit spread (``inertest predict``), SI like truth files:
    ``{ sd = ... }`` normal about the truth-file value or ``mean``, ``{ low, high }`` uniform."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    sd: float | None = Field(None, ge=0.0, allow_inf_nan=False)
    mean: float | None = Field(None, allow_inf_nan=False)
    low: float | None = Field(None, allow_inf_nan=False)
    high: float | None = Field(None, allow_inf_nan=False)

    @model_validator(mode="after")
    def _shape(self) -> "Prior":
        if self.sd is not None and self.low is None and self.high is None:
            return self
        if self.low is not None and self.high is not None and self.sd is None \
                and self.mean is None:
            if not self.low < self.high:
                raise ValueError(f"low {self.low!r} is not below high {self.high!r}")
            return self
        raise ValueError("expected { sd = ... }, { mean = ..., sd = ... } or "
                         "{ low = ..., high = ... }")


AXIS_NAMES = {1: ("main",), 2: ("outer", "inner"), 3: ("outer", "middle", "inner")}


class ServoDecl(BaseModel):
    """``[devices.X.servo]``: an axis that can run slaved to a gyro pickoff (servo mode).

    ``axis`` names the axis (``main``, ``outer``, ``inner``...), ``sources`` the channels
    (``device.channel``) wired to the servo amplifier, ``lock_tol`` the pickoff band of lock.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    axis: str = "main"
    sources: tuple[str, ...] = ()
    polarity: Literal["negative"] = "negative"
    lock_tol: float = 0.01
    lock_window: float = 60.0

    @field_validator("lock_tol", "lock_window", mode="before")
    @classmethod
    def _quantity(cls, v: Any, info) -> float:
        dim = {"lock_tol": "voltage", "lock_window": "time"}[info.field_name]
        return _si(v, dim, f"servo.{info.field_name}")


class CrossingReaderDecl(BaseModel):
    """``[devices.X.crossing_reader]``: the optical angle reader that timestamps crossings."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    axis: str = "main"
    steps: tuple[float, ...] = ()
    timestamp_jitter: float = 0.0
    mark_accuracy: float = 0.0

    @field_validator("steps", mode="before")
    @classmethod
    def _steps(cls, v: Any) -> tuple:
        if not isinstance(v, list) or not v:
            raise ValueError("crossing_reader.steps: expected a list of angles such as "
                             "[\"1 deg\", \"10 deg\"]")
        out = tuple(_si(x, "angle", "crossing_reader.steps") for x in v)
        if any(x <= 0 for x in out):
            raise ValueError("crossing_reader.steps: every step must be > 0")
        return out

    @field_validator("timestamp_jitter", "mark_accuracy", mode="before")
    @classmethod
    def _quantity(cls, v: Any, info) -> float:
        dim = {"timestamp_jitter": "time", "mark_accuracy": "angle"}[info.field_name]
        return _si(v, dim, f"crossing_reader.{info.field_name}")


class Device(BaseModel):
    """One device: kind, envelope (SI floats), binding and model/driver options."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    kind: Literal[DEVICE_KINDS]  # type: ignore[valid-type]
    axes: int = Field(1, ge=0, le=MAX_AXES)
    spindle: Literal["horizontal", "vertical"] | None = None
    axis: tuple[float, float, float] | None = None
    fmu: str | None = None
    driver: DriverBinding | None = None
    truth: str | None = None
    channels: tuple[str, ...] = ()
    noise: dict[str, float] = Field(default_factory=dict)  # per-sample σ by channel group, SI
    envelope: dict[str, float | tuple[float, float]] = Field(default_factory=dict)
    settle: float | None = None
    parameters: dict[str, float | int | bool | str] = Field(default_factory=dict)
    identity: dict[str, str] = Field(default_factory=dict)
    safe_temperature: float | None = None
    sim: dict[str, Any] = Field(default_factory=dict)  # loopback-simulator options
    thermal: dict[str, float] = Field(default_factory=dict)  # soak-prediction model, SI
    priors: dict[str, Prior] = Field(default_factory=dict)  # truth draws of inertest predict


    servo: ServoDecl | None = None  # servo (gyrostabilizer) mode of one axis
    crossing_reader: CrossingReaderDecl | None = None  # angle-crossing timestamps of one axis

    @model_validator(mode="after")
    def _axis_names(self) -> "Device":
        names = AXIS_NAMES.get(self.axes, ())
        for what, decl in (("servo", self.servo), ("crossing_reader", self.crossing_reader)):
            if decl is None:
                continue
            if self.kind not in POSITIONER_KINDS:
                raise ValueError(f"{what}: only a positioner has a {what.replace('_', ' ')}")
            if decl.axis not in names:
                raise ValueError(f"{what}.axis: {decl.axis!r} is not an axis of this device "
                                 f"(axes: {', '.join(names) or 'none'})")
        return self

    def axis_number(self, name: str) -> int | None:
        """0-based index of the named axis, or None."""
        names = AXIS_NAMES.get(self.axes, ())
        return names.index(name) if name in names else None

    @field_validator("envelope", mode="before")
    @classmethod
    def _envelope(cls, v: Any) -> dict:
        if not isinstance(v, dict):
            raise ValueError("envelope must be a table")
        out: dict[str, Any] = {}
        for key, val in v.items():
            if key not in ENVELOPE_KEYS:
                raise ValueError(f"envelope.{key}: unknown envelope key (known: "
                                 f"{', '.join(sorted(ENVELOPE_KEYS))})")
            dim, shape = ENVELOPE_KEYS[key].dimension, ENVELOPE_KEYS[key].shape
            if shape == "range":
                if not (isinstance(val, list) and len(val) == 2):
                    raise ValueError(f"envelope.{key}: expected [min, max], got {val!r}")
                lo, hi = (_si(x, dim, f"envelope.{key}") for x in val)
                if lo > hi:
                    raise ValueError(f"envelope.{key}: min {val[0]!r} is above max {val[1]!r}")
                out[key] = (lo, hi)
            else:
                out[key] = _si(val, dim, f"envelope.{key}")
        return out

    @field_validator("noise", mode="before")
    @classmethod
    def _noise(cls, v: Any) -> dict:
        """``noise = { accel = "3e-4 V" }``: the DUT's per-sample noise prior, output units."""
        if not isinstance(v, dict):
            raise ValueError("noise must be a table of channel group = \"sigma unit\"")
        return {key: _si(str(val), None, f"noise.{key}") for key, val in v.items()}

    @field_validator("thermal", mode="before")
    @classmethod
    def _thermal(cls, v: Any, info) -> dict:
        """Chamber ``start``/``tau_air``/``tau_fixture``, a DUT's ``tau`` (docs/rig-files.md)."""
        if not isinstance(v, dict):
            raise ValueError("thermal must be a table")
        keys = THERMAL_KEYS["chamber" if info.data.get("kind") == "climatic_chamber" else "dut"]
        out = {}
        for key, val in v.items():
            if key not in keys:
                raise ValueError(f"thermal.{key}: unknown key for this kind (known: "
                                 f"{', '.join(sorted(keys))})")
            out[key] = _si(val, keys[key], f"thermal.{key}")
            if keys[key] == "time" and not 0.0 <= out[key] < math.inf:
                raise ValueError(f"thermal.{key}: {val!r} must be a finite time >= 0")
        return out

    @field_validator("settle", "safe_temperature", mode="before")
    @classmethod
    def _quantity(cls, v: Any, info) -> float:
        dim = {"settle": "time", "safe_temperature": "temperature"}[info.field_name]
        return _si(v, dim, info.field_name)

    def axis_vector(self) -> tuple[float, float, float]:
        """Positioner axis in the base frame at zero."""
        if self.axis is not None:
            return self.axis
        if self.kind == "dividing_head" or self.spindle == "horizontal":
            return (0.0, 1.0, 0.0)
        return (0.0, 0.0, 1.0)


class RigFile(BaseModel):
    """A validated rig file."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    name: str = ""
    site: Site = Field(default_factory=Site)
    devices: dict[str, Device] = Field(default_factory=dict)
    roles: dict[str, str] = Field(default_factory=dict)
    resources: dict[str, str] = Field(default_factory=dict)  # driver resource overrides by device
    path: str = ""
    sha256: str = ""
    text: str = Field(default="", exclude=True, repr=False)

    def line_of(self, *keys: str) -> int:
        """Best-effort line number of ``[devices.<id>]`` or a key inside it."""
        return locate(self.text, keys)

    def where(self, *keys: str) -> str:
        line = self.line_of(*keys)
        return f"{self.path}:{line}" if line else self.path

    def bound(self, role: str) -> tuple[str, Device] | None:
        target = self.roles.get(role)
        if target is None:
            return None
        dev_id = target.split(".", 1)[0]
        dev = self.devices.get(dev_id)
        return (dev_id, dev) if dev is not None else None


def locate(text: str, keys: tuple[str, ...]) -> int:
    if not text or not keys:
        return 0
    lines = text.splitlines()
    table = ".".join(keys[:2]) if keys[0] == "devices" and len(keys) >= 2 else keys[0]
    rest = keys[2:] if keys[0] == "devices" else keys[1:]
    header = re.compile(r"^\s*\[\s*" + re.escape(table).replace(r"\.", r"\s*\.\s*") + r"\s*\]")
    start = next((i for i, ln in enumerate(lines) if header.match(ln)), None)
    if start is None:
        if len(keys) == 1:  # a top-level key, before the first table
            for i, ln in enumerate(lines):
                if re.match(r"^\s*\[", ln):
                    break
                if re.match(r"^\s*" + re.escape(keys[0]) + r"\s*=", ln):
                    return i + 1
        return 0
    if not rest:
        return start + 1
    for key in reversed(rest):  # the innermost key, else its table (inline tables)
        for i in range(start + 1, len(lines)):
            ln = lines[i]
            if re.match(r"^\s*\[", ln) and not re.match(r"^\s*\[\s*" + re.escape(table), ln):
                break
            if re.match(r"^\s*" + re.escape(key) + r"\s*=", ln):
                return i + 1
    return start + 1


def load_rig(path: str | Path) -> RigFile:
    """Read and validate a rig file; raise ``ConfigError`` with one line on any problem."""
    p = Path(path)
    try:
        raw = read_bounded(p, MAX_RIG_BYTES)
        text = decode_utf8(raw)
    except OSError as e:
        raise ConfigError(f"{path}: cannot read rig file ({e.strerror})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"\(at line (\d+), column \d+\)", str(e))
        where = f"{path}:{m.group(1)}" if m else str(path)
        raise ConfigError(f"{where}: not valid TOML: {e}") from None
    except RecursionError:
        raise ConfigError(f"{path}: not valid TOML: arrays or tables nested too deeply") from None
    data = dict(data)
    for key in RESERVED_KEYS:
        if key in data:
            line = locate(text, (key,))
            raise ConfigError(f"{path}:{line}: {key}: not a rig file key (the loader fills it in)"
                              if line else f"{path}: {key}: not a rig file key")
    _warn_old_keys(data, str(path), text)
    rig_name = data.pop("name", p.stem)
    if not isinstance(rig_name, str):
        raise ConfigError(f"{path}:{locate(text, ('name',))}: name: expected a string, "
                          f"got {rig_name!r}")
    try:
        rig = RigFile(name=rig_name, path=str(path), sha256=hashlib.sha256(raw).hexdigest(),
                      text=text, **data)
    except ValidationError as e:
        err = e.errors()[0]
        parts = [str(x) for x in err["loc"] if not str(x).startswith("function-")]
        msg = err["msg"].removeprefix("Value error, ")
        inner = re.match(r"envelope\.(\w+): ", msg)
        if inner and parts[-1:] == ["envelope"]:  # name the envelope key and find its line
            parts.append(inner.group(1))
            msg = msg[inner.end():]
        else:  # validators repeat the key ("site.latitude: ..."): say it once
            for n in range(len(parts), 0, -1):
                prefix = ".".join(parts[-n:]) + ": "
                if msg.startswith(prefix):
                    msg = msg[len(prefix):]
                    break
        loc = ".".join(parts)
        keys = tuple(parts)
        line = locate(text, keys)
        where = f"{path}:{line}" if line else str(path)
        raise ConfigError(f"{where}: {loc}: {msg}") from None
    for role, target in rig.roles.items():
        dev_id = target.split(".", 1)[0]
        if dev_id not in rig.devices:
            line = locate(text, ("roles", role))
            raise ConfigError(f"{path}:{line}: roles.{role}: device '{dev_id}' is not defined "
                              f"(devices: {', '.join(sorted(rig.devices)) or 'none'})")
    _check_dialects(rig, text, str(path))
    return rig


def _check_dialects(rig: RigFile, text: str, path: str) -> None:
    """An unknown dialect is a mistake of the rig file: say so now, not when the run starts.

    The dialects ship with the drivers (``rigs.dialects``); imported only here and only when
    installed, so the core stays importable without them.
    """
    bound = [(d, dev.driver) for d, dev in rig.devices.items() if dev.driver is not None
             and isinstance(dev.driver.dialect, str)]
    if not bound:
        return
    try:
        from rigs.dialects import resolve_dialect
    except ImportError:
        return
    for dev_id, driver in bound:
        line = locate(text, ("devices", dev_id, "dialect")) or locate(text, ("devices", dev_id))
        where = f"{path}:{line}" if line else path
        try:
            resolve_dialect(driver.model_dump(exclude_none=True), f"{where}: devices.{dev_id}")
        except ConfigError as e:
            msg = str(e).splitlines()[0]
            if "unknown dialect" in msg:
                shipped = re.search(r"\(shipped: [^)]*\)", msg)
                msg = (f"{where}: devices.{dev_id}.driver.dialect: unknown dialect "
                       f"'{driver.dialect}'" + (f" {shipped.group(0)}" if shipped else ""))
            raise ConfigError(msg) from None


class RigFileWarning(FutureWarning):
    """A rig file uses a deprecated spelling (shown to users by default)."""


def _warn_old_keys(data: dict, path: str, text: str) -> None:
    devices = data.get("devices")
    if not isinstance(devices, dict):
        return
    for dev_id, dev in devices.items():
        driver = dev.get("driver") if isinstance(dev, dict) else None
        if isinstance(driver, dict) and "kind" in driver:
            line = locate(text, ("devices", str(dev_id), "driver")) or 1
            warnings.warn_explicit(f"devices.{dev_id}.driver: 'kind' is the old name of "
                                   f"'transport' (write transport = {driver['kind']!r})",
                                   RigFileWarning, path, line)


def rig_schema() -> dict:
    """JSON Schema of the rig file (``inertest schema rig``)."""
    schema = RigFile.model_json_schema()
    schema["properties"].pop("path", None)
    schema["properties"].pop("sha256", None)
    schema["properties"].pop("text", None)  # the file's own text, not a key of it
    schema["title"] = "inertest rig file"
    from .rig_schema import build

    return build(schema)
