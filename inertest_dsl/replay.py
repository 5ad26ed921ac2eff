"""Resume, executor side: the rig state a run has established, and how to re-establish it.

While a run goes (and while a resumed run replays its finished steps without touching the rig)
:class:`RigState` keeps the last step that set each piece of physical state: the mount, each
chamber's setpoint and the soak that reached it, each axis's position or rate, each spinning
arm, each exciter. :func:`restore_steps` turns that into the steps a resumed run executes
before it continues, in the order physics wants: the mount (re-confirmed by the operator) first,
then each chamber's setpoint and, if the setpoint had been reached, the soak again, then the
axes and exciters.
"""

from __future__ import annotations

from typing import Any, Iterator

from . import plan as P

_ORDER = {"mount": 0, "temperature": 1, "soak": 2, "axis": 3, "spin": 4, "excite": 5}


class RigState:
    """The last step that established each piece of state, keyed by what it set."""

    def __init__(self) -> None:
        self._last: dict[tuple, Any] = {}

    def set(self, key: tuple, step: Any) -> None:
        self._last.pop(key, None)  # re-insert: insertion order is command order
        self._last[key] = step

    def drop(self, key: tuple) -> None:
        self._last.pop(key, None)

    def axis(self, role: str, axis: int, step: Any) -> None:
        self.set(("axis", role, axis), step)

    def stop(self, role: str, axis: int | None) -> None:
        for key in [k for k in self._last if k[0] == "axis" and k[1] == role
                    and (axis is None or k[2] == axis)]:
            del self._last[key]
        self.drop(("spin", role))

    def items(self) -> list[tuple[tuple, Any]]:
        """(key, step) in restore order (by kind, then command order)."""
        return sorted(self._last.items(), key=lambda kv: _ORDER.get(kv[0][0], 9))


def restore_steps(state: RigState) -> Iterator[tuple[str, Any]]:
    """``(op, step)`` pairs a resumed run executes to re-establish ``state``.

    A ``hold`` is not repeated (the time it held was spent before the interruption); a mount
    step is yielded as is (the executor asks the operator to re-confirm it).
    """
    for key, step in state.items():
        if isinstance(step, (P.SetRate, P.Spin, P.Excite)) and step.hold:
            step = step.model_copy(update={"hold": None})
        yield f"restore:{step.op}", step
