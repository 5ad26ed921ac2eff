"""Units at the edge: DSL unit text -> SI float and a named dimension (pint underneath).

The registry is built from scratch (no pint defaults) because the DSL's symbols differ from
pint's: ``g`` is standard gravity, not the gram; angles carry their own dimension so that an
angular rate (rad/s) is never confused with a frequency (1/s).
"""

from __future__ import annotations

import atexit
import functools
import math
import re
from dataclasses import astuple, dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pint

_DEFINITIONS = """
meter = [length] = m
second = [time] = s
kilogram = [mass] = kg
kelvin = [temperature] = K
ampere = [current] = A
radian = [angle] = rad
octave = [octave] = oct
decibel = [level] = dB
dB_SPL = [sound_level]
relative_humidity = [humidity]
degree_Celsius = kelvin; offset: 273.15 = degC
delta_degC = kelvin
degree = 0.017453292519943295 * radian = deg
arcminute = degree / 60 = arcmin
arcsecond = arcminute / 60 = arcsec
revolution = 6.283185307179586 * radian = rev
minute = 60 * second = min
hour = 3600 * second = h
ms = 1e-3 * second
us = 1e-6 * second
rpm = revolution / minute
hertz = 1 / second = Hz
kHz = 1000 * hertz
cpm = hertz / 60
mm = 1e-3 * meter
um = 1e-6 * meter
g = 9.80665 * meter / second ** 2
mg = 1e-3 * g
ug = 1e-6 * g
newton = kilogram * meter / second ** 2 = N
watt = newton * meter / second = W
kW = 1000 * watt
volt = watt / ampere = V
mV = 1e-3 * volt
uV = 1e-6 * volt
mA = 1e-3 * ampere
uA = 1e-6 * ampere
tesla = kilogram / ampere / second ** 2 = T
mT = 1e-3 * tesla
uT = 1e-6 * tesla
nT = 1e-9 * tesla
pascal = newton / meter ** 2 = Pa
kPa = 1000 * pascal
hPa = 100 * pascal
mmHg = 133.322387415 * pascal
percent = 0.01
ppm = 1e-6
percent_RH = 0.01 * relative_humidity
"""

# SI dimensionality (as a sorted tuple) -> dimension name used by the checker and messages.
_NAMED = {
    "time": "[time]",
    "angle": "[angle]",
    "angular_rate": "[angle]/[time]",
    "angular_acceleration": "[angle]/[time]**2",
    "acceleration": "[length]/[time]**2",
    "velocity": "[length]/[time]",
    "length": "[length]",
    "temperature": "[temperature]",
    "temperature_rate": "[temperature]/[time]",
    "frequency": "1/[time]",
    "voltage": "[mass]*[length]**2/[time]**3/[current]",
    "current": "[current]",
    "magnetic_field": "[mass]/[current]/[time]**2",
    "pressure": "[mass]/[length]/[time]**2",
    "force": "[mass]*[length]/[time]**2",
    "mass": "[mass]",
    "power": "[mass]*[length]**2/[time]**3",
    "sweep_rate": "[octave]/[time]",
    "level": "[level]",
    "sound_level": "[sound_level]",
    "humidity": "[humidity]",
    "torquer_scale": "[angle]/[time]/[current]",
    "dimensionless": "",
}


@functools.lru_cache(maxsize=1)
def registry() -> "pint.UnitRegistry":
    """The pint registry of the DSL's units (built on the first conversion the memo lacks)."""
    import pint

    reg = pint.UnitRegistry(None, autoconvert_offset_to_baseunit=True, cache_folder=None)
    for line in _DEFINITIONS.strip().splitlines():
        reg.define(line)
    return reg


@functools.lru_cache(maxsize=1)
def _named_dims() -> dict[tuple, str]:
    reg = registry()
    out = {}
    for name, expr in _NAMED.items():
        dims = reg.get_dimensionality(expr) if expr else reg.Quantity(1).dimensionality
        out[_key(dims)] = name
    return out


def _key(dims) -> tuple:
    return tuple(sorted((str(k), float(v)) for k, v in dict(dims).items()))


class UnitError(ValueError):
    """The unit text is not a unit inertest knows."""


_ID = re.compile(r"[A-Za-z_µ][A-Za-z_0-9µ]*")


def _to_pint(text: str) -> tuple[str, bool]:
    """Translate DSL unit text into a pint expression; also report whether it is absolute degC."""
    t = text.strip().replace("°", "deg").replace("µ", "u").replace("·", "*")
    t = t.replace("%RH", "percent_RH").replace("%", "percent")
    t = re.sub(r"√\(([^)]*)\)", r"(\1)**0.5", t)
    t = re.sub(r"√([A-Za-z_]+)", r"(\1)**0.5", t)
    t = re.sub(r"sqrt\(([^)]*)\)", r"(\1)**0.5", t)
    t = t.replace("^", "**")
    ids = _ID.findall(t)
    absolute_c = ids == ["degC"]
    if "degC" in ids and not absolute_c:
        t = re.sub(r"\bdegC\b", "delta_degC", t)  # a compound with degC is a difference (K/min)
    return t, absolute_c


@dataclass(frozen=True)
class UnitInfo:
    """SI conversion of one unit text: ``si = value * factor + offset``."""

    text: str
    factor: float
    offset: float
    dimension: str  # a name of _NAMED, or the raw SI dimensionality
    si_unit: str
    dims: tuple = ()  # comparable SI dimensionality


# Building the pint registry costs ~0.4 s of start-up, so conversions are remembered across
# runs in the user cache (inertest_dsl/user_cache.py), keyed by this file, the pint install and
# the definitions: a check whose units were all seen before never imports pint.
_memo: dict | None = None
_memo_dirty = False


def _memo_key() -> str:
    from importlib.util import find_spec

    from . import user_cache

    try:
        spec = find_spec("pint")
        pint_file = spec.origin if spec is not None else ""
    except (ImportError, ValueError):
        pint_file = ""
    files = user_cache.files_fingerprint([__file__] + ([pint_file] if pint_file else []))
    return user_cache.key_of("units", _DEFINITIONS, sorted(_NAMED.items()), files)


def _memory() -> dict:
    global _memo
    if _memo is None:
        from . import user_cache

        key = _memo_key()
        stored = user_cache.load("units", key)
        _memo = {"key": key, "info": {}, "dims": {}}
        if isinstance(stored, dict) and set(stored) >= {"info", "dims"}:
            _memo["info"].update(stored["info"])
            _memo["dims"].update(stored["dims"])
    return _memo


def _remember(table: str, text: str, value) -> None:
    global _memo_dirty
    mem = _memory()
    mem[table][text] = value
    if not _memo_dirty:
        _memo_dirty = True
        atexit.register(_save_memo)


def _save_memo() -> None:
    global _memo_dirty
    if _memo is None or not _memo_dirty:
        return
    from . import user_cache

    key = _memo["key"]
    stored = user_cache.load("units", key)  # another process may have added entries meanwhile
    info, dims = {}, {}
    if isinstance(stored, dict) and set(stored) >= {"info", "dims"}:
        info.update(stored["info"])
        dims.update(stored["dims"])
    info.update(_memo["info"])
    dims.update(_memo["dims"])
    user_cache.store("units", key, {"info": info, "dims": dims})
    _memo_dirty = False


@functools.lru_cache(maxsize=4096)
def unit_info(text: str) -> UnitInfo:
    """Parse ``text`` (``deg/s``, ``mV/(deg/s)``, ``degC``, ``deg/√h``); raise UnitError."""
    mem = _memory()["info"]
    if text in mem:
        known = mem[text]
        if known is None:
            raise UnitError(f"unknown unit '{text}'")
        return UnitInfo(*known)
    try:
        info = _unit_info_pint(text)
    except UnitError:
        _remember("info", text, None)
        raise
    _remember("info", text, astuple(info))
    return info


def _unit_info_pint(text: str) -> UnitInfo:
    expr, absolute_c = _to_pint(text)
    reg = registry()
    try:
        if absolute_c:
            zero = reg.Quantity(0.0, "degC").to("kelvin").magnitude
            one = reg.Quantity(1.0, "degC").to("kelvin").magnitude
            dims = _key(reg.Quantity(1.0, "kelvin").dimensionality)
            return UnitInfo(text, one - zero, zero, "temperature", "K", dims)
        q = reg.Quantity(1.0, reg.parse_units(expr)) if expr not in ("percent", "ppm") else \
            reg.Quantity(reg.parse_expression(expr))
        base = q.to_base_units()
    except Exception as e:  # pint raises AssertionError, TokenError ... on malformed text
        raise UnitError(f"unknown unit '{text}'") from e
    dim = _named_dims().get(_key(base.dimensionality))
    si = f"{base.units:~}" if str(base.units) != "dimensionless" else ""
    return UnitInfo(text, float(base.magnitude), 0.0, dim or str(base.dimensionality), si,
                    _key(base.dimensionality))


@functools.lru_cache(maxsize=64)
def dims_of_dimension(name: str) -> tuple:
    """Comparable dimensionality of a named dimension (``angular_rate``)."""
    expr = _NAMED[name]
    mem = _memory()["dims"]
    if name in mem:
        return mem[name]
    dims = _key(registry().get_dimensionality(expr)) if expr else ()
    _remember("dims", name, dims)
    return dims


#: a number and an optional unit, as written in rig files and on the command line
QUANTITY = re.compile(r"\s*(?P<value>[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?)\s*(?P<unit>.*?)\s*")


def split_quantity(text: str) -> tuple[float, str] | None:
    """``"10 deg/s"`` -> ``(10.0, "deg/s")``; ``"3"`` -> ``(3.0, "")``; not a quantity -> None."""
    m = QUANTITY.fullmatch(text)
    return (float(m.group("value")), m.group("unit")) if m else None


def temperature_difference(si: float, unit: str) -> float:
    """A temperature written in degC is read as a difference: 0.3 degC -> 0.3 K.

    ``si`` is the value already converted as an absolute temperature (0.3 degC -> 273.45 K).
    """
    return si - 273.15 if unit.strip() == "degC" else si


def to_si(value: float, unit: str) -> float:
    """``to_si(10, "deg/h")`` -> 4.848e-5 (rad/s)."""
    u = unit_info(unit)
    return value * u.factor + u.offset


def from_si(value: float, unit: str, difference: bool = False) -> float:
    """Inverse of :func:`to_si`; ``difference=True`` ignores the degC offset (tolerances)."""
    u = unit_info(unit)
    return (value - (0.0 if difference else u.offset)) / u.factor


@functools.lru_cache(maxsize=1)
def unit_symbols() -> dict[str, str]:
    """Every unit name and symbol of the registry -> the symbol to write (``second`` -> ``s``)."""
    out: dict[str, str] = {"%": "%", "%RH": "%RH", "degC": "degC", "°": "°", "µg": "µg"}
    for line in _DEFINITIONS.strip().splitlines():
        parts = [x.strip() for x in line.split("=")]
        name = parts[0].split(";")[0].strip()
        alias = parts[-1] if len(parts) >= 3 and _ID.fullmatch(parts[-1]) else None
        sym = alias or name
        if sym.startswith(("percent", "relative_")):
            continue
        out[name] = sym
        out[sym] = sym
    return out


_SPELLED = {"sec": "s", "secs": "s", "hr": "h", "hrs": "h", "mins": "min", "degs": "deg",
            "degF": None, "kelvin": "K", "msec": "ms", "usec": "us"}


def suggest_unit(text: str) -> str | None:
    """The unit symbol closest to an unknown ``text`` (``sec`` -> ``s``), or ``None``."""
    import difflib

    if text in _SPELLED:
        return _SPELLED[text]
    table = unit_symbols()
    lower = {k.lower(): v for k, v in table.items()}
    if text.lower() in lower:  # MV, mv -> mV
        return lower[text.lower()]
    hit = difflib.get_close_matches(text, list(table), n=1, cutoff=0.6) or \
        difflib.get_close_matches(text.lower(), list(lower), n=1, cutoff=0.6)
    if not hit:
        return None
    return table.get(hit[0]) or lower.get(hit[0])


def regroup_hint(unit: str, want: tuple) -> str | None:
    """``mV/deg/s`` read as mV/(deg*s); when ``mV/(deg/s)`` has the dimensions ``want``, say so."""
    if "(" in unit or unit.count("/") < 2:
        return None
    parts = unit.split("/")
    for k in range(2, len(parts)):
        head, tail = parts[:-k], parts[-k:]
        candidate = "/".join(head) + "/(" + "/".join(tail) + ")"
        try:
            if unit_info(candidate).dims == want:
                return (f"'{unit}' reads left to right as {'/'.join(head)}/({'*'.join(tail)}); "
                        f"write {candidate}")
        except UnitError:
            continue
    return None


def dimension_of(unit: str) -> str:
    return unit_info(unit).dimension


def si_unit_of_dimension(dimension: str) -> str:
    return {"time": "s", "angle": "rad", "angular_rate": "rad/s", "angular_acceleration": "rad/s^2",
            "acceleration": "m/s^2", "velocity": "m/s", "length": "m", "temperature": "K",
            "temperature_rate": "K/s", "frequency": "Hz", "voltage": "V", "current": "A",
            "magnetic_field": "T", "pressure": "Pa", "force": "N", "mass": "kg", "power": "W",
            "sweep_rate": "oct/s", "level": "dB", "sound_level": "dB_SPL", "humidity": "%RH",
            "dimensionless": ""}.get(dimension, "")


def format_si(value: float, dimension: str, unit: str | None = None) -> str:
    """Render an SI value in a customary unit (``unit``) or the SI unit of ``dimension``."""
    if unit:
        v = from_si(value, unit)
        return f"{_g(v)} {unit}"
    u = si_unit_of_dimension(dimension)
    return f"{_g(value)} {u}".strip()


def _g(v: float) -> str:
    if v == 0 or (1e-3 <= abs(v) < 1e6):
        s = f"{v:.6g}"
    else:
        s = f"{v:.4g}"
    return s


DISPLAY_UNIT = {"time": "s", "angle": "deg", "angular_rate": "deg/s",
                "angular_acceleration": "deg/s^2", "temperature": "degC",
                "temperature_rate": "K/min", "acceleration": "g"}


def display(value: float, dimension: str) -> str:
    """Human form for messages: angles in deg, temperatures in degC, rates in deg/s."""
    unit = DISPLAY_UNIT.get(dimension)
    return format_si(value, dimension, unit)


assert math.isclose(to_si(1.0, "deg"), math.pi / 180)
