"""Typed run documents: what the executor emits while a run happens (the bluesky/openhtf pattern).

A run is a stream ``RunStart, (StepDone | Reading | PromptAnswered | EstimateDone)*, Verdict*,
RunStop``. Subscribers are plain callables ``(doc) -> None``; the record writer, the journal and
the console summary are subscribers, so a new output format is one module. Every document is a
JSON-serialisable pydantic model (SI floats) except the in-memory payloads marked ``exclude``
(raw sample blocks, the live :class:`~inertest_dsl.estimates.Estimate`), which a subscriber in the
same process may use and a journal may store elsewhere (raw samples go to HDF5).
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Callable, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from .estimates import Estimate, ParameterEstimate


class _Doc(BaseModel):
    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)
    run_id: str


class RunStart(_Doc):
    """The run begins: the plan's identity and what it runs on."""

    kind: Literal["run_start"] = "run_start"
    title: str
    version: str
    method_file: str
    method_sha256: str
    rig_file: str
    rig_sha256: str
    simulated: bool
    dut: dict[str, str] = Field(default_factory=dict)
    seed: int | None = None
    start_utc: float
    n_steps: int
    operator: str | None = None
    equipment: list[dict[str, Any]] = Field(default_factory=list)  # rig.equipment() (REC-15/16)
    truth: dict[str, Any] = Field(default_factory=dict)  # injected truth (simulated rigs only)
    resumed_from_step: int | None = None  # set by ``inertest resume``: steps before it were done


class StepDone(_Doc):
    """One plan step finished (``status`` done) or failed (``error`` says why)."""

    kind: Literal["step_done"] = "step_done"
    n: int  # 1-based position in the command stream (setup, sequence, teardown)
    op: str
    section: str
    where: str  # file:line of the statement
    t_start: float  # s on the rig clock
    t_stop: float
    wall_start: float  # time.monotonic(), the driver traces' clock
    wall_stop: float
    status: Literal["done", "failed"]
    error: str | None = None
    transactions: list[dict[str, Any]] = Field(default_factory=list)  # commands+replies of the step


class Reading(_Doc):
    """One averaged record step: the estimator row (SI) and, in memory, its raw samples."""

    kind: Literal["reading"] = "reading"
    n: int  # step number
    call: int | None = None  # procedure call id the row belongs to
    row: dict[str, float | int | str | list[float]]  # lists: crossing times and angles
    block: Any = Field(default=None, exclude=True)  # rig.SampleBlock, not serialised


class PromptAnswered(_Doc):
    """An operator prompt, a mount confirmation or a pause, with the answer given."""

    kind: Literal["prompt"] = "prompt"
    t: float
    text: str
    confirm: bool
    answer: str


class ParameterDoc(BaseModel):
    name: str
    value: float | None  # None when not finite (then 'non_finite' is in flags)
    unit: str
    u: float | None
    U: float | None
    k: float = 2.0
    dof: float | None = None
    flags: list[str] = Field(default_factory=list)


class EstimateDoc(BaseModel):
    target: str
    index: float | str | None = None
    index_unit: str | None = None  # SI unit of a quantity index (K for cal[25 degC])
    index_in_method_unit: str | None = None  # the same index as the method writes it: "25 degC"
    procedure: str
    parameters: list[ParameterDoc]
    covariance: list[list[float]] | None = None
    cov_names: list[str] = Field(default_factory=list)
    residuals: list[float] = Field(default_factory=list)
    residual_rms: float = 0.0
    flags: list[str] = Field(default_factory=list)
    warnings: list[str] = Field(default_factory=list)
    extra: dict[str, float | str] = Field(default_factory=dict)


class EstimateDone(_Doc):
    """An estimator finished (or failed: ``error`` set, ``estimate`` None, data kept)."""

    kind: Literal["estimate"] = "estimate"
    target: str | None
    index: float | str | None = None
    procedure: str
    estimate: EstimateDoc | None = None
    error: str | None = None
    live: Any = Field(default=None, exclude=True)  # the Estimate object, not serialised
    # the call whose body bound it (None: the method's own); not serialised, so a journal
    # is unchanged: a reader keys results by (target, index)
    scope: int | None = Field(default=None, exclude=True)


class CriterionDoc(BaseModel):
    text: str
    target: str
    index: float | str | None = None
    parameter: str
    value: float | None
    u: float | None
    limits: list[float | None]
    pass_band: list[float | None] | None = None
    decision: str
    k: float
    outcome: str
    reason: str = ""
    unit: str = ""  # the criterion's display unit as written in the method


class VerdictDone(_Doc):
    """One criterion evaluated on the finished results."""

    kind: Literal["verdict"] = "verdict"
    criterion: CriterionDoc


class RunStop(_Doc):
    """The run ended; ``fault`` lists every failure (run, teardown, safe state) in order."""

    kind: Literal["run_stop"] = "run_stop"
    status: Literal["completed", "aborted", "failed"]
    outcome: str
    fault: str | None = None
    t_virtual: float
    wall: float
    stop_utc: float
    conditions: dict[str, Any] = Field(default_factory=dict)
    transactions: list[dict[str, Any]] = Field(default_factory=list)  # after the last step (safe state)


class ResumeLog(BaseModel):
    """What an interrupted run had done, read back from its journal by ``inertest resume``.

    The executor replays steps ``1..done_steps`` without touching the rig (record steps take
    their rows from ``readings``, estimators are recomputed from those rows, prompts are not asked
    again), then re-establishes the state physics demands (setpoints, soaks, axis positions and
    rates, the mount) before it continues with step ``done_steps + 1``. ``done_steps`` is at
    most the setup and sequence steps: a run stopped in its teardown had completed its sequence,
    so its resume restores nothing and runs the whole teardown again (which puts the rig into
    a known state whichever teardown step was cut), then the safe state, estimates and verdicts.
    """

    model_config = ConfigDict(frozen=True)
    run_id: str
    method_sha256: str
    rig_sha256: str
    done_steps: int
    readings: dict[int, dict[str, float | int | str | list[float]]] = Field(default_factory=dict)  # step n -> row
    t_virtual: float = 0.0  # rig clock when the run was interrupted


Document = Annotated[Union[RunStart, StepDone, Reading, PromptAnswered, EstimateDone, VerdictDone,
                           RunStop], Field(discriminator="kind")]
Subscriber = Callable[[Any], None]  # called with each Document in order


def _finite(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(float(x)) else float(x)


def estimate_doc(target: str, index: Any, est: Estimate) -> EstimateDoc:
    """Serialise an :class:`Estimate` (non-finite numbers become None plus a flag)."""
    params = []
    for p in est.parameters.values():
        v, u = _finite(p.value), _finite(p.u)
        flags = list(p.flags) + (["non_finite"] if (v is None or u is None)
                                 and "non_finite" not in p.flags else [])
        params.append(ParameterDoc(name=p.name, value=v, unit=p.unit, u=u,
                                   U=None if u is None else 2.0 * u, dof=_finite(p.dof),
                                   flags=flags))
    cov = None
    if est.covariance is not None:
        c = np.asarray(est.covariance, dtype=float)
        cov = [[float(v) for v in r] for r in np.nan_to_num(c)]
    extra = {k: (float(v) if isinstance(v, (int, float, np.floating)) else str(v))
             for k, v in dict(est.extra).items()}
    return EstimateDoc(target=target, index=index, procedure=est.procedure, parameters=params,
                       covariance=cov, cov_names=list(est.cov_names),
                       residuals=[float(r) for r in np.asarray(est.residuals, float).ravel()],
                       residual_rms=est.residual_rms, flags=list(est.flags),
                       warnings=list(est.warnings), extra=extra)


def estimate_from_doc(doc: EstimateDoc) -> Estimate:
    """Rebuild an :class:`Estimate` from its document (a resumed run's earlier results)."""
    nan = float("nan")
    params = {p.name: ParameterEstimate(name=p.name, value=nan if p.value is None else p.value,
                                        u=nan if p.u is None else p.u, unit=p.unit, dof=p.dof,
                                        flags=tuple(f for f in p.flags if f != "non_finite"))
              for p in doc.parameters}
    cov = np.asarray(doc.covariance, dtype=float) if doc.covariance is not None else None
    return Estimate(procedure=doc.procedure, parameters=params, covariance=cov,
                    cov_names=tuple(doc.cov_names), residuals=np.asarray(doc.residuals, float),
                    flags=tuple(doc.flags), warnings=tuple(doc.warnings), extra=dict(doc.extra))
