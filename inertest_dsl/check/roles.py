"""Role kinds, the commands each supports, and binding of method roles to rig devices."""

from __future__ import annotations

from .. import ast as A
from ..rigfile import RigFile
from ..source import DiagnosticSink

POSITIONERS = {"rotary_table", "dividing_head", "table_1axis", "table_2axis", "table_3axis",
               "rate_table"}
RATE_CAPABLE = {"rotary_table", "table_1axis", "table_2axis", "table_3axis", "rate_table"}
CHANNELS = {"voltmeter", "daq", "channel", "imu", "accelerometer", "gyro"}
SHAKERS = {"shaker", "vibro_centrifuge", "shock_machine"}

# method role kind -> device kinds that can fill it
ROLE_KINDS: dict[str, set[str]] = {
    "rotary_table": POSITIONERS, "dividing_head": {"dividing_head", "rotary_table", "table_1axis"},
    "table_1axis": {"table_1axis", "rotary_table", "rate_table"}, "rate_table": RATE_CAPABLE,
    "table_2axis": {"table_2axis", "table_3axis"}, "table_3axis": {"table_3axis"},
    "climatic_chamber": {"climatic_chamber"}, "centrifuge": {"centrifuge", "vibro_centrifuge"},
    "shaker": SHAKERS, "vibro_centrifuge": {"vibro_centrifuge"}, "shock_machine": {"shock_machine"},
    "helmholtz": {"helmholtz"}, "acoustic": {"acoustic"}, "rocking_stand": {"rocking_stand"},
    "power_supply": {"power_supply"}, "ambient_monitor": {"ambient_monitor"},
    "voltmeter": CHANNELS, "daq": CHANNELS, "channel": CHANNELS, "imu": CHANNELS,
}

# command verb -> role kinds that accept it
COMMAND_KINDS: dict[str, set[str]] = {
    "move": POSITIONERS, "rate": RATE_CAPABLE, "stop": POSITIONERS | {"centrifuge"},
    "spin": {"centrifuge", "vibro_centrifuge"},
    "sine": SHAKERS, "sweep": SHAKERS, "random": SHAKERS, "shock": SHAKERS | {"shock_machine"},
    "off": SHAKERS | {"helmholtz", "acoustic", "shock_machine"},
    "field": {"helmholtz"}, "level": {"acoustic"},
    "temperature": {"climatic_chamber"}, "soak": {"climatic_chamber"},
}

# procedure parameter type -> role kinds it accepts
PARAM_ROLE_TYPES: dict[str, set[str]] = {
    "rotary_axis": POSITIONERS, "positioner": POSITIONERS, "rate_axis": RATE_CAPABLE,
    "channel": CHANNELS, "chamber": {"climatic_chamber"}, "centrifuge": {"centrifuge"},
    "shaker": SHAKERS, "coils": {"helmholtz"}, "acoustic": {"acoustic"},
    "role": set(ROLE_KINDS),
}


def bind_roles(roles: tuple[A.Role, ...], rig: RigFile, sink: DiagnosticSink) -> dict[str, tuple]:
    """Check every declared role is bound to a device that can fill it (E230–E232).

    Returns role -> (kind, device id, device kind, channel or None) for the bound roles.
    """
    out: dict[str, tuple] = {}
    for role in roles:
        if role.kind not in ROLE_KINDS:
            sink.error("E233", f"unknown role kind '{role.kind}' for role '{role.name}' (known: "
                               f"{', '.join(sorted(ROLE_KINDS))})", role.span)
            continue
        target = rig.roles.get(role.name)
        if target is None:
            sink.error("E230", f"role '{role.name}' is not bound by the rig file {rig.path} "
                               f"(add '{role.name} = \"<device>\"' under [roles])", role.span)
            continue
        dev_id, _, channel = target.partition(".")
        dev = rig.devices[dev_id]
        if dev.kind not in ROLE_KINDS[role.kind]:
            sink.error("E231", f"role '{role.name}' needs a {role.kind}, but device '{dev_id}' "
                               f"({rig.where('devices', dev_id)}) is a {dev.kind}", role.span)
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
        out[role.name] = (role.kind, dev_id, dev.kind, channel or None)
    return out
