"""The branches of a ``parallel`` block, run concurrently on one rig (docs/execution.md).

Each branch is a list of plan steps run in its own thread, but only one branch runs at a time:
a branch gives up its turn only where the rig would let time pass (a wait, a move until in
position, a settle), so the rig's devices are never driven from two threads at once and the
documents go to the subscribers one by one.

* :class:`VirtualBranches` (a rig in virtual time, the FMU rig): time passes only when the
  scheduler says so. When every branch waits, it advances the rig to the earliest wake-up (in
  0.1 s polls while a branch waits for a device condition) and resumes the branches that are
  due in the order (time they became due, branch index). The run is a pure function of the
  plan and the seed: bitwise-reproducible. A record of one branch advances the rig itself,
  one 1-s equipment block at a time, and lets the other branches act between blocks; one
  record acquires at a time.
* :class:`WallBranches` (a driver rig, wall time): a branch gives up its turn while it sleeps,
  so the commands of the branches go out as they fall due and their waits overlap; the
  instrument I/O of the run is one conversation at a time (a record's acquisition is one).

A failure in any branch (a rig fault, a timeout, an interrupt) stops every branch at its next
wait (:class:`BranchAborted`), and the first failure is raised to the executor, which then runs
teardown and the safe state as after any failure.
"""

from __future__ import annotations

import contextlib
import math
import threading
import time
from typing import Any, Callable, Iterator

from .errors import RunAborted

POLL_STEP = 0.1  # s of rig time between polls of a device condition (as the FMU rig polls)
COARSE_STEP = 10.0  # s, the FMU rig's step during plain waits
_SLICE = 0.02  # s of wall time between abort checks of a sleeping branch
_EPS = 1e-9


class BranchAborted(RunAborted):
    """Another branch of the parallel block failed, or the run was interrupted."""


class _Branch:
    def __init__(self, index: int, body: Callable[[], None]) -> None:
        self.index, self.body = index, body
        self.kind = "start"  # start | time | until | done
        self.t_due = 0.0  # time: when it wakes; until: when it started waiting
        self.h_max = COARSE_STEP
        self.done_fn: Callable[[], bool] | None = None
        self.timeout = math.inf
        self.result = True  # until: whether the condition came true (False: timeout)
        self.due_at: float | None = None  # until: when it was first found due
        self.error: BaseException | None = None
        self.inject: BaseException | None = None


class VirtualBranches:
    """Deterministic co-simulation of the branches on a rig in virtual time.

    Parameters
    ----------
    now : callable
        The rig's time, s.
    pass_time : callable
        ``pass_time(dt, h_max)``: advance the rig by ``dt`` s in steps of at most ``h_max``.
    on_resume : callable
        ``on_resume(index)`` in the branch's thread each time branch ``index`` gets its turn.
    """

    kind = "virtual"

    def __init__(self, now: Callable[[], float], pass_time: Callable[[float, float], None],
                 on_resume: Callable[[int], None] = lambda i: None) -> None:
        self._now, self._pass_time, self._on_resume = now, pass_time, on_resume
        self._cv = threading.Condition()
        self._turn: int | None = None
        self._local = threading.local()
        self._branches: list[_Branch] = []
        self.abort: BaseException | None = None
        self._recorder: int | None = None

    # ------------------------------------------------------------ called from a branch
    def in_branch(self) -> bool:
        """Whether the calling thread is one of this block's branches."""
        return getattr(self._local, "branch", None) is not None

    def wait(self, dt: float, h_max: float = COARSE_STEP) -> None:
        """Let ``dt`` s of rig time pass for the calling branch."""
        b = self._local.branch
        b.kind, b.t_due, b.h_max = "time", self._now() + max(dt, 0.0), h_max
        self._park(b)

    def wait_until(self, done: Callable[[], bool], timeout: float) -> bool:
        """Wait until ``done()`` (polled every 0.1 s of rig time, first after one poll);
        False when ``timeout`` s passed first."""
        b = self._local.branch
        b.kind, b.t_due, b.done_fn, b.timeout = "until", self._now(), done, timeout
        b.due_at = None
        self._park(b)
        b.done_fn = None
        return b.result

    def checkpoint(self) -> None:
        """Let the branches that are due by now act (between the blocks of a record)."""
        self.wait(0.0)

    @contextlib.contextmanager
    def recording(self) -> Iterator[None]:
        """One record acquires at a time: wait for the acquisition of another branch."""
        b = self._local.branch
        if self._recorder is not None and self._recorder != b.index:
            self.wait_until(lambda: self._recorder is None, math.inf)
        self._recorder = b.index
        try:
            yield
        finally:
            self._recorder = None

    def _park(self, b: _Branch) -> None:
        if self.abort is not None:
            raise BranchAborted(f"parallel block stopped: {_what(self.abort)}")
        with self._cv:
            self._turn = None
            self._cv.notify_all()
            while self._turn != b.index:
                self._cv.wait()
        self._on_resume(b.index)
        if b.inject is not None:
            e, b.inject = b.inject, None
            raise e

    # ------------------------------------------------------------ the scheduler (caller's thread)
    def run(self, bodies: list[Callable[[], None]]) -> None:
        """Run ``bodies`` (one per branch) to the end; raise the first failure."""
        self._branches = [_Branch(i, body) for i, body in enumerate(bodies)]
        threads = [threading.Thread(target=self._thread, args=(b,), daemon=True,
                                    name=f"parallel-branch-{b.index}") for b in self._branches]
        for t in threads:
            t.start()
        try:
            for b in self._branches:  # each runs until its first wait, in branch order
                self._give(b)
            while True:
                live = [b for b in self._branches if b.kind != "done"]
                if not live:
                    break
                if self.abort is not None:
                    self._drain(live)
                    break
                b = self._next_due(live)
                if b is not None:
                    self._give(b)
                else:
                    self._advance(live)
        except BaseException as e:  # noqa: BLE001 - an interrupt of the scheduling thread
            if self.abort is None:
                self.abort = e
            self._drain([b for b in self._branches if b.kind != "done"])
        for t in threads:
            t.join()
        if self.abort is not None:
            raise self.abort

    def _thread(self, b: _Branch) -> None:
        self._local.branch = b
        with self._cv:
            while self._turn != b.index:
                self._cv.wait()
        try:
            self._on_resume(b.index)
            if b.inject is not None:
                raise b.inject
            b.body()
        except BaseException as e:  # noqa: BLE001 - handed to the scheduler
            b.error = e
            if self.abort is None and not isinstance(e, BranchAborted):
                self.abort = e
        finally:
            b.kind = "done"
            with self._cv:
                self._turn = None
                self._cv.notify_all()

    def _give(self, b: _Branch) -> None:
        """Hand the turn to ``b`` and wait until it waits again or ends."""
        with self._cv:
            self._turn = b.index
            self._cv.notify_all()
            while self._turn is not None:
                try:
                    self._cv.wait()
                except BaseException as e:  # noqa: BLE001 - Ctrl-C/signal: stop at its next wait
                    if self.abort is None:
                        self.abort = e

    def _drain(self, live: list[_Branch]) -> None:
        """Stop every branch still waiting: each raises :class:`BranchAborted` where it waits."""
        for b in live:
            if b.kind == "done":
                continue
            b.inject = BranchAborted(f"parallel block stopped: {_what(self.abort)}")
            self._give(b)
            while b.kind != "done":  # it waited again while unwinding: stop it there too
                b.inject = BranchAborted(f"parallel block stopped: {_what(self.abort)}")
                self._give(b)

    def _next_due(self, live: list[_Branch]) -> _Branch | None:
        now = self._now()
        due: list[tuple[float, int, _Branch]] = []
        for b in live:
            if b.kind == "time" and b.t_due <= now + _EPS:
                due.append((b.t_due, b.index, b))
            elif b.kind == "until" and b.due_at is not None:
                due.append((b.due_at, b.index, b))  # found due earlier, still waiting its turn
            elif b.kind == "until" and now > b.t_due + _EPS:
                if b.done_fn():
                    b.result, b.due_at = True, now
                    due.append((now, b.index, b))
                elif now - b.t_due > b.timeout:
                    b.result, b.due_at = False, now
                    due.append((now, b.index, b))
        if not due:
            return None
        return min(due, key=lambda x: (x[0], x[1]))[2]

    def _advance(self, live: list[_Branch]) -> None:
        now = self._now()
        waits = [b for b in live if b.kind == "time"]
        polls = [b for b in live if b.kind == "until"]
        h = min((b.t_due - now for b in waits), default=math.inf)
        if polls:
            h, h_max = min(h, POLL_STEP), POLL_STEP
        else:
            h_max = min(b.h_max for b in waits)
        if not math.isfinite(h) or h <= 0:
            raise RuntimeError("parallel block: no branch can go on (scheduler state "
                               f"{[(b.index, b.kind) for b in live]})")
        self._pass_time(h, h_max)


class WallBranches:
    """The branches on a rig in wall time: a branch gives up its turn while it sleeps."""

    kind = "wall"

    def __init__(self, on_resume: Callable[[int], None] = lambda i: None) -> None:
        self._on_resume = on_resume
        self._baton = threading.Lock()
        self._local = threading.local()
        self.abort: BaseException | None = None

    def in_branch(self) -> bool:
        return getattr(self._local, "index", None) is not None

    def sleep(self, seconds: float) -> None:
        """Sleep ``seconds`` of wall time without the turn (the other branches go on)."""
        self._check()
        self._baton.release()
        try:
            end = time.monotonic() + max(seconds, 0.0)
            while self.abort is None:
                left = end - time.monotonic()
                if left <= 0:
                    break
                time.sleep(min(left, _SLICE))
        finally:
            self._baton.acquire()
            self._on_resume(self._local.index)
        self._check()

    def checkpoint(self) -> None:
        self._check()

    @contextlib.contextmanager
    def recording(self) -> Iterator[None]:
        yield  # the acquisition holds the turn: one record at a time

    def _check(self) -> None:
        if self.abort is not None:
            raise BranchAborted(f"parallel block stopped: {_what(self.abort)}")

    def run(self, bodies: list[Callable[[], None]]) -> None:
        errors: list[BaseException | None] = [None] * len(bodies)

        def thread(i: int, body: Callable[[], None]) -> None:
            self._local.index = i
            self._baton.acquire()
            try:
                self._on_resume(i)
                self._check()
                body()
            except BaseException as e:  # noqa: BLE001 - handed to the caller
                errors[i] = e
                if self.abort is None and not isinstance(e, BranchAborted):
                    self.abort = e
            finally:
                self._baton.release()

        threads = [threading.Thread(target=thread, args=(i, body), daemon=True,
                                    name=f"parallel-branch-{i}") for i, body in enumerate(bodies)]
        for t in threads:
            t.start()
        for t in threads:
            while t.is_alive():
                try:
                    t.join(0.05)
                except BaseException as e:  # noqa: BLE001 - Ctrl-C/signal: stop every branch
                    if self.abort is None:
                        self.abort = e
        if self.abort is not None:
            raise self.abort


def _what(e: BaseException | None) -> str:
    if e is None:
        return "stopped"
    text = str(e)
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


__all__ = ["BranchAborted", "POLL_STEP", "VirtualBranches", "WallBranches"]
