"""The one reader of ``modelDescription.xml``: fmpy's ``read_model_description``, cached.

Used by the build (the C variable table), by :mod:`rigs.fmu.slave` (value references, types,
start values, the model identifier) and by truth-file validation. A description is read once per
file and modification time.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

Value = float | int | bool


@dataclass(frozen=True)
class Variable:
    """One scalar variable: value reference, causality, FMI type name and start value."""

    name: str
    vr: int
    causality: str
    type: str
    start: Value | None


@dataclass(frozen=True)
class Description:
    """What inertest needs of a model description."""

    path: Path
    model_name: str
    guid: str
    model_identifier: str
    variables: dict[str, Variable]


def _start(typ: str, text: str | None) -> Value | None:
    if text is None:
        return None
    if typ == "Real":
        return float(text)
    if typ == "Integer":
        return int(text)
    if typ == "Boolean":
        return text in ("true", "1")
    return text  # pragma: no cover - the inertest models have no other types


@lru_cache(maxsize=64)
def _read(path: str, mtime: float) -> Description:
    del mtime  # part of the cache key only
    from fmpy import read_model_description

    md = read_model_description(path, validate=False)
    ident = md.coSimulation.modelIdentifier if md.coSimulation is not None else md.modelName
    variables = {v.name: Variable(v.name, int(v.valueReference), v.causality or "local", v.type,
                                  _start(v.type, v.start))
                 for v in md.modelVariables}
    return Description(Path(path), md.modelName, md.guid, ident, variables)


def read_description(path: str | Path) -> Description:
    """The description in ``path``: a ``modelDescription.xml``, an unpacked FMU directory or a
    ``.fmu`` archive."""
    p = Path(path)
    return _read(str(p), p.stat().st_mtime)
