"""The executor: walks the plan's command stream over a Rig, dispatching by step class.

Lifecycle: ``RunStart``; setup and sequence, one ``StepDone`` per step (with the rig's
transactions of that step), ``Reading``, ``PromptAnswered`` and ``EstimateDone`` as they happen;
teardown always, then the rig's safe state, whatever stopped the sequence (a rig fault, any
exception, Ctrl-C, SIGTERM/SIGHUP); ``VerdictDone`` per criterion of a completed run; ``RunStop``.
Every document goes to every subscriber in order (:mod:`inertest_dsl.documents`); a subscriber
that raises is recorded in the fault and does not stop the run. Handlers are found in the open
registry of :mod:`inertest_dsl.dispatch`; the built-in ones are in :mod:`inertest_dsl.handlers`
and :mod:`inertest_dsl.calls`.

A resumed run (``resume=ResumeLog``) replays its finished steps without touching the rig and
without emitting anything, re-establishes the state physics demands (``restore:*`` steps, see
:mod:`inertest_dsl.replay`), then continues with the first unfinished step.
"""

from __future__ import annotations

import inspect
import time
import uuid
from datetime import datetime, timezone
from typing import Any, Callable, Iterable

import numpy as np

from . import branches as _branches  # parallel blocks (and their markers' handlers)
from . import calls as _calls  # noqa: F401 - registers the call handlers
from . import documents as D
from . import handlers as _handlers  # noqa: F401 - registers the device handlers
from . import plan as P
from .calls import STOPPED_SKIPS, Frame
from .dispatch import handler_for, replay_for
from .errors import ConfigError, InertestError
from .estimates import Estimate
from .operator import Operator
from .reduction import BATCHES, batch_u
from .replay import RigState, restore_steps
from .rig import Ambient, ConditionGuard, RunRecordSource
from .runresult import Reading, RunResult
from .scopes import Scope, ScopedResults
from .verdicts import Verdict, evaluate, overall

Progress = Callable[[int, int, Any, "Executor"], None]
_batch_u = batch_u  # the old private name

__all__ = ["Executor", "Operator", "RunResult", "Reading", "RunInterrupted", "new_run_id",
           "BATCHES", "Frame"]


class RunInterrupted(KeyboardInterrupt):
    """A signal (SIGTERM, SIGHUP) ends the run like Ctrl-C: teardown, safe state, record."""


def new_run_id(t: float | None = None) -> str:
    """A run id: UTC start stamp plus 8 random hex digits (also the run folder's name)."""
    stamp = datetime.fromtimestamp(time.time() if t is None else t,
                                   timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    return f"{stamp}-{uuid.uuid4().hex[:8]}"


def _err(e: BaseException) -> str:
    return str(e) if isinstance(e, InertestError) and str(e) else f"{type(e).__name__}: {e}"


def _step_classes() -> list[type]:
    return list(P.Step.__args__[0].__args__)  # type: ignore[attr-defined]


class Executor:
    """Runs one plan on one rig and emits the run's documents.

    Parameters
    ----------
    plan : Plan
        The checked plan.
    rig : Rig
        The bound rig (the caller opens and closes it).
    operator : Operator, optional
        Who answers prompts (default: automatic answers).
    subscribers : iterable of callable
        ``subscriber(doc)`` for every document, in order.
    run_id : str, optional
        Carried in every document (default: a new one; a resumed run keeps the log's).
    dut, seed, operator_name :
        Recorded in the ``RunStart``.
    keep_raw : bool
        Keep the raw sample blocks in the ``Reading`` documents (for the subscribers).
    raw_in_memory : bool
        Keep them also in the :class:`RunResult` (False when a run folder writes them to
        ``raw.h5``: then memory does not grow with the samples of a run).
    progress : callable, optional
        ``progress(n, total, step, executor)`` before each step.
    resume : ResumeLog, optional
        Continue an interrupted run after its step ``done_steps``.
    simulated : bool, optional
        Overrides the rig's own ``simulated`` flag in the ``RunStart``.
    """

    def __init__(self, plan: P.Plan, rig: Any, operator: Operator | None = None,
                 subscribers: Iterable[D.Subscriber] = (), *, run_id: str | None = None,
                 dut: dict[str, str] | None = None, seed: int | None = None,
                 operator_name: str | None = None, keep_raw: bool = True,
                 progress: Progress | None = None, resume: D.ResumeLog | None = None,
                 simulated: bool | None = None,
                 callbacks: Iterable[D.Subscriber] = (), raw_in_memory: bool = True) -> None:
        self.plan, self.rig = plan, rig
        self.operator = operator or Operator()
        self.keep_raw, self.progress, self.resume = keep_raw, progress, resume
        self.run_id = run_id or (resume.run_id if resume is not None else new_run_id())
        self.dut, self.seed, self.operator_name = dict(dut or {}), seed, operator_name
        self._simulated = simulated
        self.result = RunResult(plan, keep_blocks=raw_in_memory)
        self.subscribers: list[D.Subscriber] = [self.result, *subscribers, *callbacks]
        self.frames: list[Frame] = []
        self.pause_requested = False
        self.stopping = False  # teardown/safe state under way: signals no longer interrupt
        self.mount: tuple[str, np.ndarray] | None = None
        self.last_setpoint: dict[str, float] = {}
        self.state = RigState()
        self.conditions: dict[str, dict] = {}
        self.estimates: dict[str, Any] = {}  # the method's view (what criteria read)
        self.estimate_log: list[tuple[str, Any, Estimate]] = []
        self.scoped = ScopedResults()  # by (scope, name): a procedure's names are its own
        self.stopped_calls: dict[int, str] = {}  # call id -> why its estimator's watch stopped it
        self.replaying = False
        self.share: Any = None  # the branches' shared time while a parallel block runs
        self.t_offset = float(resume.t_virtual) if resume is not None else 0.0
        self._faults: list[str] = []  # estimator and subscriber failures of a run that goes on
        self._sub_failures: dict[int, int] = {}
        self._emitting = False
        self._pending: str | None = None
        self._n_tx = 0
        # the rig does not change during a run: its optional parts are looked up once
        self._records = isinstance(rig, RunRecordSource)
        self._tx_cursor = self._records and _takes_since(rig)
        self._ambient = isinstance(rig, Ambient)
        self._guard = isinstance(rig, ConditionGuard)
        self._n = 0
        self.handlers: dict[str, Callable[[Any], None]] = {}
        missing = set()
        for cls in _step_classes():
            op = cls.model_fields["op"].default
            fn = handler_for(cls)
            if fn is None:
                missing.add(op)
            else:
                self.handlers[op] = fn.__get__(self)  # bound: handler(step)
        assert not missing, f"executor has no handler for {missing}"

    # ------------------------------------------------------------ documents
    def emit(self, doc: Any) -> None:
        """Send ``doc`` to every subscriber; a failing subscriber is recorded, never fatal.

        A signal arriving meanwhile takes effect once every subscriber has the document.
        """
        self._emitting = True
        try:
            for sub in self.subscribers:
                try:
                    sub(doc)
                except Exception as e:  # noqa: BLE001 - a subscriber must not kill the run
                    n = self._sub_failures.get(id(sub), 0)
                    self._sub_failures[id(sub)] = n + 1
                    if n == 0:
                        name = getattr(sub, "__qualname__", type(sub).__name__)
                        self._faults.append(f"subscriber {name} failed on {doc.kind}: "
                                            f"{type(e).__name__}: {e}")
        finally:
            self._emitting = False
        if self._pending is not None and not self.stopping:
            reason, self._pending = self._pending, None
            raise RunInterrupted(reason)

    def interrupt(self, reason: str) -> None:
        """Abort the run now, like Ctrl-C (called from a signal handler).

        During teardown and the safe state it is only noted; while a document is being handed
        to the subscribers it waits until every subscriber has it.
        """
        if self.stopping:
            self.note_fault(f"{reason} during teardown/safe state (not interrupted)")
        elif self._emitting:
            self._pending = reason
        else:
            # kept pending as well: a handler that lands where Python only reports exceptions
            # ("Exception ignored in ...": a finaliser, an isinstance hook) loses the raise, and
            # the step's StepDone raises it then
            self._pending = reason
            raise RunInterrupted(reason)

    def note_fault(self, text: str) -> None:
        """Add ``text`` to the run's fault without stopping it (a signal during teardown)."""
        self._faults.append(text)

    def now(self) -> float:
        """Run time, s: the rig clock (plus the interrupted part of a resumed run)."""
        return self.rig.clock.now() + self.t_offset

    def prompted(self, text: str, confirm: bool, answer: str) -> None:
        self.emit(D.PromptAnswered(run_id=self.run_id, t=self.now(), text=text, confirm=confirm,
                                   answer=answer))

    def reading(self, step: P.Record, row: dict[str, Any], block: Any) -> None:
        self.emit(D.Reading(run_id=self.run_id, n=self._n, call=step.call, row=row,
                            block=block if self.keep_raw else None))

    def raw_streams(self, call: int | None = None) -> list[Any]:
        """Raw-sample sinks of the record step about to run (``open_raw_stream`` of the
        subscribers that write raw files; none without ``keep_raw``)."""
        if not self.keep_raw:
            return []
        out = []
        for sub in self.subscribers:
            opener = getattr(sub, "open_raw_stream", None)
            if opener is not None:
                sink = opener(self.run_id, self._n, call)
                if sink is not None:
                    out.append(sink)
        return out

    def replayed_row(self, step: P.Record) -> dict[str, Any]:
        """The row a finished record step took, from the resume log."""
        row = self.resume.readings.get(self._n) if self.resume is not None else None
        if row is None:
            raise ConfigError(f"resume: the journal has no reading for step {self._n} "
                              f"(record '{step.label}' at {step.where.file}:{step.where.line})")
        return dict(row)

    def stop_call(self, begin: P.BeginCall, reason: str) -> None:
        """A call's watch found what ends its excitation (first anomaly of an over-range
        test): its remaining exciting and measuring steps are skipped, the rest still runs."""
        self.stopped_calls[begin.id] = reason
        self.conditions.setdefault("stopped_calls", {})[str(begin.id)] = {
            "procedure": begin.procedure, "reason": reason, "t": self.now()}

    def bind(self, target: str | None, index: Any, est: Estimate, scope: Scope = None) -> None:
        """Bind a result in ``scope`` (None: the method's; else the id of the call whose body
        assigns it, :mod:`inertest_dsl.scopes`) and announce it."""
        if target is None:
            return
        self.estimate_log.append((target, index, est))
        self.scoped.bind(self.estimates, scope, target, index, est)
        if not self.replaying:
            self.emit(D.EstimateDone(run_id=self.run_id, target=target, index=index,
                                     procedure=est.procedure, scope=scope,
                                     estimate=D.estimate_doc(target, index, est), live=est))

    def scope_chain(self) -> list[Scope]:
        """The scopes a name is looked up in now: the open calls innermost first, then the
        method."""
        return [f.step.id for f in reversed(self.frames)] + [None]

    def estimate_failed(self, target: str | None, index: Any, procedure: str,
                        e: BaseException) -> None:
        if self.replaying:
            return
        label = target if index is None else f"{target}[{index}]"
        self._faults.append(f"estimate {label} ({procedure}): {type(e).__name__}: {e}")
        self.emit(D.EstimateDone(run_id=self.run_id, target=target, index=index,
                                 procedure=procedure, error=f"{type(e).__name__}: {e}"))

    # ------------------------------------------------------------ rig record data
    def _record_data(self, name: str, default: Any) -> Any:
        """``rig.<name>`` (RunRecordSource) or ``default``; a failure is a fault, not an abort."""
        if not self._records:
            return default
        try:
            value = getattr(self.rig, name)
            return value() if callable(value) else value
        except Exception as e:  # noqa: BLE001 - record data never stops a run
            self._faults.append(f"rig {name}: {type(e).__name__}: {e}")
            return default

    def guard_temperature(self, role: str, target: float, band: float) -> None:
        """A reached chamber condition the rig then watches (CND-31), where it can."""
        if self._guard:
            self.rig.guard_temperature(role, target, band)

    def _new_transactions(self) -> list[dict]:
        """The rig's transactions since the last call (``RunRecordSource`` cursor)."""
        if not self._records:
            return []
        try:
            if self._tx_cursor:
                new = list(self.rig.transactions(since=self._n_tx))
            else:  # a rig written before the cursor: the whole list, sliced here
                new = list(self.rig.transactions()[self._n_tx:])
        except Exception as e:  # noqa: BLE001 - record data never stops a run
            self._faults.append(f"rig transactions: {type(e).__name__}: {e}")
            return []
        self._n_tx += len(new)
        return new

    # ------------------------------------------------------------ lifecycle
    def run(self) -> RunResult:
        """Run the plan; never raises for a run that has started (the fault says why)."""
        start_utc, wall0 = time.time(), time.perf_counter()
        total = len(self.plan.setup) + len(self.plan.sequence) + len(self.plan.teardown)
        self._total = total
        simulated = self._simulated
        if simulated is None:
            simulated = bool(self._record_data("simulated", True))
        self.emit(D.RunStart(
            run_id=self.run_id, title=self.plan.title, version=self.plan.version,
            method_file=self.plan.method_file, method_sha256=self.plan.method_sha256,
            rig_file=self.plan.rig_file, rig_sha256=self.plan.rig_sha256, simulated=simulated,
            dut=self.dut, seed=self.seed, start_utc=start_utc, n_steps=total,
            operator=self.operator_name, equipment=self._record_data("equipment", []),
            truth=self._record_data("truth", {}),
            resumed_from_step=None if self.resume is None else self.resume.done_steps + 1))
        status, faults = "completed", []
        try:
            self._walk(list(self.plan.setup) + list(self.plan.sequence))
        except (InertestError, KeyboardInterrupt) as e:
            status = "aborted"
            faults.append(f"{type(e).__name__}: {e}")
        except Exception as e:  # noqa: BLE001 - any failure ends in teardown and safe state
            status = "failed"
            faults.append(f"{type(e).__name__}: {e}")
        self.stopping = True
        try:
            self._walk(self.plan.teardown)
        except (Exception, KeyboardInterrupt) as e:  # noqa: BLE001
            faults.append(f"teardown: {_err(e)}")
            if status == "completed":
                status = "aborted"
        try:
            self.rig.safe_state()
        except (Exception, KeyboardInterrupt) as e:  # noqa: BLE001
            faults.append(f"safe state: {_err(e)}")
        self._close_ambient()
        t_virtual, wall = self.now(), time.perf_counter() - wall0
        verdicts = self._evaluate() if status == "completed" else []
        outcome = overall(verdicts) if status == "completed" else "ABORTED"
        tail = self._new_transactions()
        fault = "; ".join(faults + self._faults) or None
        n_faults = len(self._faults)
        self.emit(D.RunStop(run_id=self.run_id, status=status, outcome=outcome, fault=fault,
                            t_virtual=t_virtual, wall=wall, stop_utc=time.time(),
                            conditions=self.conditions, transactions=tail))
        if len(self._faults) > n_faults:  # a subscriber failed on the RunStop itself
            self.result.fault = "; ".join(faults + self._faults)
        return self.result

    def request_pause(self) -> None:
        """Ask for a pause at the next safe point (between steps); a second request aborts."""
        if self.pause_requested:
            raise KeyboardInterrupt
        self.pause_requested = True

    def _walk(self, steps: list) -> None:
        done = self.resume.done_steps if self.resume is not None else 0
        it = iter(steps)
        for step in it:
            self._n += 1
            if isinstance(step, P.ParallelBegin):
                _branches.walk_block(self, step, [(self._n + 1 + k, next(it))
                                                  for k in range(sum(step.branches))], done)
                continue
            if self._n <= done:
                self._replay(step)
                continue
            if done and self._n == done + 1 and step.section != "teardown":
                self._restore(step)  # a completed sequence needs none: teardown sets its own
            self._run_step(self._n, step, pause=True)

    def _run_step(self, n: int, step: Any, pause: bool = False) -> None:
        """One live step: the pause point (between steps of the main walk), the skip of a
        stopped call's exciting and measuring steps, progress, dispatch."""
        if pause and self.pause_requested and step.section != "teardown":
            self.pause_requested = False
            where = f"{step.op} at {step.where.file}:{step.where.line}"
            choice = self.operator.pause(where)
            self.prompted(f"pause: {where}", True, choice)
            if choice != "resume":
                from .errors import RunAborted

                raise RunAborted(f"operator aborted the run before {where}")
        if step.call in self.stopped_calls and step.op in STOPPED_SKIPS:
            return  # its call was stopped by its watch: skip what excites or measures
        if self.progress:
            self.progress(n, self._total, step, self)
        self._step(n, step.op, step, self._handler(step))

    def _handler(self, step: Any) -> Callable[[Any], None]:
        fn = self.handlers.get(step.op)
        if fn is not None and type(step) in _step_classes():
            return fn
        found = handler_for(type(step))
        if found is None:
            def missing(_step: Any) -> None:
                raise ConfigError(f"no handler for step '{step.op}' "
                                  f"({type(step).__qualname__}): register one with "
                                  "inertest_dsl.register_handler")
            return missing
        return found.__get__(self)

    def _step(self, n: int, op: str, step: Any, fn: Callable[[Any], None]) -> None:
        t0, w0 = self.now(), time.monotonic()  # same clock as driver traces
        status, error = "done", None
        try:
            self._sample_ambient()
            fn(step)
        except BaseException as e:
            status, error = "failed", _err(e)
            if isinstance(e, RunInterrupted):
                self._pending = None  # it is being obeyed
            raise
        finally:
            self.emit(D.StepDone(run_id=self.run_id, n=n, op=op, section=step.section,
                                 where=f"{step.where.file}:{step.where.line}", t_start=t0,
                                 t_stop=self.now(), wall_start=w0, wall_stop=time.monotonic(),
                                 status=status, error=error,
                                 transactions=self._new_transactions()))

    # ------------------------------------------------------------ resume
    def _replay(self, step: Any) -> None:
        fn = replay_for(type(step))
        if fn is None:
            return
        self.replaying = True
        try:
            fn(self, step)
        finally:
            self.replaying = False

    def _restore(self, next_step: Any) -> None:
        """Re-establish what the finished steps had set up, before the first unfinished one."""
        n = self.resume.done_steps
        for op, step in restore_steps(self.state):
            step = step.model_copy(update={"section": next_step.section})
            if isinstance(step, P.Mount):
                fn = self._remount
            else:
                fn = self._handler(step)
            self._step(n, op, step, fn)

    def _remount(self, s: P.Mount) -> None:
        text = f"Resuming the run: confirm the DUT is mounted as before ({s.text})"
        self.prompted(text, True, self.operator.answer(text, True))
        self.rig.mount(s.fixture, np.array(s.C_b_p, dtype=float).reshape(3, 3))

    # ------------------------------------------------------------ conditions
    def _sample_ambient(self) -> None:
        """CND-30: the actual ambient conditions at every step start, where the rig has them."""
        if not self._ambient:
            return
        acc = self.conditions.setdefault("ambient", {})
        for name, value in self.rig.ambient().items():
            a = acc.setdefault(name, {"min": value, "max": value, "sum": 0.0, "n": 0})
            a["min"], a["max"] = min(a["min"], value), max(a["max"], value)
            a["sum"] += value
            a["n"] += 1

    def _close_ambient(self) -> None:
        """Mean per condition, and the CND-31 'flag' policy against the nominal profile."""
        acc = self.conditions.get("ambient")
        if not acc:
            return
        nominal = {c.name: c for c in self.plan.conditions}
        for name, a in acc.items():
            if "sum" in a:
                a["mean"] = a.pop("sum") / max(a.pop("n"), 1)
            c = nominal.get(name)
            if c is not None:
                a["nominal"], a["tolerance"] = c.nominal, c.tolerance
                a["within"] = bool(c.nominal - c.tolerance <= a["min"]
                                   and a["max"] <= c.nominal + c.tolerance)

    # ------------------------------------------------------------ verdicts
    def _lookup(self, c: P.CriterionSpec):
        e = self.estimates.get(c.target)
        if isinstance(e, dict):
            e = next((v for k, v in e.items()
                      if (isinstance(k, float) and isinstance(c.index, float)
                          and abs(k - c.index) < 1e-9) or k == c.index), None)
        if e is None or c.parameter not in e.parameters:
            return None, None
        p = e.parameters[c.parameter]
        return p.value, p.u

    def _evaluate(self) -> list[Verdict]:
        out = []
        for c in self.plan.criteria:
            v, u = self._lookup(c)
            try:
                verdict = evaluate(c, v, u, self.plan.decision, self.plan.guard_k)
            except Exception as e:  # noqa: BLE001 - a broken validator is that criterion's error
                verdict = Verdict(c.text, c.target, c.index, c.parameter, v, u,
                                  (float("nan"), float("nan")), None, self.plan.decision,
                                  self.plan.guard_k, "ERROR", f"{type(e).__name__}: {e}")
            out.append(verdict)
            self.emit(D.VerdictDone(run_id=self.run_id, criterion=_criterion_doc(c, verdict)))
        return out


def _fin(x: float | None) -> float | None:
    return None if x is None or not np.isfinite(x) else float(x)


def _criterion_doc(c: P.CriterionSpec, v: Verdict) -> D.CriterionDoc:
    return D.CriterionDoc(text=v.text, target=v.target, index=v.index, parameter=v.parameter,
                          value=_fin(v.value), u=_fin(v.u),
                          limits=[_fin(v.limits[0]), _fin(v.limits[1])],
                          pass_band=[_fin(v.pass_band[0]), _fin(v.pass_band[1])]
                          if v.pass_band else None, decision=v.rule, k=v.k, outcome=v.outcome,
                          reason=v.reason, unit=c.unit)


def _takes_since(rig: Any) -> bool:
    """Whether ``rig.transactions`` accepts the ``since`` cursor of ``RunRecordSource``."""
    try:
        params = inspect.signature(rig.transactions).parameters
    except (TypeError, ValueError):
        return False
    return "since" in params or any(p.kind is p.VAR_KEYWORD for p in params.values())
