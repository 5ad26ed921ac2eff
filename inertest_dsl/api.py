"""The public Python API: check a method, open a rig, run a method, estimate, read a run.

This module is the one run path: ``inertest run`` / ``demo``, the benches and the verification
tests all go through :func:`run_method`. It decides the rig (FMU models or drivers), the
operator policy (automatic answers on a dry run, a person on real equipment), checks the output
folder before the first command, wires the subscribers (the in-process :class:`RunResult`, the
record writer, the caller's callbacks), turns SIGTERM and SIGHUP into an abort like Ctrl-C, and
always closes the rig.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Collection, Iterable, Iterator, Mapping

import numpy as np

from . import documents as D
from . import plan as P
from .errors import ConfigError, InertestError, MethodCheckError, RigError, RunAborted
from .rig import RunRecordSource
from .rigfile import RigFile, load_rig

SIGNALS = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n))


class UsageError(InertestError):
    """The run cannot start as asked (a missing DUT field, ``--yes`` on an attended method).

    ``hint`` is the same reason in command-line terms.
    """

    def __init__(self, message: str, hint: str = "") -> None:
        super().__init__(message)
        self.hint = hint or message


# ------------------------------------------------------------------ check
def check_file(path: str | Path, rig: str | Path | RigFile | None = None):
    """Parse and check a method, optionally against a rig file.

    Parameters
    ----------
    path : str or Path
        The ``.itm`` method.
    rig : str, Path or RigFile, optional
        The rig file; without it, binding and envelope checks are skipped and there is no plan.

    Returns
    -------
    CheckResult
        ``.ok``, ``.sink`` (located diagnostics, ``.render()``), ``.plan`` (when bound).
    """
    from .check import check_file as _check

    if isinstance(rig, RigFile):
        return _check(path, rig=rig)
    return _check(path, rig)


# ------------------------------------------------------------------ rigs
def _rigfile(rig: str | Path | RigFile) -> RigFile:
    return rig if isinstance(rig, RigFile) else load_rig(rig)


def uses_drivers(rigfile: RigFile, path: str = "auto") -> bool:
    """Whether ``path`` opens real drivers (a person answers the prompts) for this rig file."""
    from .rigopen import resolve_path

    return resolve_path(rigfile, path) == "drivers"


def open_rig(rig_file: str | Path | RigFile, path: str = "auto", *, seed: int | None = None,
             truth_file: str | None = None, time_scale: float = 1.0, build: bool = True,
             on_mount: Callable[[str, np.ndarray], None] | None = None,
             devices: Collection[str] | None = None):
    """Open the rig a rig file describes, through the ``inertest.rigs`` entry points.

    Parameters
    ----------
    rig_file : str, Path or RigFile
        The rig file.
    path : str
        ``auto`` (drivers when every device has a driver binding, else the FMU models),
        ``fmu``, ``drivers``, ``fake`` or any installed ``inertest.rigs`` name.
    seed : int, optional
        Noise seed of a simulated rig.
    truth_file : str, optional
        Truth TOML overriding the rig file's (simulated rigs).
    time_scale : float
        Driver-rig clock scale against an accelerated virtual lab.
    build : bool
        Build the FMUs first (FMU rig).
    on_mount : callable, optional
        ``on_mount(fixture_role, C_b_p)`` on every remount (a virtual operator).
    devices : collection of str, optional
        Only these devices are needed (:func:`plan_devices`); a rig may leave others closed.

    Returns
    -------
    Rig
        The bound rig; close it with ``rig.close()``.
    """
    from .rigopen import open_rig as _open

    return _open(_rigfile(rig_file), path, seed=seed, truth_file=truth_file,
                 time_scale=time_scale, build=build, on_mount=on_mount, devices=devices)


def plan_devices(plan: P.Plan) -> frozenset[str]:
    """The rig-file devices a plan's roles bind (what :func:`run_method` opens)."""
    return frozenset(r.device for r in plan.roles)


# ------------------------------------------------------------------ signals
@contextmanager
def _signals_abort(get_executor: Callable[[], Any], interactive: bool) -> Iterator[None]:
    """SIGTERM, SIGHUP and SIGINT abort the run (teardown, safe state, record); on an
    interactive run the first Ctrl-C pauses at the next safe point instead. Once teardown has
    begun, signals are noted in the fault and do not interrupt it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    from .executor import RunInterrupted

    def on_signal(signum, _frame):
        name = signal.Signals(signum).name
        ex = get_executor()
        if ex is None:  # opening the rig: nothing has run yet
            raise RunInterrupted(f"{name} received")
        if signum == signal.SIGINT and interactive and not ex.stopping:
            if not ex.pause_requested:
                ex.request_pause()
                return
            ex.interrupt("SIGINT received twice")
            return
        ex.interrupt(f"{name} received")

    old = {s: signal.signal(s, on_signal) for s in (*SIGNALS, signal.SIGINT)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


# ------------------------------------------------------------------ run
def _check_plan(method: str | Path | P.Plan, rf: RigFile | None) -> P.Plan:
    if isinstance(method, P.Plan):
        return method
    res = check_file(method, rf)
    if not res.ok or res.plan is None:
        raise MethodCheckError(f"{method}: not run: the method has errors (nothing was sent to "
                               "the rig)", diagnostics=res.sink)
    return res.plan


def run_method(method: str | Path | P.Plan, rig: Any, *, dut: Mapping[str, str],
               out: str | Path | None = None, seed: int | None = None,
               truth: str | None = None, callbacks: Iterable[D.Subscriber] = (),
               path: str = "auto", operator: Any = None, operator_name: str | None = None,
               yes: bool = False, time_scale: float = 1.0, build: bool = True,
               keep_raw: bool = True, progress: Callable | None = None,
               ask: Callable[[str], str] | None = None, run_id: str | None = None,
               resume: D.ResumeLog | None = None, handle_signals: bool = True,
               on_open: Callable[[Any], None] | None = None):
    """Run a method on a rig and return what happened.

    Parameters
    ----------
    method : str, Path or Plan
        The ``.itm`` file (checked first: nothing is sent to the rig when it has errors) or a
        checked :class:`~inertest_dsl.plan.Plan`.
    rig : str, Path, RigFile or Rig
        A rig file (opened here, closed at the end) or an open rig (the caller closes it; then
        ``method`` must be a checked Plan).
    dut : mapping
        DUT identity (``serial`` ...); every field the method declares ``required`` must be there.
    out : str or Path, optional
        Folder for the run record; checked (writable, enough disk) before the first command.
    seed : int, optional
        Noise seed of a simulated rig (recorded).
    truth : str, optional
        Truth file overriding the rig file's (simulated rigs).
    callbacks : iterable of callable
        Subscribers: ``callback(doc)`` for every run document (:mod:`inertest_dsl.documents`).
    path : str
        Which rig a rig file opens as (see :func:`open_rig`).
    operator : Operator, optional
        Who answers prompts; default: automatic on a simulated rig, a person on drivers.
    operator_name : str, optional
        The person running the test (recorded).
    yes : bool
        Answer every prompt yes on drivers (only for methods that allow unattended runs).
    time_scale, build :
        Passed to :func:`open_rig`.
    keep_raw : bool
        Keep raw samples: in the run folder's ``raw.h5`` when ``out`` is given (not then in
        the returned readings, so that memory does not grow with a run's samples), else in
        memory (``RunResult.readings[i].block``).
    progress : callable, optional
        ``progress(n, total, step, executor)`` before each step.
    ask : callable, optional
        ``ask(question) -> reply`` for the default interactive operator.
    run_id : str, optional
        Default: a new one (``YYYYmmddTHHMMSSZ-xxxxxxxx``).
    resume : ResumeLog, optional
        Continue an interrupted run (see :class:`~inertest_dsl.executor.Executor`).
    handle_signals : bool
        Turn SIGTERM/SIGHUP into an abort (main thread only).
    on_open : callable, optional
        ``on_open(rig)`` once the rig is open, before the run starts.

    Returns
    -------
    RunResult
        Status, fault, steps, readings, estimates, verdicts; ``folder`` is the run record.

    Raises
    ------
    MethodCheckError, UsageError, ConfigError
        Before anything is sent to the rig. A run that has started never raises: its fault
        says why it stopped.
    """
    from .executor import Executor, RunInterrupted, new_run_id
    from .operator import Operator
    from .preflight import check_out_dir

    given_rig = None if isinstance(rig, (str, Path, RigFile)) else rig
    if given_rig is not None and not isinstance(method, P.Plan):
        raise UsageError("with an open rig, pass a checked Plan (check_file(method, rig_file)"
                         ".plan) or pass the rig file instead")
    rf = _rigfile(rig) if given_rig is None else None
    plan = _check_plan(method, rf)
    dut = {str(k): str(v) for k, v in dict(dut).items()}
    missing = [f for f in plan.dut_required if f not in dut]
    if missing:
        raise UsageError(f"the method requires DUT field(s) {', '.join(missing)}",
                         hint=f"the method requires DUT field(s) {', '.join(missing)}: pass "
                              + " ".join(f"--dut {m}=..." for m in missing))
    # drivers: a person answers the prompts and no noise seed applies; an open rig given by
    # the caller is automatic unless it brings an operator
    real = uses_drivers(rf, path) if given_rig is None else False
    if real and yes and not plan.unattended_allowed:
        raise UsageError("yes=True needs 'unattended allowed' in the method header",
                         hint="--yes needs 'unattended allowed' in the method header; this "
                              "method wants an operator at the rig")
    if operator is None:
        operator = Operator(interactive=True, assume_yes=yes, ask=ask) if real else Operator()
    if out is not None:
        check_out_dir(out, plan, rf, keep_raw=keep_raw)
    subs: list[D.Subscriber] = []
    writer = None
    if out is not None:  # the run folder: journal as the run goes, record at its end
        from .records import RunFolderWriter

        writer = RunFolderWriter(plan, out, keep_raw=keep_raw, operator=operator_name)
        subs.append(writer)
    subs.extend(callbacks)
    holder: dict[str, Any] = {}
    with _signals_abort(lambda: holder.get("ex"), operator.interactive) if handle_signals \
            else _nullcontext():
        try:
            opened = given_rig or open_rig(rf, path, seed=seed, truth_file=truth,
                                           time_scale=time_scale, build=build,
                                           devices=plan_devices(plan))
        except RunInterrupted as e:
            raise RunAborted(f"{e} (while opening the rig)") from None
        except InertestError:
            raise
        except Exception as e:  # noqa: BLE001 - a VISA backend's bare Exception: one line
            raise RigError(f"the rig could not be opened: {type(e).__name__}: {e}") from None
        try:
            if on_open is not None:
                on_open(opened)
            ex = Executor(plan, opened, operator, subs, run_id=run_id or None, dut=dut,
                          seed=None if real else seed, operator_name=operator_name,
                          keep_raw=keep_raw, progress=progress, resume=resume,
                          raw_in_memory=writer is None,
                          simulated=opened.simulated if isinstance(opened, RunRecordSource)
                          else not real)
            holder["ex"] = ex
            result = ex.run()
        finally:
            holder.pop("ex", None)
            if given_rig is None:
                try:
                    opened.close()
                except Exception:  # noqa: BLE001 - closing never hides the run's outcome
                    pass
    result.folder = writer.folder if writer is not None else None
    return result


@contextmanager
def _nullcontext() -> Iterator[None]:
    yield


# ------------------------------------------------------------------ estimate
def _rows(rows: Any) -> list[dict[str, Any]]:
    if isinstance(rows, Mapping):  # dict of columns
        cols = {k: np.asarray(v) for k, v in rows.items()}
        lengths = {len(v) for v in cols.values()}
        if len(lengths) > 1:
            raise ConfigError(f"estimate: columns of unequal length ({sorted(lengths)})")
        n = lengths.pop() if lengths else 0
        return [{k: (v[i].item() if hasattr(v[i], "item") else v[i]) for k, v in cols.items()}
                for i in range(n)]
    return [dict(r) for r in rows]


def estimate(procedure_id: str, rows: Any, **settings: Any):
    """Run a registered estimator on readings.

    Parameters
    ----------
    procedure_id : str
        e.g. ``"imu.accel_triad_8pos"``.
    rows : list of mappings or mapping of str to array
        One row per reading, or a dict of equal-length numpy columns; SI values. For a series
        estimator (``stats.allan_variance`` ...): an array of samples (with
        ``sample_rate=`` Hz), a dict of channel arrays (``t`` optional), or Series.
    **settings
        The estimator's parameters (SI), e.g. ``gravity=9.81``.

    Returns
    -------
    Estimate

    Raises
    ------
    ConfigError
        Unknown estimator or setting (one line).
    """
    from .estimates import estimator, estimator_ids

    try:
        spec = estimator(procedure_id)
    except KeyError:
        raise ConfigError(f"unknown estimator '{procedure_id}' (known: "
                          f"{', '.join(estimator_ids())})") from None
    unknown = [k for k in settings if k not in spec.params]
    if unknown:
        raise ConfigError(f"{procedure_id}: no parameter {', '.join(map(repr, unknown))} "
                          f"(has: {', '.join(spec.params)})")
    if spec.kind == "series":
        data = _series(rows, procedure_id, settings.get("sample_rate"))
    else:
        data = rows if spec.kind == "derived" else _rows(rows)
    return spec.func(data, **settings)


def _series(data: Any, procedure_id: str, sample_rate: Any) -> list:
    """A series estimator's input: Series, a list of them, an array or a dict of arrays."""
    from .estimates import Series

    if isinstance(data, Series):
        return [data]
    if isinstance(data, (list, tuple)) and data and all(isinstance(s, Series) for s in data):
        return list(data)
    chans = ({k: np.asarray(v, dtype=float).ravel() for k, v in data.items()}
             if isinstance(data, Mapping) else {"y": np.asarray(data, dtype=float).ravel()})
    t = chans.pop("t", None)
    if t is None:
        if not sample_rate:
            raise ConfigError(f"{procedure_id}: samples without a 't' column need "
                              "sample_rate=... (Hz)")
        n = max((v.size for v in chans.values()), default=0)
        t = np.arange(n) / float(sample_rate)
    return [Series(t=np.asarray(t, dtype=float), channels=chans, source="array")]


# ------------------------------------------------------------------ read a run
def read_run(run_dir: str | Path):
    """Read a run folder: finished, aborted, or killed (then rebuilt from its journal).

    Returns
    -------
    RunRecord
        ``.record`` (record.json), ``.results`` (results.json), ``.status``, ``.final``,
        ``.done_steps``, ``.n_steps``.

    Raises
    ------
    ConfigError
        Not a run folder, or damaged files (one line).
    """
    from .records import read_run as _read

    return _read(run_dir)
