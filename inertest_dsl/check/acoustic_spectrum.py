"""The band spectrum of an acoustic ``level`` statement (E368-E371).

``horn.level 140 dB_SPL spectrum S`` takes for S either a named shape across the source's band
(``"pink"``: equal level per octave, the default without a spectrum; ``"white"``: equal level
per hertz) or the band levels in dB SPL of the 8 octave bands 63 Hz - 8 kHz or the 24 third-octave
bands 50 Hz - 10 kHz (preferred centres 1000 * 2^(k/3) Hz). The levels are absolute: their
energetic sum is the overall level, which must be the statement's level within the
``spl_stable`` band of 1 dB. A band is in the source's range when its nominal centre lies in
the envelope ``frequency``. The plan carries the shape as ``spectrum`` and its power-law
exponent ``spectrum_slope``, the bands as ``band_fc`` (Hz) and ``band_spl`` (dB).

* E368 a spectrum that is neither a known shape nor 8 / 24 sound levels;
* E369 a band whose centre lies outside the source's envelope ``frequency`` range;
* E370 band levels whose overall differs from the statement's level by more than 1 dB;
* E371 a spectrum on a driver-bound source whose dialect lacks its commands (band levels:
  ``set_band_count``, ``set_band_freq``, ``set_band_spl``; a shape: ``set_shape``).
"""

from __future__ import annotations

import math
from typing import Any

from .values import Q

SHAPES = {"pink": -1.0, "white": 0.0}
OCTAVE = tuple(1000.0 * 2.0 ** k for k in range(-4, 4))          # 62.5 Hz ... 8 kHz
THIRD_OCTAVE = tuple(1000.0 * 2.0 ** (k / 3) for k in range(-13, 11))  # 50 Hz ... 10 kHz
# the preferred (nominal) centres, for messages and the envelope test (exact ones differ < 2 %)
NOMINAL = {len(OCTAVE): (63, 125, 250, 500, 1000, 2000, 4000, 8000),
           len(THIRD_OCTAVE): (50, 63, 80, 100, 125, 160, 200, 250, 315, 400, 500, 630, 800,
                               1000, 1250, 1600, 2000, 2500, 3150, 4000, 5000, 6300, 8000,
                               10000)}
OVERALL_TOLERANCE = 1.0  # dB: the spl_stable band
BAND_VERBS = ("set_band_count", "set_band_freq", "set_band_spl")  # rigs/drivers/acoustic.py
SHAPE_VERBS = ("set_shape",)


def overall_db(levels: list[float]) -> float:
    """Energetic sum of band levels (dB), relative to the loudest band: a level past about
    3080 dB (a typo the check must report as E370) overflows 10^(L/10) itself."""
    top = max(levels)
    return top + 10.0 * math.log10(sum(10.0 ** ((x - top) / 10.0) for x in levels))


def bands_of(n: int) -> tuple[float, ...] | None:
    return {len(OCTAVE): OCTAVE, len(THIRD_OCTAVE): THIRD_OCTAVE}.get(n)


def _level(v: Any) -> float | None:
    if isinstance(v, Q) and v.dim in ("sound_level", "level"):
        return float(v.si)
    return None


def spectrum_params(elab, scope, value: Any, node: Any, level: float | None, role: str,
                    whole) -> dict[str, Any] | None:
    """The plan parameters of ``spectrum value`` (None after a diagnostic)."""
    sink = scope.sink
    span = getattr(node, "span", whole)
    b = elab.bindings.get(role)
    bound = b is not None and not b.placeholder
    if isinstance(value, str):
        if value not in SHAPES:
            sink.error("E368", f"unknown spectrum shape '{value}': use "
                               f"{' or '.join(repr(s) for s in SHAPES)}, or the band levels "
                               f"(8 octave or 24 third-octave levels in dB_SPL)", span)
            return None
        if bound and _dialect_lacks(b, SHAPE_VERBS):
            _e371(elab, sink, role, b, SHAPE_VERBS, "a spectrum shape", span)
            return None
        return {"spectrum": value, "spectrum_slope": SHAPES[value]}
    levels = [_level(x) for x in value] if isinstance(value, list) else None
    fc = bands_of(len(levels)) if levels is not None else None
    if levels is None or fc is None or None in levels:
        got = f"a list of {len(value)}" if isinstance(value, list) else "not a list"
        sink.error("E368", f"the spectrum must be a shape name ({', '.join(SHAPES)}) or the band "
                           f"levels in dB_SPL of the 8 octave bands 63 Hz - 8 kHz or the 24 "
                           f"third-octave bands 50 Hz - 10 kHz; got {got}"
                           + (" with a non-level element" if fc is not None else ""), span)
        return None
    items = getattr(node, "items", None) or [node] * len(levels)
    ok = True
    env = b.device.envelope if bound else {}
    f = env.get("frequency")
    if isinstance(f, tuple):
        for c, it in zip(NOMINAL[len(fc)], items):
            if not f[0] * (1 - 1e-9) <= c <= f[1] * (1 + 1e-9):
                sink.error("E369", f"the band at {c:g} Hz lies outside the frequency range "
                                   f"[{f[0]:g}, {f[1]:g}] Hz of role '{role}' (envelope "
                                   f"frequency in the rig file): the source cannot reproduce it",
                           getattr(it, "span", span))
                ok = False
    tot = overall_db(levels)
    if level is not None and abs(tot - level) > OVERALL_TOLERANCE:
        sink.error("E370", f"the band levels sum to {tot:.2f} dB SPL, the statement's level is "
                           f"{level:.2f} dB SPL: they must agree within {OVERALL_TOLERANCE:g} dB "
                           f"(the overall level of a band spectrum is its energetic sum)", span)
        ok = False
    if bound and _dialect_lacks(b, BAND_VERBS):
        _e371(elab, sink, role, b, BAND_VERBS, "band levels", span)
        ok = False
    if not ok:
        return None
    return {"band_fc": [float(x) for x in fc], "band_spl": [float(x) for x in levels]}


def _dialect_lacks(b, verbs: tuple[str, ...]) -> list[str]:
    """The verbs of ``verbs`` a driver-bound source's acoustic dialect has not (FMU: none)."""
    from .shaker_driver import _dialect

    if b.device.driver is None:
        return []
    spec = _dialect(b)
    if spec is None or spec.kind != "acoustic":
        return []
    return [v for v in verbs if v not in spec.commands]


def _e371(elab, sink, role: str, b, verbs, what: str, span) -> None:
    lacking = ", ".join(_dialect_lacks(b, verbs))
    sink.error("E371", f"role '{role}' is bound through a driver whose dialect cannot take "
                       f"{what} (no {lacking}; map them in "
                       f"{elab.rig.where('devices', b.device_id)}.driver.map)", span)


__all__ = ["NOMINAL", "OCTAVE", "SHAPES", "THIRD_OCTAVE", "bands_of", "overall_db", "spectrum_params"]
