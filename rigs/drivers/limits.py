"""Envelope checks a chamber driver makes before it sends a demand."""

from __future__ import annotations

from inertest_dsl.errors import CapabilityError


def check_demand(rig: str, setpoint: float, ramp: float | None,
                 T_range: tuple[float, float] | None, ramp_max: float | None) -> None:
    """Refuse a setpoint (K) or ramp (K/s) outside the declared envelope; nothing is sent."""
    if T_range is not None and not T_range[0] <= setpoint <= T_range[1]:
        raise CapabilityError(f"{rig}: setpoint {setpoint:.2f} K outside {T_range}",
                              rig=rig, command="set_temperature", status="T_range")
    if ramp is not None and ramp_max is not None and abs(ramp) > ramp_max:
        raise CapabilityError(f"{rig}: ramp {ramp:g} K/s exceeds {ramp_max:g}",
                              rig=rig, command="set_temperature", status="ramp")
