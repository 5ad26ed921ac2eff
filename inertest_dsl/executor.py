"""The executor: walks the plan's command stream over a Rig through a dispatch table.

Teardown always runs once setup has started (also after a fault or an abort); then the rig is
driven to its safe state. Estimators run when their procedure call ends; criteria are evaluated
on the finished results. Documents go to callbacks as they happen.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from . import kinematics as K
from . import plan as P
from .errors import InertestError, ProcedureError, RigError, RunAborted
from .estimates import Estimate, estimator
from .rig import Rig, SampleBlock
from .verdicts import Verdict, evaluate, overall

Callback = Callable[[str, dict], None]
BATCHES = 50  # batch-means rule (conventions §10: m >= 10); 50 keeps u itself precise


class Operator:
    """Prompts and confirmations: answered automatically in dry runs, logged either way."""

    def __init__(self, interactive: bool = False, assume_yes: bool = True,
                 ask: Callable[[str], str] | None = None) -> None:
        self.interactive, self.assume_yes = interactive, assume_yes
        self._ask = ask or input

    def pause(self, where: str) -> str:
        """Ctrl-C at a safe point: ``resume`` or ``abort`` (always abort when unattended)."""
        if not self.interactive:
            return "abort"
        try:
            reply = self._ask(f"paused before {where}: [r]esume or [a]bort? ").strip().lower()
        except EOFError:
            return "abort"
        return "resume" if reply.startswith("r") else "abort"

    def answer(self, text: str, confirm: bool) -> str:
        if not self.interactive or self.assume_yes:
            return "yes (automatic)" if confirm else "ok (automatic)"
        try:
            reply = self._ask(f"{text} [{'y/n' if confirm else 'Enter'}] ").strip()
        except EOFError:
            raise RunAborted(f"no operator to answer '{text}' (the console has no input; "
                             "use --yes for methods that allow unattended runs)") from None
        if confirm and reply.lower() not in ("y", "yes"):
            raise RunAborted(f"operator declined: {text}")
        return reply or "ok"


@dataclass
class Reading:
    """One averaged record step: the estimator row plus its raw samples."""

    step: int
    call: int | None
    row: dict[str, Any]
    block: SampleBlock | None


@dataclass
class RunResult:
    plan: P.Plan
    status: str = "running"  # completed | aborted | failed
    fault: str | None = None
    steps: list[dict] = field(default_factory=list)
    prompts: list[dict] = field(default_factory=list)
    readings: list[Reading] = field(default_factory=list)
    estimates: dict[str, Any] = field(default_factory=dict)  # target -> Estimate | {index: Estimate}
    estimate_log: list[tuple[str, Any, Estimate]] = field(default_factory=list)
    verdicts: list[Verdict] = field(default_factory=list)
    conditions: dict[str, dict] = field(default_factory=dict)
    t_virtual: float = 0.0
    wall: float = 0.0
    start_utc: float = 0.0
    stop_utc: float = 0.0

    @property
    def outcome(self) -> str:
        return overall(self.verdicts) if self.status == "completed" else "ABORTED"


@dataclass
class _Frame:
    step: P.BeginCall
    rows: list[dict] = field(default_factory=list)
    inner: list[tuple[Any, Estimate]] = field(default_factory=list)
    t_dut: list[float] = field(default_factory=list)


class Executor:
    """Runs one plan on one rig."""

    def __init__(self, plan: P.Plan, rig: Rig, operator: Operator | None = None,
                 callbacks: tuple[Callback, ...] = (), keep_raw: bool = True,
                 progress: Callable[[int, int, P._Step, "Executor"], None] | None = None) -> None:
        self.plan, self.rig = plan, rig
        self.operator = operator or Operator()
        self.callbacks = callbacks
        self.keep_raw = keep_raw
        self.progress = progress
        self.result = RunResult(plan)
        self.frames: list[_Frame] = []
        self.pause_requested = False
        self.mount: tuple[str, np.ndarray] | None = None
        self.last_setpoint: dict[str, float] = {}
        self.handlers: dict[str, Callable[[Any], None]] = {
            "move": self._move, "rate": self._rate, "stop": self._stop, "spin": self._spin,
            "excite": self._excite, "temperature": self._temperature, "soak": self._soak,
            "wait": self._wait, "wait_until": self._wait_until, "record": self._record,
            "prompt": self._prompt, "mount": self._mount, "begin_call": self._begin_call,
            "end_call": self._end_call, "derive": self._derive,
        }
        ops = {t.model_fields["op"].default for t in P.Step.__args__[0].__args__}  # type: ignore[attr-defined]
        missing = ops - set(self.handlers)
        assert not missing, f"executor has no handler for {missing}"

    # ------------------------------------------------------------ lifecycle
    def emit(self, name: str, doc: dict) -> None:
        for cb in self.callbacks:
            cb(name, doc)

    def run(self) -> RunResult:
        r = self.result
        r.start_utc = time.time()
        wall0 = time.perf_counter()
        self.emit("start", {"title": self.plan.title, "version": self.plan.version})
        total = len(self.plan.setup) + len(self.plan.sequence) + len(self.plan.teardown)
        self._n, self._total = 0, total
        entered = False
        try:
            entered = True
            self._walk(self.plan.setup)
            self._walk(self.plan.sequence)
            r.status = "completed"
        except (InertestError, KeyboardInterrupt) as e:
            r.status = "aborted"
            r.fault = f"{type(e).__name__}: {e}"
            self.emit("fault", {"error": r.fault})
        finally:
            if entered:
                try:
                    self._walk(self.plan.teardown)
                except InertestError as e:
                    r.fault = (r.fault + "; " if r.fault else "") + f"teardown: {e}"
                    if r.status == "completed":
                        r.status = "aborted"
                finally:
                    try:
                        self.rig.safe_state()
                    except InertestError as e:
                        r.fault = (r.fault + "; " if r.fault else "") + f"safe state: {e}"
            self._close_ambient()
            r.t_virtual = self.rig.clock.now()
            r.wall = time.perf_counter() - wall0
            r.stop_utc = time.time()
        if r.status == "completed":
            self._evaluate()
        self.emit("stop", {"status": r.status, "fault": r.fault, "outcome": r.outcome})
        return r

    def request_pause(self) -> None:
        """Ask for a pause at the next safe point (between steps); a second request aborts."""
        if self.pause_requested:
            raise KeyboardInterrupt
        self.pause_requested = True

    def _walk(self, steps: list) -> None:
        for step in steps:
            if self.pause_requested and step.section != "teardown":
                self.pause_requested = False
                where = f"{step.op} at {step.where.file}:{step.where.line}"
                choice = self.operator.pause(where)
                self.result.prompts.append({"t": self.rig.clock.now(), "text": f"pause: {where}",
                                            "confirm": True, "answer": choice})
                if choice != "resume":
                    raise RunAborted(f"operator aborted the run before {where}")
            self._n += 1
            if self.progress:
                self.progress(self._n, self._total, step, self)
            t0, w0 = self.rig.clock.now(), time.monotonic()  # same clock as driver traces
            self._sample_ambient()
            entry = {"n": self._n, "op": step.op, "section": step.section,
                     "where": f"{step.where.file}:{step.where.line}", "t_start": t0,
                     "wall_start": w0}
            try:
                self.handlers[step.op](step)
                entry["status"] = "done"
            except InertestError as e:
                entry["status"] = "failed"
                entry["error"] = str(e)
                raise
            finally:
                entry["t_stop"] = self.rig.clock.now()
                entry["wall_stop"] = time.monotonic()
                self.result.steps.append(entry)
                self.emit("step", entry)

    def _sample_ambient(self) -> None:
        """CND-30: the actual ambient conditions at every step start, where the rig has them."""
        read = getattr(self.rig, "ambient", None)
        if read is None:
            return
        acc = self.result.conditions.setdefault("ambient", {})
        for name, value in read().items():
            a = acc.setdefault(name, {"min": value, "max": value, "sum": 0.0, "n": 0})
            a["min"], a["max"] = min(a["min"], value), max(a["max"], value)
            a["sum"] += value
            a["n"] += 1

    def _close_ambient(self) -> None:
        """Mean per condition, and the CND-31 'flag' policy against the nominal profile."""
        acc = self.result.conditions.get("ambient")
        if not acc:
            return
        nominal = {c.name: c for c in self.plan.conditions}
        for name, a in acc.items():
            a["mean"] = a.pop("sum") / max(a.pop("n"), 1)
            c = nominal.get(name)
            if c is not None:
                a["nominal"], a["tolerance"] = c.nominal, c.tolerance
                a["within"] = bool(c.nominal - c.tolerance <= a["min"]
                                   and a["max"] <= c.nominal + c.tolerance)

    # ------------------------------------------------------------ handlers
    def _dev(self, role: str) -> Any:
        return self.rig.device(role)

    def _need(self, dev: Any, method: str, step: P._Step) -> Callable:
        fn = getattr(dev, method, None)
        if fn is None:
            raise RigError(f"role '{getattr(step, 'role', '?')}' on this rig cannot '{step.op}' "
                           f"(no {method})", command=step.op)
        return fn

    def _move(self, s: P.MoveAxis) -> None:
        self._need(self._dev(s.role), "move_to", s)(s.angle, s.rate, axis=s.axis)

    def _rate(self, s: P.SetRate) -> None:
        self._need(self._dev(s.role), "set_rate", s)(s.rate, axis=s.axis)
        if s.hold:
            self.rig.clock.wait(s.hold)

    def _stop(self, s: P.StopAxis) -> None:
        self._need(self._dev(s.role), "stop", s)(s.axis) if s.axis is not None else \
            self._need(self._dev(s.role), "stop", s)()

    def _spin(self, s: P.Spin) -> None:
        self._need(self._dev(s.role), "set_rate", s)(s.rate)
        if s.hold:
            self.rig.clock.wait(s.hold)

    def _excite(self, s: P.Excite) -> None:
        self._need(self._dev(s.role), "excite", s)(s.kind, dict(s.params))
        if s.hold:
            self.rig.clock.wait(s.hold)

    def _temperature(self, s: P.SetTemperature) -> None:
        self._need(self._dev(s.role), "set_temperature", s)(s.setpoint, s.ramp)
        self.last_setpoint[s.role] = s.setpoint

    def _soak(self, s: P.SoakUntilStable) -> None:
        """Soak predicate of 01-equipment §11.4 on the DUT sensor, over a trailing window."""
        dev = self._dev(s.role)
        target = s.target if s.target is not None else self.last_setpoint.get(s.role)
        clock = self.rig.clock
        t_start = clock.now()
        dt = max(min(s.window / 20.0, 30.0), 1.0)
        hist_t: list[float] = []
        hist_T: list[float] = []
        tol_air = max(s.tolerance, 1.0)
        while True:
            T_out = dev.out_temperature()
            T_air = dev.air_temperature()
            now = clock.now()
            T = T_out if T_out is not None else T_air
            hist_t.append(now)
            hist_T.append(T)
            while hist_t and hist_t[0] < now - s.window:
                hist_t.pop(0)
                hist_T.pop(0)
            if now - t_start >= s.window and target is not None and len(hist_t) >= 3:
                tt, TT = np.array(hist_t), np.array(hist_T)
                slope = np.polyfit(tt - tt[0], TT, 1)[0] if np.ptp(tt) > 0 else 0.0
                if (abs(T_air - target) <= tol_air and np.all(np.abs(TT - target) <= s.tolerance)
                        and abs(slope) <= 0.05 / 60.0):
                    self.result.conditions.setdefault("soaks", {})[f"{s.where.line}@{now:.0f}"] = {
                        "target_K": target, "T_dut_K": T, "T_air_K": T_air,
                        "soak_s": now - t_start}
                    guard = getattr(self.rig, "guard_temperature", None)
                    if guard is not None:  # rig-controlled condition: abort if it drifts (CND-31)
                        guard(s.role, target, max(tol_air, 2 * s.tolerance))
                    return
            if now - t_start > s.timeout:
                raise RunAborted(f"soak timeout: role '{s.role}' not stable within "
                                 f"{s.tolerance:g} K of {target - 273.15 if target else float('nan'):.2f} degC "
                                 f"after {s.timeout / 3600:.2f} h (DUT at {T - 273.15:.2f} degC)")
            clock.wait(dt)

    def _wait(self, s: P.Wait) -> None:
        self.rig.clock.wait(s.seconds)

    def _wait_until(self, s: P.WaitUntil) -> None:
        dev = self._dev(s.role)
        pred = getattr(dev, s.condition, None)
        if pred is None:
            raise RigError(f"role '{s.role}' cannot report '{s.condition}' on this rig",
                           command="wait_until")
        t0 = self.rig.clock.now()
        while not pred():
            if self.rig.clock.now() - t0 > s.timeout:
                raise RunAborted(f"wait until {s.role}.{s.condition}: timeout after "
                                 f"{s.timeout:g} s")
            self.rig.clock.wait(min(0.1, s.timeout))

    def _prompt(self, s: P.Prompt) -> None:
        answer = self.operator.answer(s.text, s.confirm)
        entry = {"t": self.rig.clock.now(), "text": s.text, "confirm": s.confirm,
                 "answer": answer}
        self.result.prompts.append(entry)
        self.emit("prompt", entry)

    def _mount(self, s: P.Mount) -> None:
        answer = self.operator.answer(s.text, True)
        self.result.prompts.append({"t": self.rig.clock.now(), "text": s.text, "confirm": True,
                                    "answer": answer})
        C = np.array(s.C_b_p).reshape(3, 3)
        mount = getattr(self.rig, "mount", None)
        if mount is not None:
            mount(s.fixture, C)
        self.mount = (s.fixture, C)

    def _record(self, s: P.Record) -> None:
        dev = self._dev(s.role)
        chans = list(dev.channels())
        if s.channel:
            chans = [c for c in chans if c == s.channel or c.startswith(s.channel + "_")]
            if not chans:
                raise RigError(f"role '{s.role}' has no channel '{s.channel}'", command="record")
        block = dev.acquire(s.seconds, s.interval, chans)
        row = self._reduce(s, block)
        reading = Reading(self._n, s.call, row, block if self.keep_raw else None)
        self.result.readings.append(reading)
        if self.frames and not s.series:
            self.frames[-1].rows.append(row)
            if "T_dut" in row:
                self.frames[-1].t_dut.append(row["T_dut"])
        self.emit("reading", {"n": self._n, "row": row})

    def _reduce(self, s: P.Record, block: SampleBlock) -> dict[str, Any]:
        row: dict[str, Any] = dict(s.tags)
        row["t"] = float(block.t[0]) if len(block.t) else self.rig.clock.now()
        row["n"] = int(len(block.t))
        for name, x in block.channels.items():
            x = np.asarray(x, dtype=float)
            row[name] = float(x.mean())
            row[f"{name}_u"] = _batch_u(x)
        kin = self._kinematics(block)
        row.update(kin if kin else s.nominal)
        T = block.context.get("T_dut")
        if T is not None and len(T):
            row["T_dut"] = float(np.mean(T))
        return row

    def _kinematics(self, block: SampleBlock) -> dict[str, float]:
        """Mean f^b and ω^b over the window from the *measured* angles (regressor rule §2.3)."""
        if self.mount is None:
            return {}
        role, C_b_p = self.mount
        binding = self.plan.role(role)
        if binding is None or not binding.chain:
            return {}
        axes = [np.array(a) for a in binding.chain]
        angles = [block.context.get(f"angle:{binding.device}:{k}") for k in range(len(axes))]
        rates = [block.context.get(f"rate:{binding.device}:{k}") for k in range(len(axes))]
        if any(a is None for a in angles):
            return {}
        site = self.plan.site
        lat, g = site.get("latitude") or 0.0, site.get("gravity") or 9.80665
        A = np.column_stack(angles)
        Rt = np.column_stack(rates)
        if np.ptp(A, axis=0).max(initial=0.0) < 1e-12 and np.abs(Rt).max(initial=0.0) < 1e-12:
            A, Rt = A[:1], Rt[:1]
        f, w = K.mean_kinematics(axes, A, Rt, C_b_p, g, lat)
        return {"f_x": f[0], "f_y": f[1], "f_z": f[2],
                "omega_x": w[0], "omega_y": w[1], "omega_z": w[2]}

    def _begin_call(self, s: P.BeginCall) -> None:
        self.frames.append(_Frame(s))

    def _kwargs(self, spec, params: dict) -> dict:
        site = self.plan.site
        pool = {**params, "gravity": site.get("gravity"), "gravity_u": site.get("gravity_u"),
                "latitude": site.get("latitude")}
        return {k: v for k, v in pool.items() if k in spec.params and v is not None}

    def _end_call(self, s: P.EndCall) -> None:
        frame = self.frames.pop()
        b = frame.step
        est: Estimate | None = None
        if b.estimator:
            spec = estimator(b.estimator)
            if spec.kind == "derived":
                est = spec.func(frame.inner, **self._kwargs(spec, b.params))
            else:
                est = spec.func(frame.rows, **self._kwargs(spec, b.params))
            if frame.t_dut:
                est = dataclasses.replace(est, extra={**dict(est.extra),
                                                      "T_dut": float(np.mean(frame.t_dut))})
        if est is not None:
            self._bind(b.target, b.index, est)
            if self.frames:
                self.frames[-1].inner.append((b.index, est))
                self.frames[-1].t_dut.extend(frame.t_dut)

    def _derive(self, s: P.Derive) -> None:
        spec = estimator(s.estimator)
        src = [(idx, e) for tgt, idx, e in self.result.estimate_log if tgt == s.source]
        if not src:
            raise ProcedureError(f"{s.estimator}: no results in '{s.source}' to work on")
        est = spec.func(src, **self._kwargs(spec, s.params))
        self._bind(s.target, s.index, est)

    def _bind(self, target: str | None, index: Any, est: Estimate) -> None:
        if target is None:
            return
        self.result.estimate_log.append((target, index, est))
        if index is None:
            self.result.estimates[target] = est
        else:
            self.result.estimates.setdefault(target, {})[index] = est
        self.emit("estimate", {"target": target, "index": index, "procedure": est.procedure})

    # ------------------------------------------------------------ verdicts
    def _lookup(self, c: P.CriterionSpec):
        e = self.result.estimates.get(c.target)
        if isinstance(e, dict):
            e = next((v for k, v in e.items()
                      if (isinstance(k, float) and isinstance(c.index, float)
                          and abs(k - c.index) < 1e-9) or k == c.index), None)
        if e is None or c.parameter not in e.parameters:
            return None, None
        p = e.parameters[c.parameter]
        return p.value, p.u

    def _evaluate(self) -> None:
        for c in self.plan.criteria:
            v, u = self._lookup(c)
            self.result.verdicts.append(evaluate(c, v, u, self.plan.decision, self.plan.guard_k))


def _batch_u(x: np.ndarray) -> float:
    """Standard uncertainty of the mean by batch means (m = 50, or 10 for short records)."""
    n = len(x)
    nb = BATCHES if n >= 10 * BATCHES else 10
    if n >= 2 * nb:
        m = n // nb
        means = x[: m * nb].reshape(nb, m).mean(axis=1)
        u = float(means.std(ddof=1) / math.sqrt(nb))
    else:
        u = float(x.std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0
    if u == 0.0 and n:
        # a constant record (noise-free model, noise below the ADC step): the estimators need
        # u > 0, so floor u at the floating-point resolution of the samples
        u = float(np.finfo(float).eps * max(float(np.abs(x).max()), 1.0))
    return u
