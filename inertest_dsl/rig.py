"""The rig boundary: runtime-checkable protocols for everything the executor calls on a rig.

All values are SI floats: rad, rad/s, rad/s^2, K, K/s, s, m/s^2, V. The core talks to a rig only
through these protocols (checked with ``isinstance``); implementations live in ``rigs/`` or in a
third-party package, are found through the entry-point group ``inertest.rigs``
(:mod:`inertest_dsl.rigopen`) and are never imported here.

Devices (``rig.device(role)``) implement some of :class:`RotaryAxis`, :class:`RateAxis`,
:class:`Settling`, :class:`ThermalChamber`, :class:`Exciter` and :class:`Acquirer`; the rig
itself implements :class:`Rig`, which is made of :class:`Mount`, :class:`Ambient`,
:class:`ConditionGuard` and :class:`RunRecordSource`; :class:`SharedTime` is optional (a
``parallel`` block's branches then run together). :func:`require` and :func:`predicate` are
how the executor gets a capability with a one-line :class:`~inertest_dsl.errors.CapabilityError`
when the bound device does not have it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Iterator, Mapping, Protocol, Sequence, TypeVar, runtime_checkable

import numpy as np

from .errors import CapabilityError


@runtime_checkable
class Clock(Protocol):
    """The rig's time base: virtual time on the FMU rig, wall time on a driver rig."""

    def now(self) -> float:
        """Seconds since the run started."""

    def wait(self, dt: float) -> None:
        """Let ``dt`` seconds pass with every setpoint held."""


# ---------------------------------------------------------------------------- devices
@runtime_checkable
class RotaryAxis(Protocol):
    """A positioning device with one or more axes (dividing head, table axis, gimbal)."""

    def move_to(self, angle: float, rate: float | None = None, axis: int = 0) -> None:
        """Move axis ``axis`` (0-based) to ``angle`` rad at up to ``rate`` rad/s; returns in
        position."""

    def angle(self, axis: int = 0) -> float:
        """Measured angle of axis ``axis``, rad."""


@runtime_checkable
class RateAxis(Protocol):
    """A device whose axes run in rate mode (rate table, centrifuge arm)."""

    def set_rate(self, rate: float, axis: int = 0) -> None:
        """Command ``rate`` rad/s on axis ``axis``; returns when the rate is stable."""

    def rate(self, axis: int = 0) -> float:
        """Measured rate of axis ``axis``, rad/s."""

    def stop(self, axis: int | None = None) -> None:
        """Decelerate axis ``axis`` (every axis when ``None``) to rest."""


@runtime_checkable
class ServoAxis(Protocol):
    """A table axis that runs in servo (gyrostabilizer) mode, slaved to a gyro pickoff."""

    def servo_from(self, source: Any, axis: int = 0, lock_window: float = 60.0) -> None:
        """Drive ``axis`` from the pickoff of ``source`` (the device of a channel role); returns
        when locked. Any other motion command on the axis, ``stop`` or the safe state leaves
        servo mode."""


@runtime_checkable
class CrossingReader(Protocol):
    """An axis angle reader that timestamps crossings of equally spaced marks."""

    def crossing_events(self, step: float, start: float = 0.0, axis: int = 0,
                        enable: bool = True) -> None:
        """Arm (``enable``) or disarm the reader of ``axis`` at marks ``start + k * step`` rad."""

    def read_crossings(self, axis: int = 0) -> list[tuple[int, float, float, int]]:
        """Crossings since the last call, in time order: (k, mark angle rad, t s, direction)."""


@runtime_checkable
class Settling(Protocol):
    """The predicates of ``wait until role.<predicate>`` a positioner answers."""

    def settled(self) -> bool:
        """Every axis at rest and in position."""

    def in_position(self) -> bool:
        """Every position-mode axis within its in-position tolerance."""

    def rate_stable(self) -> bool:
        """Every rate-mode axis at its commanded rate."""


@runtime_checkable
class ThermalChamber(Protocol):
    """A climatic chamber."""

    def set_temperature(self, setpoint: float, ramp: float | None = None) -> None:
        """Start moving the setpoint to ``setpoint`` K at ``ramp`` K/s (non-blocking)."""

    def air_temperature(self) -> float:
        """Measured air temperature, K."""

    def out_temperature(self) -> float | None:
        """Measured temperature of the object under test (its sensor or a thermocouple), K."""


@runtime_checkable
class Exciter(Protocol):
    """A source driven with a waveform (shaker, coil, power supply of the DUT)."""

    def excite(self, kind: str, params: Mapping[str, float]) -> None:
        """Start excitation ``kind`` (``sine``, ``dc``, ...) with SI ``params``."""

    def off(self) -> None:
        """Excitation off (part of the safe state)."""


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
        Per-sample kinematics and conditions the rig knows (``angle:<device>:<k>`` rad,
        ``rate:<device>:<k>`` rad/s, ``T_dut`` K). On a simulated rig these are measured or
        nominal values, never the hidden truth.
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
class BlockAcquirer(Protocol):
    """Optional: an acquirer that delivers one record window as consecutive sample blocks, so
    that a record of any length is averaged and written to ``raw.h5`` as it comes, in constant
    memory. The blocks together are exactly the samples ``acquire`` would return."""

    def samples(self, duration: float, interval: float | None = None) -> int:
        """How many samples a window of ``duration`` s takes."""

    def acquire_blocks(self, duration: float, interval: float | None = None,
                       channels: Sequence[str] | None = None,
                       block_samples: int = 65536) -> Iterator[SampleBlock]:
        """The window in blocks of about ``block_samples`` samples."""


# ---------------------------------------------------------------------------- the rig
@runtime_checkable
class Mount(Protocol):
    """(Re)mounting the DUT: the executor asks the operator, then tells the rig."""

    def mount(self, fixture_role: str, C_b_p: np.ndarray) -> None:
        """The DUT is now on ``fixture_role`` with body-to-platform rotation ``C_b_p`` (3x3).

        A simulated rig moves its model; a real rig records it (or has a virtual operator act).
        """


@runtime_checkable
class Ambient(Protocol):
    """Laboratory conditions the rig can measure (CND-30)."""

    def ambient(self) -> dict[str, float]:
        """``{"temperature": K, "pressure": Pa, "humidity": 1}``; empty when it has no sensor."""


@runtime_checkable
class ConditionGuard(Protocol):
    """Rig-side watch of a reached condition (CND-31 abort when it drifts)."""

    def guard_temperature(self, role: str, target: float, band: float) -> None:
        """After a soak: abort the run if ``role``'s air leaves ``target`` ± ``band`` K.

        A rig without a monitor accepts the call and does nothing.
        """


@runtime_checkable
class RunRecordSource(Protocol):
    """What a rig contributes to the run record."""

    simulated: bool
    """True on a virtual rig (FMU models, fake devices, or drivers bound to a simulator lab)."""

    truth: dict[str, dict[str, Any]]
    """Hidden model parameters per device of a simulated rig; empty on real equipment."""

    def equipment(self) -> list[dict[str, Any]]:
        """REC-15/16: one entry per device (``device``, ``kind``/``model``, identity, ...)."""

    def transactions(self, since: int = 0) -> list[dict[str, Any]]:
        """Every command sent and reply received, in time order (empty where there are none).

        ``since`` is a cursor: the entries after the first ``since`` of the full list, so a
        caller that keeps the count it has seen reads only what is new (cost of the new part).
        """


@runtime_checkable
class TruthLabels(Protocol):
    """A simulated rig that can say which injected value an estimated parameter estimates."""

    def expected_value(self, procedure: str, parameter: str,
                       T_dut: float | None = None) -> float | None:
        """The model value ``parameter`` of ``procedure`` estimates (at ``T_dut`` K), or None."""


@runtime_checkable
class Rig(Mount, Ambient, ConditionGuard, RunRecordSource, Protocol):
    """A bound rig: devices by role, a clock, a guaranteed safe state, and its record data."""

    clock: Clock

    def device(self, role: str) -> Any:
        """The object bound to ``role``; it implements some of the device protocols above."""

    def safe_state(self) -> None:
        """Drive every device to its safe state (rates zero, exciters off, chamber to standby).

        Every device is attempted even when an earlier one fails; the failures are then raised
        together as one :class:`~inertest_dsl.errors.RigError`. Idempotent.
        """

    def close(self) -> None:
        """Release every resource (FMU instances, connections). Idempotent."""


@runtime_checkable
class SharedTime(Protocol):
    """Optional: a rig on which the branches of a ``parallel`` block share time.

    While a block runs, the executor hands the rig a scheduler (:mod:`inertest_dsl.concurrent`)
    and every wait of the rig and its devices made from a branch goes through it: on a rig in
    virtual time (``time_kind = "virtual"``) ``share.wait(dt, h_max)`` and
    ``share.wait_until(done, timeout) -> bool`` (the scheduler then drives the time with
    :meth:`pass_time`); on a rig in wall time (``"wall"``) ``share.sleep(wall_seconds)``.
    Without it, the branches run one after another.
    """

    time_kind: str  # "virtual" | "wall"

    def share_time(self, share: Any) -> None:
        """Route the waits of branch threads through ``share`` (None: wait directly again)."""

    def pass_time(self, dt: float, h_max: float) -> None:
        """Let ``dt`` s pass for the whole rig, in steps of at most ``h_max`` (virtual time)."""


# ---------------------------------------------------------------------------- executor helpers
T = TypeVar("T")

PREDICATES: dict[str, type] = {"settled": Settling, "in_position": Settling,
                               "rate_stable": Settling}
"""``wait until`` predicate -> the device protocol that answers it."""


def require(dev: Any, protocol: type[T], role: str, what: str) -> T:
    """``dev`` as a ``protocol`` implementation, or a one-line ``CapabilityError``."""
    if not isinstance(dev, protocol):
        raise CapabilityError(f"role '{role}' on this rig cannot '{what}' (its device is not a "
                              f"{protocol.__name__})", command=what, status="capability")
    return dev


def predicate(dev: Any, name: str, role: str) -> Callable[[], bool]:
    """The bound ``wait until`` predicate ``name`` of ``dev``, or a one-line ``CapabilityError``."""
    proto = PREDICATES.get(name)
    if proto is None or not isinstance(dev, proto):
        raise CapabilityError(f"role '{role}' cannot report '{name}' on this rig",
                              command="wait_until", status="capability")
    return getattr(dev, name)
