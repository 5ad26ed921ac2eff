"""Typed keyword parameters of an estimator for ``inertest estimate --set`` / ``--fix``.

A parameter's kind comes from the estimator function's signature (``bool``, ``int``, ``float``,
``str``, a sequence, a mapping), its dimension from :class:`~inertest_dsl.estimates.Param` or a
``[unit]`` in its description, and its allowed words from the quoted choices of the
description (``'auto', 'absolute' or 'relative'``). Values are checked before the estimator
runs: a dimension mismatch, a unitless dimensioned value, a non-finite number, an unknown word
or a malformed list is a one-line ConfigError.
"""

from __future__ import annotations

import inspect
import math
import re
from dataclasses import dataclass
from typing import Any

from .errors import ConfigError
from .estimates import EstimatorSpec
from .tables import Dimension, convert, resolve_dimension
from .units import UnitError, si_unit_of_dimension, split_quantity, unit_info

_BRACKET = re.compile(r"\[([^\]]+)\]")
_CHOICES = re.compile(r"'([A-Za-z_][\w-]*)'")
_TRUE, _FALSE = ("true", "yes", "on", "1"), ("false", "no", "off", "0")


@dataclass(frozen=True)
class ParamType:
    """How one ``--set`` value is read."""

    kind: str                      # bool, int, float, str, list, mapping, unit
    dimension: Dimension | None = None
    choices: tuple[str, ...] = ()


def _kind(annotation: Any, default: Any) -> str:
    text = annotation if isinstance(annotation, str) else getattr(annotation, "__name__", "")
    text = str(text)
    if annotation is inspect.Parameter.empty:
        text = ""
    if "Mapping" in text or "dict" in text:
        return "mapping"
    if "Sequence" in text or "list" in text or "tuple" in text:
        return "list"
    for k in ("bool", "int", "float", "str"):
        if re.search(rf"\b{k}\b", text):
            return k
    if isinstance(default, bool):
        return "bool"
    if isinstance(default, int):
        return "int"
    if isinstance(default, float):
        return "float"
    if isinstance(default, (list, tuple)):
        return "list"
    if isinstance(default, dict):
        return "mapping"
    return "str"


def spec_param_types(spec: EstimatorSpec) -> dict[str, ParamType]:
    """The ParamType of every parameter of ``spec``."""
    try:
        sig = inspect.signature(spec.func).parameters
    except (TypeError, ValueError):
        sig = {}
    out = {}
    for name, p in spec.params.items():
        sp = sig.get(name)
        kind = _kind(sp.annotation, sp.default) if sp is not None else "str"
        if name == "unit" and kind == "str":
            out[name] = ParamType("unit")
            continue
        dim = None
        if kind in ("float", "int"):
            d = p.dimension
            if d is None:
                m = _BRACKET.search(p.description)
                if m:
                    try:
                        d = unit_info(m.group(1)).dimension
                    except UnitError:
                        d = None
            if d not in (None, "dimensionless"):
                dim = resolve_dimension(d)
        choices = tuple(dict.fromkeys(_CHOICES.findall(p.description))) if kind == "str" else ()
        out[name] = ParamType(kind, dim, choices)
    return out


def quantity(text: str, dim: Dimension | None, where: str) -> float:
    """``9.81 m/s^2`` -> SI float, checked against ``dim`` (None: a plain number)."""
    q = split_quantity(text)
    if q is None:
        raise ConfigError(f"{where}: {text.strip()!r} is not a number"
                          + (f" with a unit (e.g. 1 {dim.example})" if dim else ""))
    x, unit = q
    if not math.isfinite(x):
        raise ConfigError(f"{where}: {text.strip()!r} is not a finite number")
    if not unit:
        if dim is not None and dim.dims:
            raise ConfigError(f"{where}: {text.strip()!r} has no unit; it is "
                              f"{dim.name.replace('_', ' ')}: write e.g. '{x:g} {dim.example}'")
        return x
    if dim is None:
        raise ConfigError(f"{where}: takes a plain number, not '{unit}'")
    return convert(x, unit, dim, where)


def _fixed(text: str, spec: EstimatorSpec, channel: str, where: str) -> dict[str, tuple]:
    """``name=value[±u];name2=...`` -> {name: (value, u)} in SI, units checked against the
    output's unit."""
    out: dict[str, tuple[float, float]] = {}
    for item in (x for x in re.split(r"[;,]\s*(?=[A-Za-z_]\w*\s*=)", text) if x.strip()):
        name, sep, val = item.partition("=")
        name = name.strip()
        w = f"{where} {name}"
        if not sep or not name:
            raise ConfigError(f"{where}: expected name=value±u, e.g. bias_x=0.01 V±1e-4 V")
        if name not in spec.outputs:
            raise ConfigError(f"{w}: {spec.id} has no output '{name}'")
        unit = spec.outputs[name]
        dim = resolve_dimension(re.sub(r"\bV\b", "channel", unit), channel) if unit else None
        parts = re.split(r"\s*(?:±|\+-|\+/-)\s*", val.strip())
        if len(parts) > 2:
            raise ConfigError(f"{w}: expected value±u")
        v = quantity(parts[0], dim if dim and dim.dims else None, w)
        u = 0.0
        if len(parts) == 2:
            ut = parts[1]
            qu, qv = split_quantity(ut), split_quantity(parts[0])
            if dim is not None and dim.dims and qu and not qu[1] and qv:
                ut = f"{ut} {qv[1]}"  # u in the value's unit
            u = quantity(ut, dim if dim and dim.dims else None, w)
            if u < 0:
                raise ConfigError(f"{w}: the uncertainty must not be negative")
        out[name] = (v, u)
    return out


def parse_settings(spec: EstimatorSpec, sets: list[str], fixes: list[str]) -> dict[str, Any]:
    """``--set name=value`` and ``--fix param=value±u`` -> keyword arguments in SI units."""
    types = spec_param_types(spec)
    raw: dict[str, str] = {}
    for item in sets:
        k, sep, v = item.partition("=")
        k = k.strip()
        if not sep or not k:
            raise ConfigError(f"--set {item!r}: expected name=value")
        if k not in spec.params:
            raise ConfigError(f"--set {k}: {spec.id} has no parameter '{k}' "
                              f"(has: {', '.join(spec.params) or 'none'})")
        if k in raw:
            raise ConfigError(f"--set {k}: given twice")
        raw[k] = v
    if fixes:
        if "fixed" not in spec.params:
            raise ConfigError(f"--fix: {spec.id} has no parameter 'fixed'")
        raw["fixed"] = ";".join(([raw["fixed"]] if "fixed" in raw else []) + fixes)
    out: dict[str, Any] = {}
    channel = "V"
    if "unit" in raw:
        u = raw["unit"].strip()
        try:
            info = unit_info(u)
        except UnitError:
            raise ConfigError(f"--set unit: unknown unit '{u}'") from None
        channel = si_unit_of_dimension(info.dimension) or (u if info.factor == 1 else "")
        if not channel or info.offset:
            raise ConfigError(f"--set unit: '{u}' is not a usable output unit of a channel")
        out["unit"] = channel
    for k, v in raw.items():
        if k == "unit":
            continue
        t, where, text = types[k], f"--set {k}", v.strip()
        if t.kind == "bool":
            if text.lower() not in _TRUE + _FALSE:
                raise ConfigError(f"{where}: {text!r} is not true or false")
            out[k] = text.lower() in _TRUE
        elif t.kind in ("float", "int"):
            x = quantity(text, t.dimension, where)
            if t.kind == "int":
                if x != int(x):
                    raise ConfigError(f"{where}: {text!r} is not a whole number")
                x = int(x)
            out[k] = x
        elif t.kind == "list":
            items = [x.strip() for x in text.split(",")]
            if not text or any(not x for x in items):
                raise ConfigError(f"{where}: expected a comma-separated list, e.g. {k}=a,b,c")
            out[k] = items
        elif t.kind == "mapping":
            out[k] = _fixed(text, spec, channel, where)
        else:
            if t.choices and text not in t.choices:
                raise ConfigError(f"{where}: {text!r} is not one of {', '.join(t.choices)}")
            if not text:
                raise ConfigError(f"{where}: empty value")
            out[k] = text
    return out


__all__ = ["ParamType", "spec_param_types", "parse_settings", "quantity"]
