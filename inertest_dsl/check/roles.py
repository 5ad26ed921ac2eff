"""Binding of method roles to rig devices (E230–E233); role kinds come from the catalogue."""

from __future__ import annotations

from dataclasses import dataclass

from .. import ast as A
from .. import catalogue as C
from ..rigfile import Device, RigFile, Site
from ..source import DiagnosticSink


@dataclass(frozen=True)
class Binding:
    """A method role bound to a rig device (``meter = "ak10.u"``)."""

    role: str
    role_kind: str  # as declared in the method (``dividing_head``, ``channel``)
    device_id: str
    device: Device
    channel: str | None = None
    placeholder: bool = False  # not bound (E230/E231 said so): a stand-in of the role's kind

    @property
    def device_kind(self) -> str:
        return self.device.kind


def bind_roles(roles: tuple[A.Role, ...], rig: RigFile,
               sink: DiagnosticSink) -> dict[str, Binding]:
    """Check every declared role is bound to a device that can fill it (E230–E233).

    Returns role name -> :class:`Binding`. A role that cannot be bound gets a placeholder
    binding of its declared kind (no envelope), so that its one error does not cascade into
    every statement that uses the role.
    """
    known = C.role_kinds()
    out: dict[str, Binding] = {}
    for role in roles:
        if role.kind not in known:
            sink.error("E233", f"unknown role kind '{role.kind}' for role '{role.name}' (known: "
                               f"{', '.join(sorted(known))})", role.span)
            continue
        target = rig.roles.get(role.name)
        if target is None:
            sink.error("E230", f"role '{role.name}' is not bound by the rig file {rig.path} "
                               f"(add '{role.name} = \"<device>\"' under [roles])", role.span)
            _placeholder(out, role)
            continue
        dev_id, _, channel = target.partition(".")
        dev = rig.devices[dev_id]
        if dev.kind not in C.devices_for_role(role.kind):
            sink.error("E231", f"role '{role.name}' needs a {role.kind}, but device '{dev_id}' "
                               f"({rig.where('devices', dev_id)}) is a {dev.kind}", role.span)
            _placeholder(out, role)
            continue
        for arg in role.args:
            if arg.name == "axes" and isinstance(arg.value, A.Number):
                need = int(arg.value.value)
                if dev.axes < need:
                    sink.error("E232", f"role '{role.name}' needs {need} axes, device '{dev_id}' "
                                       f"has {dev.axes} ({rig.where('devices', dev_id, 'axes')})",
                               arg.span)
            elif arg.name == "spindle" and isinstance(arg.value, A.Var):
                want = arg.value.name
                have = dev.spindle or ("horizontal" if dev.kind == "dividing_head" else "vertical")
                if want != have:
                    sink.error("E232", f"role '{role.name}' needs a {want} spindle, device "
                                       f"'{dev_id}' has a {have} one "
                                       f"({rig.where('devices', dev_id)})", arg.span)
        out[role.name] = Binding(role.name, role.kind, dev_id, dev, channel or None)
    return out


def _placeholder(out: dict[str, Binding], role: A.Role) -> None:
    dev = _synthetic_device(role)
    if dev is not None:
        out[role.name] = Binding(role.name, role.kind, f"({role.name})", dev, None, True)


def _synthetic_device(r: A.Role) -> Device | None:
    """An envelope-free device of the role's kind, with the axes and spindle it asks for."""
    kind = C.kind(r.kind)
    if kind is None or not kind.role_kind and r.kind not in C.ALIASES:
        return None
    axes = next((int(a.value.value) for a in r.args if a.name == "axes"
                 and isinstance(a.value, A.Number)),
                {"table_2axis": 2, "table_3axis": 3}.get(kind.name, 1))
    spindle = next((a.value.name for a in r.args if a.name == "spindle"
                    and isinstance(a.value, A.Var)), None)
    try:
        return Device(kind=kind.name, axes=axes, spindle=spindle)
    except Exception:  # bad axes or spindle: bind_roles and the checks report them
        return None


def synthetic_rig(roles: tuple[A.Role, ...]) -> RigFile:
    """Without a rig file: one envelope-free device per role, so names and units still check.

    The site is a mid latitude (45 deg): schemes that need the Earth's axis out of the horizontal
    (a polar test) then check too; a rig file gives the real one."""
    devices, bind = {}, {}
    for r in roles:
        dev = _synthetic_device(r)
        if dev is not None:
            devices[r.name] = dev
            bind[r.name] = r.name
    return RigFile(name="(no rig file)", devices=devices, roles=bind, path="(no rig file)",
                   site=Site(latitude="45 deg"))


def role_kind_for(param_type: str, rig: RigFile | None, axes: int = 1) -> str:
    """The role kind to assume for a procedure parameter of ``param_type`` in a library file
    (the first rig device that takes it and has ``axes`` axes)."""
    if rig is not None:
        for dev in sorted(rig.devices.values(), key=lambda d: d.axes < axes):
            kind = C.kind(dev.kind)
            if kind is not None and (kind.role_kind if param_type == "role"
                                     else param_type in kind.param_types):
                return dev.kind if kind.role_kind else param_type
    p = C.PARAM_TYPES.get(param_type)
    return p.default_kind if p is not None else "daq"


def bind_by_kind(roles: tuple[A.Role, ...], rig: RigFile) -> RigFile:
    """Bind each procedure role to the rig's first device that can fill it."""
    bind = {}
    for r in roles:
        need = next((int(a.value.value) for a in r.args if a.name == "axes"
                     and isinstance(a.value, A.Number)), 1)
        fits = C.devices_for_role(r.kind)
        target = rig.roles.get(r.name)
        if target is not None:
            dev = rig.devices[target.split(".", 1)[0]]
            if dev.kind not in fits or dev.axes < need:
                # a rig role of the same name but another kind (a library `supply: rotary_axis`
                # on a rig whose `supply` is a power supply), or fewer axes than the procedure drives
                target = None
        if target is None:
            cands = [t for t in rig.roles.values() if rig.devices[t.split(".", 1)[0]].kind in fits]
            target = next((t for t in cands if rig.devices[t.split(".", 1)[0]].axes >= need),
                          cands[0] if cands else None)
        if target is not None:
            bind[r.name] = target
    return rig.model_copy(update={"roles": bind})


__all__ = ["Binding", "bind_by_kind", "bind_roles", "role_kind_for", "synthetic_rig"]
