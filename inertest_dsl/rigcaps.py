"""Capability helpers until the extended rig boundary (``inertest_dsl.rig``) provides them.

Temporary: :func:`require`, :func:`predicate` and :class:`Exciter` move to ``inertest_dsl.rig``.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping, Protocol, TypeVar, runtime_checkable

from .errors import CapabilityError

T = TypeVar("T")


@runtime_checkable
class Exciter(Protocol):
    """A source driven with a waveform (shaker, coil, power supply of the DUT)."""

    def excite(self, kind: str, params: Mapping[str, float]) -> None: ...


def require(dev: Any, protocol: type[T], role: str, what: str) -> T:
    """``dev`` as a ``protocol`` implementation, or a one-line ``CapabilityError``."""
    if not isinstance(dev, protocol):
        raise CapabilityError(f"role '{role}' on this rig cannot '{what}' (its device is not a "
                              f"{protocol.__name__})", command=what, status="capability")
    return dev


def predicate(dev: Any, name: str, role: str) -> Callable[[], bool]:
    """The ``wait until`` predicate ``name`` of ``dev``, or a one-line ``CapabilityError``."""
    fn = getattr(dev, name, None) if name in ("settled", "in_position", "rate_stable") else None
    if fn is None:
        raise CapabilityError(f"role '{role}' cannot report '{name}' on this rig",
                              command="wait_until", status="capability")
    return fn
