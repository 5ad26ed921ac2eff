"""Shaker statements on a driver-bound vibration controller (E360-E364).

A shaker bound through ``driver = { dialect = ..., profiles = { nav = 3 } }`` runs each statement
as the dialect's commands, so the check refuses what the controller could not be told or what
its driver could not check before commanding real equipment:

* E360 the dialect has no command for the excitation (a ``shock`` without ``start_shock`` ...);
* E361 a random profile that is not one of the controller's stored tests (``driver.profiles``);
* E362 a shock pulse shape that is not among the dialect's shapes (its ``modes``);
* E363 a random profile whose PSD is not declared (``parameters.psd_<name>``): its drive's
  velocity and stroke cannot be checked before it runs (a warning, W247, on a simulated shaker);
* E364 an envelope without the keys the driver checks every demand against (``frequency``,
  ``acceleration``, ``force``, ``moving_mass``).

The dialects ship with the drivers (``rigs``): they are imported here, at check time, only
when installed, so the core stays importable without them.
"""

from __future__ import annotations

from ..psd_profile import PSD_PREFIX

SHAKER_KINDS = ("sine", "sweep", "random", "shock")
NEEDED_ENVELOPE = ("frequency", "acceleration", "force", "moving_mass")


def driver_bound(elab, role: str):
    """The binding of ``role`` when it is a device with a driver, else None."""
    b = elab.bindings.get(role)
    if b is None or b.placeholder or b.device.driver is None:
        return None
    return b


def _dialect(binding):
    try:
        from rigs.dialects import resolve_dialect
    except ModuleNotFoundError:  # drivers not installed (a name missing inside one is a bug)
        return None
    try:
        return resolve_dialect(binding.device.driver.model_dump(exclude_none=True))
    except Exception:  # noqa: BLE001 - the rig file's loader reported a bad dialect already
        return None


def _verbs_of(kind: str) -> tuple[str, ...]:
    try:
        from rigs.drivers.shaker import KIND_VERBS
    except ModuleNotFoundError:  # drivers not installed (a name missing inside one is a bug)
        return ()
    return KIND_VERBS.get(kind, ())


def check(elab, scope, kind: str, role: str, params: dict, spans: dict, whole) -> None:
    """The driver-path rules for one shaker statement (nothing for an FMU-bound shaker)."""
    if kind not in SHAKER_KINDS:
        return
    b = driver_bound(elab, role)
    if b is None:
        return
    sink, dev_id, rig = scope.sink, b.device_id, elab.rig
    where = rig.where("devices", dev_id)
    missing = [k for k in NEEDED_ENVELOPE if k not in b.device.envelope]
    if missing:
        sink.error("E364", f"role '{role}' is bound to device '{dev_id}' through a driver, whose "
                           f"envelope lacks {', '.join(missing)}: the driver checks every demand "
                           f"against them before it commands the shaker (declare them in "
                           f"{rig.where('devices', dev_id, 'envelope')})", whole)
    spec = _dialect(b)
    if spec is not None:
        lacking = [v for v in _verbs_of(kind) if v not in spec.commands]
        if lacking:
            sink.error("E360", f"dialect '{spec.name}' of device '{dev_id}' has no command for "
                               f"'{kind}' (missing {', '.join(lacking)}; map them in "
                               f"{where}.driver.map)", whole)
    if kind == "random":
        name = str(params.get("profile", ""))
        profiles = (b.device.driver.model_extra or {}).get("profiles") or {}
        if not isinstance(profiles, dict) or name not in profiles:
            known = ", ".join(profiles) if isinstance(profiles, dict) and profiles else "none"
            sink.error("E361", f"random profile '{name}' is not a stored test of the controller "
                               f"of device '{dev_id}' (driver.profiles in {where}: {known}; add "
                               f"{name} = <test number>)", spans.get("profile", whole))
        if not isinstance(b.device.parameters.get(PSD_PREFIX + name), str):
            sink.error("E363", f"random profile '{name}' of the driver-bound device '{dev_id}' "
                               f"has no declared PSD: its drive cannot be checked against the "
                               f"velocity and stroke limits before it runs (declare "
                               f"parameters.{PSD_PREFIX}{name} = \"f1 S1, f2 S2, ...\" in "
                               f"{where})", spans.get("profile", whole))
    if kind == "shock" and spec is not None:
        shape = str(params.get("shape", ""))
        shape = "terminal_peak_sawtooth" if shape == "sawtooth" else shape
        if shape not in spec.modes:
            sink.error("E362", f"dialect '{spec.name}' of device '{dev_id}' has no shock shape "
                               f"'{shape}' (shapes: {', '.join(spec.modes) or 'none'})",
                       spans.get("shape", whole))


__all__ = ["check", "driver_bound"]
