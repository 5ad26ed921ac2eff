"""CSV tables of readings for ``inertest estimate``: header ``name [unit]``, values to SI.

Every refusal is a one-line :class:`ConfigError` naming the file and line: a file that is not
UTF-8 text (UTF-16, other encodings, NUL bytes), a duplicated column, a quoted cell spanning
lines, a unit whose dimension is not the column's, a dimensioned column without a unit, a cell
that is not a finite number. A UTF-8 byte-order mark is accepted.
"""

from __future__ import annotations

import codecs
import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator, Mapping

from .errors import ConfigError
from .units import UnitError, dims_of_dimension, si_unit_of_dimension, split_quantity, unit_info

MAX_BYTES = 64 * 1024 * 1024
_HEAD = re.compile(r"\s*([A-Za-z_][A-Za-z_0-9]*)\s*(?:\[(.*)\])?\s*")
_EXAMPLE_UNIT = {"angle": "deg", "angular_rate": "deg/s", "temperature": "degC",
                 "temperature_difference": "K", "time": "s", "acceleration": "m/s^2"}


@dataclass(frozen=True)
class RawTable:
    """A decoded CSV: header cells and records (text), each with its physical line number."""

    path: str
    header: list[str]
    header_line: int
    records: list[tuple[int, list[str]]]


@dataclass(frozen=True)
class Dimension:
    """A column's or parameter's expected dimension, resolved against the channel unit."""

    name: str        # as declared (``angle``, ``channel``, ``channel/(m/s^2)``)
    dims: tuple
    example: str     # a unit to suggest (``deg``, ``V``)
    difference: bool = False  # temperature difference: degC converts without the 273.15 offset


def resolve_dimension(dimension: str, channel_unit: str = "V") -> Dimension:
    """``angle`` -> dims of rad; ``channel`` -> dims of the channel unit; ``channel/(m/s^2)`` ->
    the unit expression with the channel unit substituted."""
    if dimension == "temperature_difference":
        return Dimension(dimension, dims_of_dimension("temperature"), "K", True)
    try:
        return Dimension(dimension, dims_of_dimension(dimension),
                         _EXAMPLE_UNIT.get(dimension, si_unit_of_dimension(dimension)))
    except KeyError:
        pass
    expr = re.sub(r"\bchannel\b", f"({channel_unit})", dimension)
    try:
        info = unit_info(expr)
    except UnitError:
        raise ConfigError(f"unknown dimension {dimension!r}") from None
    example = re.sub(r"\bchannel\b", channel_unit, dimension)
    return Dimension(dimension, info.dims, example)


def convert(value: float, unit: str, dim: Dimension | None, where: str) -> float:
    """``value`` in ``unit`` to SI, checking the unit against ``dim`` (None: any unit)."""
    try:
        info = unit_info(unit)
    except UnitError:
        raise ConfigError(f"{where}: unknown unit '{unit}'") from None
    if dim is not None and info.dims != dim.dims:
        what = f"the channel output ({dim.example})" if "channel" in dim.name else \
            f"{dim.name.replace('_', ' ')} (e.g. {dim.example or 'no unit'})"
        raise ConfigError(f"{where}: unit '{unit}' is not a unit of {what}")
    si = value * info.factor + (0.0 if dim is not None and dim.difference else info.offset)
    if not math.isfinite(si):
        raise ConfigError(f"{where}: {value:g} {unit} is not a finite number in SI units")
    return si


def number(text: str, where: str) -> float:
    """A finite decimal number (no NaN, inf or hex), read by the one quantity reader."""
    t = text.strip()
    q = split_quantity(t)
    if q is None or q[1]:
        raise ConfigError(f"{where}: {t!r} is not a number")
    x = q[0]
    if not math.isfinite(x):
        raise ConfigError(f"{where}: {t!r} is not a finite number")
    return x


def decode(data: bytes, path: str) -> str:
    """UTF-8 text of a data file (BOM stripped); UTF-16/32 and other encodings refused."""
    for bom, name in ((codecs.BOM_UTF32_LE, "UTF-32"), (codecs.BOM_UTF32_BE, "UTF-32"),
                      (codecs.BOM_UTF16_LE, "UTF-16"), (codecs.BOM_UTF16_BE, "UTF-16")):
        if data.startswith(bom):
            raise ConfigError(f"{path}: the file is {name} text; save it as UTF-8")
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8):]
    if b"\x00" in data:
        raise ConfigError(f"{path}: the file contains NUL bytes (UTF-16 without a byte-order "
                          "mark, or binary data); save it as UTF-8 text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise ConfigError(f"{path}:{line}: not UTF-8 text (byte 0x{data[e.start]:02x}); save the "
                          "file as UTF-8") from None


def read_raw(path: str | Path) -> RawTable:
    """Read and split a CSV file; comment lines (``#``) and blank lines are skipped."""
    path = str(path)
    p = Path(path)
    try:
        if not p.is_file():
            raise ConfigError(f"{path}: not a regular file" if p.exists()
                              else f"{path}: no such file")
        if p.stat().st_size > MAX_BYTES:
            raise ConfigError(f"{path}: larger than {MAX_BYTES // (1024 * 1024)} MiB; not a table "
                              "of averaged readings")
        data = p.read_bytes()
    except OSError as e:
        raise ConfigError(f"{path}: cannot read ({e.strerror})") from None
    text = decode(data, path)
    physical: list[int] = []

    def lines() -> Iterator[str]:
        for n, line in enumerate(text.splitlines(), start=1):
            if line.strip() and not line.lstrip().startswith("#"):
                physical.append(n)
                yield line

    reader = csv.reader(lines(), strict=True)
    records: list[tuple[int, list[str]]] = []
    start = 0
    try:
        for rec in reader:
            if len(physical) - start > 1:  # csv joined lines: a quoted cell holds a line break
                raise ConfigError(f"{path}:{physical[start]}: a quoted cell runs over a line "
                                  "break; put each reading on one line")
            records.append((physical[start], rec))
            start = len(physical)
    except csv.Error as e:
        n = physical[start] if start < len(physical) else (physical[-1] if physical else 1)
        raise ConfigError(f"{path}:{n}: malformed CSV ({e})") from None
    if not records:
        raise ConfigError(f"{path}: empty file (no header line)")
    (hline, header), body = records[0], records[1:]
    return RawTable(path, header, hline, body)


def parse_header(raw: RawTable) -> list[tuple[str, str]]:
    """(name, unit text) per column; duplicated names refused."""
    cols: list[tuple[str, str]] = []
    seen: dict[str, int] = {}
    for i, h in enumerate(raw.header, start=1):
        m = _HEAD.fullmatch(h)
        if not m:
            raise ConfigError(f"{raw.path}:{raw.header_line}: column {i} {h!r}: expected 'name' "
                              "or 'name [unit]'")
        name = m.group(1)
        if name in seen:
            raise ConfigError(f"{raw.path}:{raw.header_line}: column '{name}' appears twice "
                              f"(columns {seen[name]} and {i})")
        seen[name] = i
        cols.append((name, (m.group(2) or "").strip()))
    return cols


def table_rows(raw: RawTable, dims: Mapping[str, Dimension | None | str],
               unknown: str = "convert") -> tuple[list[dict[str, Any]], list[str]]:
    """Rows in SI units, checked against each column's expected dimension.

    Parameters
    ----------
    dims
        Column name -> Dimension (numeric), None (text) or ``"any"`` (numeric, any unit).
    unknown
        Columns not in ``dims``: ``"convert"`` (numbers to SI by their unit, text kept) or
        ``"drop"`` (left out; their names are returned).

    Returns
    -------
    rows, dropped
    """
    cols = parse_header(raw)
    dropped: list[str] = []
    plan: list[tuple[str, str, Any]] = []
    for name, unit in cols:
        where = f"{raw.path}:{raw.header_line}: column '{name}'"
        if name not in dims:
            if unknown == "drop":
                dropped.append(name)
                plan.append((name, "", "drop"))
                continue
            if unit:
                convert(1.0, unit, None, where)
            plan.append((name, unit, "any" if unit else "raw"))
            continue
        d = dims[name]
        if d is None:
            if unit:
                raise ConfigError(f"{where} is text and takes no unit (remove '[{unit}]')")
            plan.append((name, "", None))
        elif d == "any":
            plan.append((name, unit, "any" if unit else "raw"))
        else:
            if not unit and d.dims:
                what = "in the channel's output unit" if "channel" in d.name else \
                    f"{_article(d.name)} {d.name.replace('_', ' ')}"
                raise ConfigError(f"{where} has no unit; it is {what}: write "
                                  f"'{name} [{d.example}]'")
            if unit:
                convert(1.0, unit, d, where)
            plan.append((name, unit, d))
    rows = []
    for n, rec in raw.records:
        if len(rec) != len(cols):
            raise ConfigError(f"{raw.path}:{n}: {len(rec)} values for {len(cols)} columns")
        row: dict[str, Any] = {}
        for (name, unit, d), cell in zip(plan, rec):
            cell = cell.strip()
            if d == "drop":
                continue
            if d is None or (d == "raw" and not _is_number(cell)):
                if d is None and cell:
                    row[name] = cell
                elif d == "raw" and cell:
                    if cell.lower() in ("nan", "inf", "-inf", "+inf", "infinity"):
                        raise ConfigError(f"{raw.path}:{n}: column '{name}': {cell!r} is not a "
                                          "finite number")
                    row[name] = cell
                continue
            if not cell:
                continue  # a missing value: the estimator says whether it needs it
            where = f"{raw.path}:{n}: column '{name}'"
            x = number(cell, where)
            row[name] = convert(x, unit, None if d in ("any", "raw") else d, where) if unit else x
        rows.append(row)
    return rows, dropped


def _is_number(cell: str) -> bool:
    q = split_quantity(cell)
    return q is not None and not q[1]


def _article(name: str) -> str:
    return "an" if name[:1] in "aeiou" else "a"


def read_csv(path: str | Path) -> list[dict[str, Any]]:
    """One row per reading; header ``name [unit]``; numbers converted to SI by their header
    unit, other cells kept as text. No dimension check (see :func:`table_rows`)."""
    rows, _ = table_rows(read_raw(path), {})
    return rows


__all__ = ["RawTable", "Dimension", "resolve_dimension", "convert", "number", "decode",
           "read_raw", "parse_header", "table_rows", "read_csv"]
