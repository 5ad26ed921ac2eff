"""CSV tables of readings for ``inertest estimate``: header ``name [unit]``, values to SI."""

from __future__ import annotations

import csv
import re
from pathlib import Path
from typing import Any

from .errors import ConfigError
from .units import UnitError, unit_info


def read_csv(path: str) -> list[dict[str, Any]]:
    """One row per reading; header ``name [unit]``; one-line ConfigError on bad input."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise ConfigError(f"{path}: cannot read ({e.strerror})") from None
    reader = csv.reader(line for line in text.splitlines() if line.strip()
                        and not line.lstrip().startswith("#"))
    try:
        header = next(reader)
    except StopIteration:
        raise ConfigError(f"{path}: empty file") from None
    cols = []
    for h in header:
        m = re.fullmatch(r"\s*([A-Za-z_][A-Za-z_0-9]*)\s*(?:\[(.*)\])?\s*", h)
        if not m:
            raise ConfigError(f"{path}:1: column {h!r}: expected 'name' or 'name [unit]'")
        unit = (m.group(2) or "").strip()
        if unit:
            try:
                info = unit_info(unit)
            except UnitError:
                raise ConfigError(f"{path}:1: column {h!r}: unknown unit '{unit}'") from None
            cols.append((m.group(1), info.factor, info.offset))
        else:
            cols.append((m.group(1), None, 0.0))
    rows = []
    for n, rec in enumerate(reader, start=2):
        if len(rec) != len(cols):
            raise ConfigError(f"{path}:{n}: {len(rec)} values for {len(cols)} columns")
        row: dict[str, Any] = {}
        for (name, f, off), cell in zip(cols, rec):
            cell = cell.strip()
            try:
                x = float(cell)
                row[name] = x * f + off if f is not None else x
            except ValueError:
                if f is not None:
                    raise ConfigError(f"{path}:{n}: column '{name}': {cell!r} is not a number") from None
                row[name] = cell
        rows.append(row)
    return rows



