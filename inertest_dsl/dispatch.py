"""The executor's open handler registry: one handler per plan step class.

A handler is ``handler(executor, step) -> None``. The built-in handlers register in
:mod:`inertest_dsl.handlers`; a third party registers a handler for its own step class the same
way::

    from inertest_dsl import register_handler

    @register_handler(MyStep)
    def _my_step(ex, step):
        ex.rig.device(step.role) ...

Lookup walks the step class's MRO, so a subclass of a registered step class inherits its handler
unless it registers its own.

Resuming an interrupted run replays its finished steps *without touching the rig*: a step class
may register a ``replay`` function for that (track state, take the row from the journal); a
step without one is skipped on replay.
"""

from __future__ import annotations

from typing import Any, Callable

Handler = Callable[[Any, Any], None]
_HANDLERS: dict[type, Handler] = {}
_REPLAY: dict[type, Handler] = {}


def register_handler(step_class: type, *,
                     replay: Handler | None = None) -> Callable[[Handler], Handler]:
    """Register ``fn(executor, step)`` as the handler of ``step_class`` (replaces an earlier one).

    Parameters
    ----------
    step_class : type
        A plan step class (a subclass of ``inertest_dsl.plan._Step``).
    replay : callable, optional
        ``replay(executor, step)``, run instead of the handler when a resumed run replays a
        finished step: it must not touch the rig (see :mod:`inertest_dsl.replay`).

    Returns
    -------
    callable
        A decorator that registers the handler and returns it unchanged.
    """

    def deco(fn: Handler) -> Handler:
        _HANDLERS[step_class] = fn
        if replay is not None:
            _REPLAY[step_class] = replay
        else:
            _REPLAY.pop(step_class, None)
        return fn

    return deco


def _lookup(table: dict[type, Handler], step_class: type) -> Handler | None:
    for cls in step_class.__mro__:
        fn = table.get(cls)
        if fn is not None:
            return fn
    return None


def handler_for(step_class: type) -> Handler | None:
    """The handler registered for ``step_class`` or its nearest registered base class."""
    return _lookup(_HANDLERS, step_class)


def replay_for(step_class: type) -> Handler | None:
    """The replay function of ``step_class`` (None: the step is skipped on replay)."""
    return _lookup(_REPLAY, step_class)


def registered() -> dict[type, Handler]:
    """A copy of the registry (step class -> handler)."""
    return dict(_HANDLERS)
