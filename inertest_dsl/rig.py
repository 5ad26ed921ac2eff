"""Capability protocols between the executor and a rig (FMU, drivers, fake).

All values are SI floats: rad, rad/s, rad/s^2, K, K/s, s, m/s^2, V. The core only talks to a rig
through these small protocols; rig implementations live in ``rigs/`` and are never imported here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Protocol, Sequence, runtime_checkable

import numpy as np


@runtime_checkable
class Clock(Protocol):
    """The rig's time base: virtual time on the FMU rig, wall time on a driver rig."""

    def now(self) -> float:
        """Seconds since the run started."""

    def wait(self, dt: float) -> None:
        """Let ``dt`` seconds pass with every setpoint held."""


@runtime_checkable
class RotaryAxis(Protocol):
    """A positioning axis (dividing head, table axis)."""

    def move_to(self, angle: float, rate: float | None = None) -> None:
        """Move to ``angle`` rad at up to ``rate`` rad/s; returns when in position."""

    def angle(self) -> float:
        """Measured angle, rad."""


@runtime_checkable
class RateAxis(Protocol):
    """An axis in rate mode (rate table, centrifuge arm)."""

    def set_rate(self, rate: float) -> None:
        """Command ``rate`` rad/s; returns when the rate is stable."""

    def rate(self) -> float:
        """Measured rate, rad/s."""

    def stop(self) -> None:
        """Decelerate to rest."""


@runtime_checkable
class ThermalChamber(Protocol):
    """A climatic chamber."""

    def set_temperature(self, setpoint: float, ramp: float | None = None) -> None:
        """Start moving the setpoint to ``setpoint`` K at ``ramp`` K/s (non-blocking)."""

    def air_temperature(self) -> float:
        """Measured air temperature, K."""

    def out_temperature(self) -> float | None:
        """Measured temperature of the object under test (its sensor or a thermocouple), K."""


@dataclass(frozen=True)
class SampleBlock:
    """Samples acquired during one record step.

    Attributes
    ----------
    t : ndarray
        Sample times, s on the run clock.
    channels : mapping of str to ndarray
        One array per channel, native output units (V, counts, ...).
    context : mapping of str to ndarray
        Per-sample kinematics and conditions the rig knows (``f_x`` ... m/s^2, ``omega_x`` ...
        rad/s, ``T_dut`` K). On a simulated rig these are *nominal* (commanded) values, never
        the hidden truth.
    """

    t: np.ndarray
    channels: Mapping[str, np.ndarray]
    context: Mapping[str, np.ndarray] = field(default_factory=dict)


@runtime_checkable
class Acquirer(Protocol):
    """A channel source: the DUT outputs through a DAQ or a digital interface."""

    def channels(self) -> Sequence[str]:
        """Names of the channels it can record."""

    def acquire(self, duration: float, interval: float | None = None,
                channels: Sequence[str] | None = None) -> SampleBlock:
        """Record for ``duration`` s at ``interval`` s (default: the native sample rate)."""


@runtime_checkable
class Mountable(Protocol):
    """The fixture that holds the DUT: a (re)mount replaces the body-to-platform rotation."""

    def set_mount(self, C_b_p: np.ndarray) -> None:
        """Install the DUT with body-to-platform rotation ``C_b_p`` (3x3, proper orthogonal)."""


@runtime_checkable
class Rig(Protocol):
    """A bound rig: devices by role, a clock, and a guaranteed safe state."""

    clock: Clock

    def device(self, role: str) -> Any:
        """The object bound to ``role``; it implements some of the protocols above."""

    def safe_state(self) -> None:
        """Drive every device to its safe state (rates zero, exciters off, chamber to standby)."""

    def close(self) -> None:
        """Release every resource (FMU instances, connections)."""
