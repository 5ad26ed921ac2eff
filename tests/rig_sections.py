"""Rig-file sections that the FMU-rig tests compose into their own small rigs.

Each function returns the TOML text of one ``[site]`` or ``[devices.NAME]`` section (with its
envelope and parameters); :func:`rig_text` joins them under a name and a ``[roles]`` table. The
defaults are those most tests use: a horizontal dividing head, the test site at 50.45 deg.
"""

from __future__ import annotations


def _table(header: str, values: dict[str, object]) -> str:
    def lit(v: object) -> str:
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(lit(x) for x in v) + "]"
        return repr(v)

    return f"[{header}]\n" + "".join(f"{k} = {lit(v)}\n" for k, v in values.items()
                                     if v is not None)


def site(gravity: float = 9.8107, *, gravity_u: str | None = "0 m/s^2",
         azimuth: str | None = "0 deg", latitude: str = "50.45 deg") -> str:
    return _table("site", {"latitude": latitude, "gravity": f"{gravity!r} m/s^2",
                           "gravity_u": gravity_u, "azimuth": azimuth})


def device(name: str, kind: str, *, envelope: dict | None = None,
           parameters: dict | None = None, **keys: object) -> str:
    """A ``[devices.NAME]`` section with optional ``.envelope`` and ``.parameters`` tables."""
    text = _table(f"devices.{name}", {"kind": kind, **keys})
    if envelope:
        text += _table(f"devices.{name}.envelope", envelope)
    if parameters:
        text += _table(f"devices.{name}.parameters", parameters)
    return text


def dividing_head(name: str = "odg5", *, settle: str | None = "0.1 s", rate: str = "360 deg/s",
                  accel: str = "3600 deg/s^2") -> str:
    return device(name, "dividing_head", spindle="horizontal", fmu="positioner", settle=settle,
                  envelope={"angle": ["-720 deg", "720 deg"], "rate": rate, "accel": accel})


def centrifuge(name: str = "cf1", *, radius: float = 1.0, rate: str = "1000 rpm",
               acceleration: str = "80 g", accel: str = "50 rad/s^2",
               parameters: dict | None = None) -> str:
    return device(name, "centrifuge", fmu="centrifuge", parameters=parameters,
                  envelope={"radius": f"{radius!r} m", "rate": rate,
                            "acceleration": acceleration, "accel": accel})


def helmholtz(name: str = "hc1", *, constants: tuple[float, float, float] = (1e-4, 1e-4, 1e-4),
              parameters: dict | None = None) -> str:
    pars = {f"par_coil_constant_{i + 1}": c for i, c in enumerate(constants)}
    return device(name, "helmholtz", fmu="helmholtz", parameters={**pars, **(parameters or {})},
                  envelope={"field": "2 mT", "current": "20 A"})


def power_supply(name: str = "ps1", *, voltage: tuple[str, str] = ("0 V", "18 V"),
                 cmd_V: float = 15.0) -> str:
    return device(name, "power_supply", fmu="power_supply", envelope={"voltage": list(voltage)},
                  parameters={"cmd_V": cmd_V})


def accelerometer(name: str, *, input_range: str | None = "10 g",
                  sample_rate: str | None = "100 Hz", parameters: dict | None = None,
                  **keys: object) -> str:
    env = {"input_range": input_range, "sample_rate": sample_rate}
    return device(name, "accelerometer", fmu="accel_single_axis", channels=["u"], **keys,
                  parameters=parameters,
                  envelope={k: v for k, v in env.items() if v is not None} or None)


def rig_text(name: str, sections: list[str], roles: dict[str, str]) -> str:
    """A whole rig file: its name, the sections in order, then ``[roles]``."""
    return f'name = "{name}"\n' + "\n".join(sections) + "\n" + _table("roles", roles)
