"""Real-equipment drivers. ``make_driver(device_table)`` builds one from a rig-file binding.

| dialect kind / transport | class |
|---|---|
| rate_table (scpi, ascii) | :class:`~rigs.drivers.table.ScpiRotaryTable` |
| rate_table with an external-input mode | :class:`~rigs.drivers.table_servo.ScpiServoTable` |
| rate_table, device kind centrifuge | :class:`~rigs.drivers.centrifuge.ScpiCentrifuge` |
| chamber (modbus)         | :class:`~rigs.drivers.modbus_chamber.ModbusChamber` |
| chamber (scpi, ascii)    | :class:`~rigs.drivers.ascii_chamber.AsciiChamber` |
| dmm (scpi)               | :class:`~rigs.drivers.dmm.Keysight344xxAcquirer` |
| imu (udp)                | :class:`~rigs.drivers.imu_stream.ImuStreamAcquirer` |
| power_supply (scpi), kind power_supply | :class:`~rigs.drivers.power_supply.ScpiDutSupply` |
| power_supply (scpi), kind helmholtz | :class:`~rigs.drivers.power_supply.ScpiCoilSupply` |
| shaker (scpi)            | :class:`~rigs.drivers.shaker.ScpiShaker` |
| acoustic (scpi)          | :class:`~rigs.drivers.acoustic.ScpiAcoustic` |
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


def si_quantity(text: Any, where: str) -> float:
    """Any rig-file quantity (``"1.0 m"``, ``"60 g"``) -> SI float, or a one-line error."""
    from inertest_dsl.units import to_si as units_to_si

    if isinstance(text, (int, float)) and not isinstance(text, bool):
        return float(text)
    q = split_quantity(str(text))
    try:
        if q is None:
            raise ValueError(text)
        return float(units_to_si(q[0], q[1]))
    except Exception:  # noqa: BLE001 - pint raises many kinds; the reason is the value
        raise ConfigError(f"{where}: expected a quantity with a unit, got {text!r}") from None


def _centrifuge(device: dict[str, Any], binding: dict[str, Any], where: str) -> dict[str, Any]:
    """Radius, g rating and payload of a centrifuge binding, SI."""
    from rigs.drivers.centrifuge import parse_capacity

    env = device.get("envelope", {})
    if "radius" not in env:
        raise ConfigError(f"{where}.envelope.radius: a centrifuge driver needs the radius "
                          "(the g limit is checked at it)")
    out: dict[str, Any] = {"radius": si_quantity(env["radius"], f"{where}.envelope.radius")}
    if "acceleration" in env:
        out["accel_limit"] = si_quantity(env["acceleration"], f"{where}.envelope.acceleration")
    if ("payload" in binding) != ("capacity" in binding):
        raise ConfigError(f"{where}.driver: payload and capacity go together (the g limit with "
                          "the payload is capacity / payload)")
    if "payload" in binding:
        out["payload"] = si_quantity(binding["payload"], f"{where}.driver.payload")
        out["capacity"] = parse_capacity(binding["capacity"], f"{where}.driver.capacity")
        if out["payload"] <= 0:
            raise ConfigError(f"{where}.driver.payload: must be > 0")
    return out


def _supply(device: dict[str, Any], binding: dict[str, Any], spec: Any, res: str, where: str,
            common: dict[str, Any]) -> Any:
    """The DUT's supply (one output) or the coils' supply (three outputs, coil constants)."""
    from rigs.drivers.power_supply import ScpiCoilSupply, ScpiDutSupply, coil_constants

    env = device.get("envelope", {})
    kind = device.get("kind")
    if kind == "helmholtz":
        if "current" not in env:
            raise ConfigError(f"{where}.envelope.current: the coil driver needs the coils' "
                              "current rating")
        kw: dict[str, Any] = {"current_max": si_quantity(env["current"], f"{where}.envelope.current")}
        if "field" in env:
            kw["field_max"] = si_quantity(env["field"], f"{where}.envelope.field")
        if "compliance" in binding:
            kw["compliance"] = si_quantity(binding["compliance"], f"{where}.driver.compliance")
        outputs = binding.get("outputs", [1, 2, 3])
        if not isinstance(outputs, list) or len(outputs) != 3 or \
                not all(isinstance(n, int) and not isinstance(n, bool) for n in outputs):
            raise ConfigError(f"{where}.driver.outputs: expected the three outputs of the pairs "
                              f"east, north, up, e.g. [1, 2, 3]; got {outputs!r}")
        return ScpiCoilSupply(res, spec, constants=coil_constants(device, where),
                              outputs=outputs, **kw, **common)
    if kind != "power_supply":
        raise ConfigError(f"{where}: a {spec.name} supply drives a power_supply or helmholtz "
                          f"device, not a {kind}")
    rng = env.get("voltage")
    if not (isinstance(rng, list) and len(rng) == 2):
        raise ConfigError(f"{where}.envelope.voltage: the supply driver needs the DUT's voltage "
                          "range [min, max] (its top is the OVP level)")
    lo, hi = (si_quantity(v, f"{where}.envelope.voltage") for v in rng)
    kw = {"voltage_range": (lo, hi)}
    if "current" in env:
        kw["current_limit"] = si_quantity(env["current"], f"{where}.envelope.current")
    if "power_on" in binding:
        kw["power_on"] = si_quantity(binding["power_on"], f"{where}.driver.power_on")
    return ScpiDutSupply(res, spec, output=int(binding.get("output", 1)), **kw, **common)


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
    from rigs.drivers.centrifuge import ScpiCentrifuge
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
    if spec.kind == "rate_table" and device.get("kind") == "centrifuge":
        keep = {k: env[k] for k in ("rate_max", "accel_max") if k in env}
        cf = _centrifuge(device, binding, f"{source}: devices.{device_id}")
        return ScpiCentrifuge(res, spec, axis=int(binding.get("axis", 1)), **keep, **cf, **common)
    if spec.kind == "rate_table":
        from rigs.drivers.table_servo import ScpiServoTable, speaks_servo

        table_cls = ScpiServoTable if speaks_servo(spec) else ScpiRotaryTable
        keep = {k: env[k] for k in ("rate_max", "accel_max", "angle_limits") if k in env}
        axes = device.get("axes", 1)
        if isinstance(axes, bool) or not isinstance(axes, int) or not 1 <= axes <= 6:
            raise ConfigError(f"{source}: devices.{device_id}.axes: expected an integer 1..6, "
                              f"got {axes!r}")
        return table_cls(res, spec, axis=int(binding.get("axis", 1)), axes=axes, **keep,
                         **common)
    if spec.kind == "chamber":
        keep = {k: env[k] for k in ("T_range", "ramp_max") if k in env}
        cls = ModbusChamber if spec.transport == "modbus" else AsciiChamber
        return cls(res, spec, loop=int(binding.get("loop", 1)), **keep, **common)
    if spec.kind == "power_supply":
        return _supply(device, binding, spec, res, f"{source}: devices.{device_id}", common)
    if spec.kind == "dmm":
        return Keysight344xxAcquirer(res, spec, channel=binding.get("channel", "v"), **common)
    if spec.kind == "shaker":
        from rigs.drivers.shaker import make_shaker

        return make_shaker(device, binding, spec, res, f"{source}: devices.{device_id}", **common)
    if spec.kind == "acoustic":
        from rigs.drivers.acoustic import make_acoustic

        return make_acoustic(device, binding, spec, res, f"{source}: devices.{device_id}",
                             **common)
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
