"""JSON Schema of the rig file as written (``inertest schema rig``): quantities are strings.

pydantic's schema of :class:`~inertest_dsl.rigfile.RigFile` describes the validated model, whose
quantities are SI floats; a rig file holds ``"30 deg/s"``. The quantity fields are rewritten here
from the loader's own tables (``ENVELOPE_KEYS``, ``THERMAL_KEYS``), so the schema accepts what
``load_rig`` accepts.
"""

from __future__ import annotations

from typing import Any

# a number, then a unit (the loader checks the unit and its dimension)
QUANTITY_PATTERN = r"^\s*[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?\s*\S.*$"
EXAMPLES = {"angle": "50.45 deg", "acceleration": "9.81 m/s^2", "length": "120 m", "time": "2 s",
            "temperature": "25 degC", "angular_rate": "30 deg/s",
            "angular_acceleration": "60 deg/s^2", "temperature_rate": "3 K/min",
            "frequency": "100 Hz", "force": "5000 N", "magnetic_field": "1 mT",
            "sound_level": "160 dB_SPL", "voltage": "10 mV"}
SITE = {"latitude": "angle", "longitude": "angle", "azimuth": "angle", "height": "length",
        "gravity": "acceleration", "gravity_u": "acceleration"}
DEVICE = {"settle": "time", "safe_temperature": "temperature"}


def quantity(dimension: str, description: str = "") -> dict[str, Any]:
    """A quantity string of one dimension."""
    what = dimension.replace("_", " ")
    return {"type": "string", "pattern": QUANTITY_PATTERN,
            "description": (description + " " if description else "") + f"a {what} with its unit",
            "examples": [EXAMPLES.get(dimension, "1 s")]}


def build(schema: dict[str, Any]) -> dict[str, Any]:
    """Rewrite the quantity fields of pydantic's RigFile schema in place; return it."""
    from .rigfile import ENVELOPE_KEYS, THERMAL_KEYS

    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    defs = schema["$defs"]
    site = defs["Site"]["properties"]
    for key, dim in SITE.items():
        site[key] = quantity(dim, f"site.{key}:")
    dev = defs["Device"]["properties"]
    for key, dim in DEVICE.items():
        dev[key] = quantity(dim)
    env: dict[str, Any] = {}
    for key, spec in ENVELOPE_KEYS.items():
        q = quantity(spec.dimension)
        env[key] = {"type": "array", "items": q, "minItems": 2, "maxItems": 2,
                    "description": f"[min, max]: {q['description']}"} if spec.shape == "range" else q
    dev["envelope"] = {"type": "object", "properties": env, "additionalProperties": False,
                       "description": "capability limits, checked before anything moves"}
    dev["noise"] = {"type": "object", "additionalProperties": {
        "type": "string", "pattern": QUANTITY_PATTERN, "examples": ["3e-4 V"]},
        "description": "per-sample noise sigma by channel group, in the output's unit"}
    thermal = {k: quantity(d) for kinds in THERMAL_KEYS.values() for k, d in kinds.items()}
    dev["thermal"] = {"type": "object", "properties": thermal, "additionalProperties": False,
                      "description": "soak-prediction model: a chamber's start, tau_air and "
                                     "tau_fixture, a DUT's tau (docs/rig-files.md)"}
    for name, fields in (("ServoDecl", {"lock_tol": "voltage", "lock_window": "time"}),
                         ("CrossingReaderDecl", {"timestamp_jitter": "time",
                                                 "mark_accuracy": "angle"})):
        props = defs[name]["properties"]
        for key, dim in fields.items():
            props[key] = quantity(dim)
        if name == "CrossingReaderDecl":
            props["steps"] = {"type": "array", "items": quantity("angle"), "minItems": 1,
                              "description": "the reader's mark steps, e.g. [\"1 deg\", "
                                             "\"10 deg\"]"}
    return schema
