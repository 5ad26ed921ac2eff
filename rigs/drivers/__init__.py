"""Real-equipment drivers. ``make_driver(device_table)`` builds one from a rig-file binding.

| dialect kind / transport | class |
|---|---|
| rate_table (scpi, ascii) | :class:`~rigs.drivers.table.ScpiRotaryTable` |
| chamber (modbus)         | :class:`~rigs.drivers.modbus_chamber.ModbusChamber` |
| chamber (scpi, ascii)    | :class:`~rigs.drivers.ascii_chamber.AsciiChamber` |
| dmm (scpi)               | :class:`~rigs.drivers.dmm.Keysight344xxAcquirer` |
| imu (udp)                | :class:`~rigs.drivers.imu_stream.ImuStreamAcquirer` |
| shaker (scpi)            | :class:`~rigs.drivers.shaker.ScpiShaker` |
"""

from __future__ import annotations

from typing import Any

from inertest_dsl.errors import ConfigError
from inertest_dsl.units import split_quantity
from rigs.dialects import resolve_dialect
from rigs.dialects.units import UNITS, to_si

def quantity(text: Any) -> float | None:
    """``"400 deg/s"`` -> SI float (units of ``rigs.dialects.units``); numbers pass through."""
    if isinstance(text, (int, float)):
        return float(text)
    q = split_quantity(str(text))
    if q is None or (q[1] and q[1] not in UNITS):
        return None
    return to_si(q[0], q[1] or None)


def _envelope(device: dict[str, Any]) -> dict[str, Any]:
    env = device.get("envelope", {})
    out: dict[str, Any] = {}
    if "rate" in env:
        out["rate_max"] = quantity(env["rate"])
    if "accel" in env:
        out["accel_max"] = quantity(env["accel"])
    if isinstance(env.get("angle"), list):
        lo, hi = (quantity(v) for v in env["angle"])
        if lo is not None and hi is not None:
            out["angle_limits"] = (lo, hi)
    if isinstance(env.get("temperature"), list):
        lo, hi = (quantity(v) for v in env["temperature"])
        if lo is not None and hi is not None:
            out["T_range"] = (lo, hi)
    if "ramp" in env:
        out["ramp_max"] = quantity(env["ramp"])
    return {k: v for k, v in out.items() if v is not None}


def make_driver(device: dict[str, Any], *, resource: str | None = None, device_id: str = "",
                source: str = "<rig file>", clock: Any = None, time_scale: float = 1.0,
                **kw: Any) -> Any:
    """The driver for one rig-file device table (``kind``, ``envelope``, ``driver``).

    ``resource`` overrides the binding's ``resource``/``address`` (a simulator's).
    """
    from rigs.drivers.ascii_chamber import AsciiChamber
    from rigs.drivers.dmm import Keysight344xxAcquirer
    from rigs.drivers.imu_stream import ImuStreamAcquirer, parse_bind, parse_source
    from rigs.drivers.modbus_chamber import ModbusChamber
    from rigs.drivers.table import ScpiRotaryTable

    binding = device.get("driver")
    if not isinstance(binding, dict):
        raise ConfigError(f"{source}: devices.{device_id}.driver: a driver table is required")
    spec = resolve_dialect(binding, f"{source}: devices.{device_id}")
    res = resource or binding.get("resource") or binding.get("address")
    if res is None:
        raise ConfigError(f"{source}: devices.{device_id}.driver: resource (or address) is required")
    env = _envelope(device)
    common = {"clock": clock, "time_scale": time_scale, "rig": device_id, **kw}
    if spec.kind == "rate_table":
        keep = {k: env[k] for k in ("rate_max", "accel_max", "angle_limits") if k in env}
        axes = device.get("axes", 1)
        if isinstance(axes, bool) or not isinstance(axes, int) or not 1 <= axes <= 6:
            raise ConfigError(f"{source}: devices.{device_id}.axes: expected an integer 1..6, "
                              f"got {axes!r}")
        return ScpiRotaryTable(res, spec, axis=int(binding.get("axis", 1)), axes=axes, **keep,
                               **common)
    if spec.kind == "chamber":
        keep = {k: env[k] for k in ("T_range", "ramp_max") if k in env}
        cls = ModbusChamber if spec.transport == "modbus" else AsciiChamber
        return cls(res, spec, loop=int(binding.get("loop", 1)), **keep, **common)
    if spec.kind == "dmm":
        return Keysight344xxAcquirer(res, spec, channel=binding.get("channel", "v"), **common)
    if spec.kind == "shaker":
        from rigs.drivers.shaker import make_shaker

        return make_shaker(device, binding, spec, res, f"{source}: devices.{device_id}", **common)
    if spec.kind == "imu":
        common.pop("retries", None)
        where = f"{source}: devices.{device_id}.driver"
        udp = {"bind": parse_bind(binding.get("bind", "auto"), f"{where}.bind")}
        if "source" in binding:
            parse_source(binding["source"], f"{where}.source")  # one-line error, located
            udp["source"] = binding["source"]
        elif str(res).startswith("udp-listen:"):
            raise ConfigError(f"{where}: a udp-listen resource needs source = \"ip[:port]\" "
                              "of the unit (datagrams from anywhere else are ignored)")
        return ImuStreamAcquirer(res, spec, **udp, **common)
    raise ConfigError(f"{source}: devices.{device_id}.driver: no driver for kind {spec.kind!r}")
