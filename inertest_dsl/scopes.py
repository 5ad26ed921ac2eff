"""Run results by scope: a name bound inside a procedure call is that call's, not the method's.

A result is bound in a *scope*: ``None`` for the method's own sections, else the id of the
procedure call whose body assigns it (the ``call`` of the ``BeginCall``/``Derive`` step). Two
scopes may use one name with different shapes (the method's ``cal`` and a thermal procedure's
``cal[T]``): each keeps its own. The flat view (``RunResult.estimates``, what criteria read) is
the method's results, plus the results of inner scopes under names the method does not use (so
a thermal run still shows its inner ``cal[T]``); the method's own result always owns its name.
"""

from __future__ import annotations

from typing import Any, Iterable

Scope = int | None


class ScopedResults:
    """Results keyed by (scope, name), and the flat view of them."""

    def __init__(self) -> None:
        self.by_scope: dict[tuple[Scope, str], Any] = {}  # Estimate | {index: Estimate}
        self.log: list[tuple[Scope, str, Any, Any]] = []  # (scope, target, index, estimate)

    def bind(self, flat: dict[str, Any], scope: Scope, target: str, index: Any,
             est: Any) -> None:
        """Bind ``target[index] = est`` in ``scope`` and update ``flat`` (the method's view)."""
        self.log.append((scope, target, index, est))
        _put(self.by_scope, (scope, target), index, est)
        if scope is None or (None, target) not in self.by_scope:
            _put(flat, target, index, est)

    def lookup(self, name: str, chain: Iterable[Scope]) -> Any:
        """The result ``name`` seen from the innermost scope of ``chain`` outwards."""
        for scope in chain:
            found = self.by_scope.get((scope, name))
            if found is not None:
                return found
        return None

    def of(self, scope: Scope, target: str) -> list[tuple[Any, Any]]:
        """``(index, estimate)`` of every binding of ``target`` in ``scope``, in order."""
        return [(i, e) for s, t, i, e in self.log if s == scope and t == target]


def _put(table: dict, key: Any, index: Any, est: Any) -> None:
    """``table[key] = est`` or ``table[key][index] = est``; a binding of the other shape under
    the same key (one scope reusing a name) is replaced, never a TypeError."""
    if index is None:
        table[key] = est
        return
    held = table.get(key)
    if not isinstance(held, dict):
        held = table[key] = {}
    held[index] = est


__all__ = ["Scope", "ScopedResults"]
