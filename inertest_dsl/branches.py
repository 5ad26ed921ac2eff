"""The executor's side of a ``parallel`` block: its branches over the rig's shared time.

The plan gives a block as ``ParallelBegin`` (the step count of each branch), the branches'
steps one branch after another, and ``ParallelEnd``. Steps keep their plan numbers whatever
order they end in; every step still gets its ``StepDone`` (sent as it ends) and every record
its ``Reading``. A rig that implements :class:`~inertest_dsl.rig.SharedTime` runs the branches
together (:mod:`inertest_dsl.concurrent`); on any other rig they run one after another and the
run's conditions say so (``conditions["parallel"]``).
"""

from __future__ import annotations

from typing import Any, Callable

from . import plan as P
from .concurrent import VirtualBranches, WallBranches
from .dispatch import register_handler
from .rig import SharedTime


@register_handler(P.ParallelBegin)
def _begin(ex: Any, s: P.ParallelBegin) -> None:
    """The block's start; the executor runs its branches right after this step."""


@register_handler(P.ParallelEnd)
def _join(ex: Any, s: P.ParallelEnd) -> None:
    """Every branch has ended (the executor joined them before this step)."""


def split(begin: P.ParallelBegin, steps: list[tuple[int, Any]]) -> list[list[tuple[int, Any]]]:
    """The block's ``(n, step)`` list cut into its branches."""
    out, i = [], 0
    for count in begin.branches:
        out.append(steps[i:i + count])
        i += count
    return out


def walk_block(ex: Any, begin: P.ParallelBegin, group: list[tuple[int, Any]], done: int) -> None:
    """The executor's walk at a block: its marker, its branches together (the join follows).

    A run cut inside the block resumes with the whole block (the steps before it replayed, the
    state restored), so no branch is half-replayed beside another that runs.
    """
    last = group[-1][0] if group else ex._n
    if last <= done:  # finished before the interruption
        ex._replay(begin)
        for n, st in group:
            ex._n = n
            ex._replay(st)
        return
    if done and ex._n <= done + 1 and begin.section != "teardown":
        ex._restore(begin)
    ex._run_step(ex._n, begin, pause=True)
    run_block(ex, begin, group, ex._run_step)
    ex._n = last


def run_block(ex: Any, begin: P.ParallelBegin, steps: list[tuple[int, Any]],
              run_step: Callable[[int, Any], None]) -> None:
    """Run the branches of ``begin`` (``steps``: the block's numbered steps, in plan order)."""
    rig = ex.rig
    note = ex.conditions.setdefault("parallel", {}).setdefault(str(begin.id), {
        "where": f"{begin.where.file}:{begin.where.line}", "branches": list(begin.branches)})
    note["t_start"] = ex.now()
    if not isinstance(rig, SharedTime):
        note["mode"] = "in order (this rig cannot share its time between branches)"
        for n, step in steps:
            run_step(n, step)
        note["t_stop"] = ex.now()
        return
    current: dict[int, int] = {}

    def resumed(i: int) -> None:
        ex._n = current.get(i, ex._n)

    if getattr(rig, "time_kind", "virtual") == "wall":
        share: Any = WallBranches(on_resume=resumed)
        note["mode"] = "concurrent (wall time)"
    else:
        share = VirtualBranches(rig.clock.now, rig.pass_time, on_resume=resumed)
        note["mode"] = "concurrent (shared virtual time)"

    def body(i: int, branch: list[tuple[int, Any]]) -> Callable[[], None]:
        def run() -> None:
            for n, step in branch:
                current[i] = n
                ex._n = n
                run_step(n, step)
        return run

    ex.share = share
    rig.share_time(share)
    try:
        share.run([body(i, b) for i, b in enumerate(split(begin, steps))])
    finally:
        rig.share_time(None)
        ex.share = None
        ex._n = steps[-1][0] if steps else ex._n
        note["t_stop"] = ex.now()


__all__ = ["run_block", "split", "walk_block"]
