"""Acoustic statements on a driver-bound sound-level controller (E365-E367).

A source bound through ``driver = { dialect = "generic-acoustic", ... }`` runs ``level`` as the
dialect's commands; its driver checks every level against the envelope and sends the band of
the device's parameters. The check refuses at check time what the driver would refuse at run
time (after earlier statements had commanded the equipment):

* E365 an envelope without ``level`` (the maximum SPL) and ``frequency`` (the band's range);
* E366 a dialect without the commands of a level (``set_spl``, ``start``, ``abort``,
  ``level_reached``, ``status``);
* E367 a band (``parameters.par_f_lo`` / ``par_f_hi``) that is empty or outside the envelope's
  frequency range.

The dialects ship with the drivers (``rigs``): they are imported here, at check time, only when
installed, so the core stays importable without them.
"""

from __future__ import annotations

from ..units import split_quantity, to_si
from .shaker_driver import _dialect, driver_bound

NEEDED_ENVELOPE = ("level", "frequency")


def _level_verbs() -> tuple[str, ...]:
    try:
        from rigs.drivers.acoustic import LEVEL_VERBS
    except ModuleNotFoundError:  # drivers not installed (a name missing inside one is a bug)
        return ()
    return LEVEL_VERBS


def _hz(value) -> float | None:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    q = split_quantity(str(value))
    try:
        return float(to_si(q[0], q[1])) if q and q[1] else (q[0] if q else None)
    except Exception:  # noqa: BLE001 - the driver reports the bad value as a config error
        return None


def check(elab, scope, kind: str, role: str, params: dict, spans: dict, whole) -> None:
    """The driver-path rules for one ``level`` statement (nothing for an FMU-bound source)."""
    if kind != "level":
        return
    b = driver_bound(elab, role)
    if b is None:
        return
    sink, dev_id, rig = scope.sink, b.device_id, elab.rig
    env = b.device.envelope
    missing = [k for k in NEEDED_ENVELOPE if k not in env]
    if missing:
        sink.error("E365", f"role '{role}' is bound to device '{dev_id}' through a driver, whose "
                           f"envelope lacks {', '.join(missing)}: the driver checks every level "
                           f"and the band against them before it commands the source (declare "
                           f"them in {rig.where('devices', dev_id, 'envelope')})", whole)
    spec = _dialect(b)
    if spec is not None and spec.kind == "acoustic":
        lacking = [v for v in _level_verbs() if v not in spec.commands]
        if lacking:
            sink.error("E366", f"dialect '{spec.name}' of device '{dev_id}' has no command for "
                               f"'level' (missing {', '.join(lacking)}; map them in "
                               f"{rig.where('devices', dev_id)}.driver.map)", whole)
    f = env.get("frequency")
    if not isinstance(f, tuple):
        return
    par = b.device.parameters
    band = [_hz(par[k]) if k in par else d for k, d in (("par_f_lo", f[0]), ("par_f_hi", f[1]))]
    if None in band:
        return
    lo, hi = band
    if not 0 < lo < hi or lo < f[0] * (1 - 1e-9) or hi > f[1] * (1 + 1e-9):
        sink.error("E367", f"the band [{lo:g}, {hi:g}] Hz of the driver-bound device '{dev_id}' "
                           f"(parameters.par_f_lo / par_f_hi in {rig.where('devices', dev_id)}) "
                           f"is empty or outside its envelope frequency [{f[0]:g}, {f[1]:g}] Hz: "
                           f"the driver would refuse the level", whole)


__all__ = ["check"]
