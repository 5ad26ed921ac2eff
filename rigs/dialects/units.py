"""Affine unit conversion between device units and SI, for dialect templates and parsers.

Deliberately tiny (no pint): it runs on every driver round trip. ``to_si(v, unit)`` and
``from_si(v, unit)`` cover the units the shipped dialects use; an unknown unit is a
``KeyError`` that the dialect validator turns into a one-line error at load time.
"""

from __future__ import annotations

import math

_D = math.pi / 180.0
_G = 9.80665

#: unit -> (scale, offset): si = device * scale + offset
UNITS: dict[str, tuple[float, float]] = {
    "rad": (1.0, 0.0), "deg": (_D, 0.0), "arcsec": (_D / 3600.0, 0.0),
    "rad/s": (1.0, 0.0), "deg/s": (_D, 0.0), "deg/min": (_D / 60.0, 0.0),
    "rpm": (2.0 * math.pi / 60.0, 0.0), "rpm/s": (2.0 * math.pi / 60.0, 0.0),
    "rad/s^2": (1.0, 0.0), "deg/s^2": (_D, 0.0),
    "K": (1.0, 0.0), "degC": (1.0, 273.15), "degF": (5.0 / 9.0, 273.15 - 32.0 * 5.0 / 9.0),
    "K/s": (1.0, 0.0), "K/min": (1.0 / 60.0, 0.0), "degC/min": (1.0 / 60.0, 0.0),
    "degF/min": (5.0 / 9.0 / 60.0, 0.0), "K/h": (1.0 / 3600.0, 0.0),
    "V": (1.0, 0.0), "mV": (1e-3, 0.0), "A": (1.0, 0.0), "mA": (1e-3, 0.0), "s": (1.0, 0.0), "ms": (1e-3, 0.0),
    "Hz": (1.0, 0.0), "m/s^2": (1.0, 0.0), "g": (_G, 0.0), "%": (1.0, 0.0), "1": (1.0, 0.0),
    "oct/min": (1.0 / 60.0, 0.0),  # sweep rate (SI: octaves per second)
}


def check_unit(unit: str) -> str:
    """Return ``unit`` if known, else raise ``ValueError`` listing the known ones."""
    if unit not in UNITS:
        raise ValueError(f"unknown unit {unit!r} (known: {', '.join(sorted(UNITS))})")
    return unit


def to_si(value: float, unit: str | None) -> float:
    """Device value in ``unit`` -> SI."""
    if unit is None:
        return float(value)
    scale, offset = UNITS[unit]
    return float(value) * scale + offset


def from_si(value: float, unit: str | None) -> float:
    """SI value -> device value in ``unit``."""
    if unit is None:
        return float(value)
    scale, offset = UNITS[unit]
    return (float(value) - offset) / scale
