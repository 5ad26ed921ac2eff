"""Encode/decode one Modbus quantity per its :class:`~rigs.dialects.RegisterSpec` (SI in/out).

int16/uint16 carry implied decimals (engineering = raw / scale); 32-bit types span two
registers in the spec's ``word_order`` (``little`` = low word first, as on the Watlow F4T).
"""

from __future__ import annotations

import struct

from rigs.dialects import RegisterSpec
from rigs.dialects.units import from_si, to_si

_FMT = {"int32": ">i", "uint32": ">I", "float32": ">f"}


def address(spec: RegisterSpec, loop: int = 1) -> int:
    return spec.address + spec.loop_stride * (loop - 1)


def encode(spec: RegisterSpec, value_si: float) -> list[int]:
    """SI value -> register words."""
    eng = from_si(value_si, spec.unit) * spec.scale
    if spec.type == "int16":
        raw = int(round(eng))
        if not -32768 <= raw <= 32767:
            raise OverflowError(f"{eng} does not fit int16")
        return [raw & 0xFFFF]
    if spec.type == "uint16":
        raw = int(round(eng))
        if not 0 <= raw <= 0xFFFF:
            raise OverflowError(f"{eng} does not fit uint16")
        return [raw]
    packed = struct.pack(_FMT[spec.type], eng if spec.type == "float32" else int(round(eng)))
    hi, lo = struct.unpack(">HH", packed)
    return [hi, lo] if spec.word_order == "big" else [lo, hi]


def decode(spec: RegisterSpec, words: list[int]) -> float:
    """Register words -> SI value."""
    if spec.type == "int16":
        raw: float = ((words[0] & 0xFFFF) ^ 0x8000) - 0x8000
    elif spec.type == "uint16":
        raw = words[0] & 0xFFFF
    else:
        hi, lo = (words[0], words[1]) if spec.word_order == "big" else (words[1], words[0])
        raw = struct.unpack(_FMT[spec.type], struct.pack(">HH", hi & 0xFFFF, lo & 0xFFFF))[0]
    return to_si(raw / spec.scale, spec.unit)
