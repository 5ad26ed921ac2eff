"""Predicting a method on a rig: seeded dry runs with truths drawn from the rig file's priors.

Each trial opens the simulated rig with its own noise seed and its own draw of the model
parameters (``[devices.X.priors]``), runs the checked plan, and keeps for every estimated
parameter its value, u, U and the injected value it estimates (where the rig labels its truth),
and for every criterion its outcome and whether the injected value conforms. Summaries give,
per parameter, the predicted u against the empirical spread and the k = 2 coverage, and per
criterion the probability of each outcome with the false-accept and false-reject rates of the
method's decision rule.

Trials run in batches on a ``dask.distributed`` cluster (a ``LocalCluster`` of worker processes
by default, any scheduler by address) or in this process (``scheduler="serial"``). A trial is a
pure function of (plan, rig file, seed, truth): the same seeds give the same figures whatever
the cluster.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from . import plan as P
from .errors import ConfigError
from .rigfile import RigFile
from .truthfile import load_truth

#: trials per worker per task, at most: enough to amortise a task's overhead, small enough to
#: balance the load and show progress
MAX_BATCH = 25
CONNECT_TIMEOUT = "10s"  # reaching a scheduler given by address


@dataclass(frozen=True)
class ParamOutcome:
    label: str  # estimate label: ``cal`` or ``cal[25 degC]``
    name: str
    unit: str  # SI, as the estimator reports it
    value: float | None
    u: float | None
    U: float | None
    expected: float | None  # the injected value it estimates, when the rig labels it


@dataclass(frozen=True)
class CriterionOutcome:
    text: str
    outcome: str  # PASS | MARGINAL | FAIL | ERROR
    conforming: bool | None  # the injected value inside the limits (None: not labelled)


@dataclass(frozen=True)
class Trial:
    seed: int
    status: str
    fault: str | None
    parameters: tuple[ParamOutcome, ...] = ()
    criteria: tuple[CriterionOutcome, ...] = ()


# ------------------------------------------------------------------ truth draws
def _truth_file_values(rf: RigFile, dev_id: str) -> dict[str, float]:
    """The device's truth-file numbers, found as the FMU rig finds them."""
    path = rf.devices[dev_id].truth
    if not path:
        return {}
    base = Path(rf.path).parent if rf.path else None
    return {k: float(v) for k, v in load_truth(path, base).items() if not isinstance(v, bool)}


def draw_truth(rf: RigFile, devices: Iterable[str], rng: np.random.Generator
               ) -> dict[str, dict[str, float]]:
    """One draw of every prior of ``devices``: ``{device: {parameter: value}}``.

    A normal prior without ``mean`` is centred on the device's truth-file value.
    """
    out: dict[str, dict[str, float]] = {}
    for dev_id in sorted(devices):
        dev = rf.devices.get(dev_id)
        if dev is None or not dev.priors:
            continue
        base = _truth_file_values(rf, dev_id)
        draw = {}
        for name, spec in sorted(dev.priors.items()):
            if spec.low is not None:
                draw[name] = float(rng.uniform(spec.low, spec.high))
                continue
            mean = spec.mean if spec.mean is not None else base.get(name)
            if mean is None:
                raise ConfigError(f"{rf.path}: devices.{dev_id}.priors.{name}: no mean and no "
                                  f"truth-file value to centre the draw on")
            draw[name] = float(rng.normal(mean, spec.sd))
        out[dev_id] = draw
    return out


def trial_seeds(seed: int, trials: int) -> list[int]:
    """Independent per-trial seeds (the noise seed of the rig and of the truth draw)."""
    ss = np.random.SeedSequence(seed)
    return [int(s.generate_state(1)[0] & 0x7FFFFFFF) for s in ss.spawn(trials)]


# ------------------------------------------------------------------ one batch (a worker)
def run_trials(plan: P.Plan, rf: RigFile, seeds: Sequence[int], dut: Mapping[str, str],
               path: str = "fmu") -> list[Trial]:
    """Dry-run ``plan`` once per seed (the function a worker runs)."""
    from .api import plan_devices, run_method
    from .rigopen import open_rig

    devices = plan_devices(plan)
    out = []
    for seed in seeds:
        truth = draw_truth(rf, devices, np.random.default_rng(seed))
        rig = open_rig(rf, path, seed=seed, build=False, devices=devices,
                       truth=truth or None)
        try:
            result = run_method(plan, rig, dut=dut, seed=seed, handle_signals=False)
            out.append(_trial(seed, result, rig))
        finally:
            rig.close()
    return out


def _trial(seed: int, result: Any, rig: Any) -> Trial:
    from .rig import TruthLabels

    labels = isinstance(rig, TruthLabels)

    def expected(est: Any, name: str) -> float | None:
        if not labels:
            return None
        v = rig.expected_value(est.procedure, name, est.extra.get("T_dut"))
        return None if v is None else float(v)

    params, by_key = [], {}
    for target, index, est in result.estimate_log:
        label = target if index is None else f"{target}[{index}]"
        by_key[(target, index)] = est
        for name, p in est.parameters.items():
            params.append(ParamOutcome(label, name, p.unit, _f(p.value), _f(p.u), _f(p.U),
                                       expected(est, name)))
    crits = []
    for v in result.verdicts:
        est = by_key.get((v.target, v.index)) or by_key.get((v.target, None))
        e = expected(est, v.parameter) if est is not None else None
        conforming = None if e is None else bool(v.limits[0] <= e <= v.limits[1])
        crits.append(CriterionOutcome(v.text, v.outcome, conforming))
    return Trial(seed, result.status, result.fault, tuple(params), tuple(crits))


def _f(x: Any) -> float | None:
    return None if x is None or not math.isfinite(float(x)) else float(x)


# ------------------------------------------------------------------ summaries
@dataclass
class ParameterSummary:
    label: str
    name: str
    unit: str
    n: int
    u_predicted: float  # median of the reported u
    spread: float  # empirical standard deviation of the error (or of the value, unlabelled)
    bias: float | None  # mean error, when labelled
    coverage_k2: float | None  # fraction of |error| <= U (k = 2), when labelled


@dataclass
class CriterionSummary:
    text: str
    n: int
    outcomes: dict[str, float]  # probability of PASS, MARGINAL, FAIL, ERROR
    false_accept: float | None  # P(PASS and the injected value does not conform)
    false_reject: float | None  # P(FAIL and the injected value conforms)


@dataclass
class Prediction:
    trials: list[Trial]
    wall: float  # s, the trials alone (after the workers are up and warm)
    workers: int
    scheduler: str
    startup: float = 0.0  # s, starting or reaching the cluster and warming its workers
    parameters: list[ParameterSummary] = field(default_factory=list)
    criteria: list[CriterionSummary] = field(default_factory=list)

    @property
    def failed(self) -> list[Trial]:
        return [t for t in self.trials if t.status != "completed"]

    def to_json(self) -> dict[str, Any]:
        return {"trials": len(self.trials), "failed": len(self.failed), "wall_s": self.wall,
                "startup_s": self.startup, "workers": self.workers, "scheduler": self.scheduler,
                "faults": sorted({t.fault or "" for t in self.failed})[:10],
                "parameters": [vars(p) for p in self.parameters],
                "criteria": [vars(c) for c in self.criteria]}


def summarise(trials: list[Trial], wall: float = 0.0, workers: int = 1,
              scheduler: str = "serial") -> Prediction:
    """Per-parameter and per-criterion figures over the completed trials."""
    done = [t for t in trials if t.status == "completed"]
    pred = Prediction(trials, wall, workers, scheduler)
    groups: dict[tuple[str, str], list[ParamOutcome]] = {}
    for t in done:
        for p in t.parameters:
            groups.setdefault((p.label, p.name), []).append(p)
    for (label, name), ps in groups.items():
        ok = [p for p in ps if p.value is not None and p.u is not None]
        if not ok:
            continue
        v = np.array([p.value for p in ok])
        u = np.array([p.u for p in ok])
        lab = [p for p in ok if p.expected is not None]
        if len(lab) == len(ok):
            err = v - np.array([p.expected for p in ok])
            U = np.array([p.U if p.U is not None else 2.0 * p.u for p in ok])
            bias, cov = float(err.mean()), float(np.mean(np.abs(err) <= U))
        else:
            err, bias, cov = v, None, None
        spread = float(err.std(ddof=1)) if len(ok) > 1 else 0.0
        pred.parameters.append(ParameterSummary(label, name, ok[0].unit, len(ok), float(np.median(u)),
                                                spread, bias, cov))
    texts: dict[str, list[CriterionOutcome]] = {}
    for t in done:
        for c in t.criteria:
            texts.setdefault(c.text, []).append(c)
    for text, cs in texts.items():
        n = len(cs)
        outcomes = {o: sum(c.outcome == o for c in cs) / n
                    for o in ("PASS", "MARGINAL", "FAIL", "ERROR")}
        labelled = all(c.conforming is not None for c in cs)
        fa = sum(c.outcome == "PASS" and c.conforming is False for c in cs) / n \
            if labelled else None
        fr = sum(c.outcome == "FAIL" and c.conforming is True for c in cs) / n \
            if labelled else None
        pred.criteria.append(CriterionSummary(text, n, outcomes, fa, fr))
    return pred


# ------------------------------------------------------------------ the driver
def batches(seeds: Sequence[int], workers: int) -> list[list[int]]:
    """Seeds in tasks of at most :data:`MAX_BATCH`, about four per worker or more."""
    n = max(1, min(MAX_BATCH, math.ceil(len(seeds) / max(1, 4 * workers))))
    return [list(seeds[i:i + n]) for i in range(0, len(seeds), n)]


def predict(plan: P.Plan, rf: RigFile, trials: int, *, seed: int = 1,
            dut: Mapping[str, str] | None = None, scheduler: str | None = None,
            workers: int = 2, path: str = "fmu",
            progress: Callable[[int, int], None] | None = None) -> Prediction:
    """Run ``trials`` seeded dry runs of ``plan`` and summarise them.

    Parameters
    ----------
    plan : Plan
        A checked plan (``check_file(method, rig).plan``).
    rf : RigFile
        The rig file the plan was checked against; its ``priors`` give the truth draws.
    trials : int
        Number of dry runs.
    seed : int
        Master seed; trial seeds are spawned from it (:func:`trial_seeds`).
    dut : mapping, optional
        DUT fields (``serial``), default a placeholder serial.
    scheduler : str, optional
        ``None``: a ``LocalCluster`` of ``workers`` processes; ``"serial"``: this process;
        else a dask scheduler address (``tcp://host:8786``).
    workers : int
        Worker processes of the local cluster.
    path : str
        The simulated rig factory (``fmu``).
    progress : callable, optional
        ``progress(done, total)`` after every batch.

    Returns
    -------
    Prediction
    """
    from .api import plan_devices
    from .rigopen import open_rig

    if trials < 1:
        raise ConfigError(f"predict: --trials must be at least 1, got {trials}")
    dut = dict(dut or {"serial": "PREDICT"})
    # models built once, before the workers (the plan's devices only: a lab's rig file lists many)
    open_rig(rf, path, seed=seed, build=True, devices=plan_devices(plan)).close()
    seeds = trial_seeds(seed, trials)
    t0 = time.perf_counter()
    if scheduler == "serial":
        out: list[Trial] = []
        for b in batches(seeds, 1):
            out.extend(run_trials(plan, rf, b, dut, path))
            if progress is not None:
                progress(len(out), trials)
        return _done(out, t0, 1, "serial")
    client, cluster, label = _client(scheduler, workers)
    try:
        from dask.distributed import as_completed

        client.run(warm)  # imports and plugin loading on every worker, outside the timing
        n_workers = max(1, len(client.scheduler_info().get("workers", {})) or workers)
        startup, t0 = time.perf_counter() - t0, time.perf_counter()

        plan_f, rf_f = client.scatter(plan, broadcast=True), client.scatter(rf, broadcast=True)
        futures = [client.submit(run_trials, plan_f, rf_f, b, dut, path, pure=False)
                   for b in batches(seeds, n_workers)]
        out, done = [], 0
        for fut in as_completed(futures):
            got = fut.result()
            out.extend(got)
            done += len(got)
            if progress is not None:
                progress(done, trials)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    order = {s: i for i, s in enumerate(seeds)}
    out.sort(key=lambda t: order[t.seed])
    pred = _done(out, t0, n_workers, label)
    pred.startup = startup
    return pred


def _done(out: list[Trial], t0: float, workers: int, label: str) -> Prediction:
    return summarise(out, time.perf_counter() - t0, workers, label)


def warm() -> None:
    """What a worker loads before its first trial (the modules a dry run uses)."""
    from . import api, executor  # noqa: F401
    from .plugins import procedure_plugins

    procedure_plugins()


def _client(scheduler: str | None, workers: int):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise ConfigError("predict needs dask.distributed (pip install 'inertest[scale]'), "
                          "or --scheduler serial") from None
    import dask

    # the workers' statistical profiler samples every task thread at 10 ms: measured 2x slower
    # dry runs on a loaded 2-core machine, for a dashboard nobody looks at here
    dask.config.set({"distributed.worker.profile.enabled": False})
    if scheduler is None:
        import logging

        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None,
                               silence_logs=logging.ERROR)
        return Client(cluster), cluster, f"local ({workers} processes)"
    try:
        return Client(scheduler, timeout=CONNECT_TIMEOUT), None, scheduler
    except (OSError, TimeoutError, ValueError) as e:
        raise ConfigError(f"predict: cannot reach the dask scheduler at {scheduler}: "
                          f"{type(e).__name__}: {e}") from None
