"""Procedure calls: rows collected per call, estimators run when the call ends, derivations.

An estimator that raises after the data are taken does not end the run: the error goes into an
``EstimateDone`` document (``error`` set), the readings and raw data stay, and the run goes on;
a criterion on the missing result is then ``ERROR``, so the run cannot pass.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import plan as P
from .dispatch import register_handler
from .errors import ProcedureError
from .estimates import Estimate, estimator


@dataclass
class Frame:
    """One open procedure call: its rows, its inner results, the DUT temperatures."""

    step: P.BeginCall
    rows: list[dict] = field(default_factory=list)
    inner: list[tuple[Any, Estimate]] = field(default_factory=list)
    t_dut: list[float] = field(default_factory=list)
    series: list[Any] = field(default_factory=list)  # Series of the call's series records


def _inputs(ex: Any, inputs: dict[str, dict[str, Any]]) -> dict[str, Estimate]:
    """The :class:`Estimate` of each estimate input: an earlier result of this run, or the
    previous run's estimate the check embedded in the plan."""
    from .documents import EstimateDoc, estimate_from_doc

    out: dict[str, Estimate] = {}
    for name, ref in inputs.items():
        if "result" in ref:
            est = ex.scoped.lookup(ref["result"], ex.scope_chain())
            if est is None:
                est = ex.estimates.get(ref["result"])
            if not isinstance(est, Estimate):
                raise ProcedureError(f"input '{name}': result '{ref['result']}' is missing (its "
                                     "estimator failed or did not run)")
            out[name] = est
        else:
            out[name] = estimate_from_doc(EstimateDoc.model_validate(ref["estimate"]))
    return out


def _kwargs(plan: P.Plan, spec: Any, params: dict) -> dict:
    site = plan.site
    pool = {**params, "gravity": site.get("gravity"), "gravity_u": site.get("gravity_u"),
            "latitude": site.get("latitude")}
    return {k: v for k, v in pool.items() if k in spec.params and v is not None}


#: step ops a stopped call skips (what excites or measures); stop, mount, prompt and inner calls
#: still run, so the call ends with the rig at rest and its closing steps done
STOPPED_SKIPS = frozenset({"spin", "rate", "move", "record", "wait", "wait_until", "excite",
                           "temperature", "soak"})


def watch_reading(ex: Any) -> None:
    """After a reading: ask the innermost call's estimator watch; a reason stops the call."""
    if not ex.frames:
        return
    frame = ex.frames[-1]
    b = frame.step
    if not b.estimator or b.id in ex.stopped_calls:
        return
    try:
        spec = estimator(b.estimator)
    except Exception:  # noqa: BLE001 - end_call reports a missing estimator
        return
    if spec.watch is None:
        return
    reason = spec.watch(frame.rows, **_kwargs(ex.plan, spec, b.params))
    if reason:
        ex.stop_call(b, reason)


@register_handler(P.BeginCall, replay=lambda ex, s: begin_call(ex, s))
def begin_call(ex: Any, s: P.BeginCall) -> None:
    ex.frames.append(Frame(s))


@register_handler(P.EndCall, replay=lambda ex, s: end_call(ex, s))
def end_call(ex: Any, s: P.EndCall) -> None:
    frame = ex.frames.pop()
    b = frame.step
    if not b.estimator:
        return
    try:
        spec = estimator(b.estimator)
        data = {"derived": frame.inner, "series": frame.series}.get(spec.kind, frame.rows)
        kw = _kwargs(ex.plan, spec, b.params)
        if "inner" in spec.params and spec.kind == "readings":
            kw["inner"] = list(frame.inner)  # the results of its inner calls, in order
        if "stopped" in spec.params:
            kw["stopped"] = ex.stopped_calls.get(b.id, "")
        kw.update(_inputs(ex, b.inputs))
        est = spec.func(data, **kw)
        if frame.t_dut:
            est = dataclasses.replace(est, extra={**dict(est.extra),
                                                  "T_dut": float(np.mean(frame.t_dut))})
    except Exception as e:  # noqa: BLE001 - any estimator failure is recorded, data kept
        ex.estimate_failed(b.target, b.index, b.estimator, e)
        return
    ex.bind(b.target, b.index, est, scope=b.call)
    if ex.frames:
        ex.frames[-1].inner.append((b.index, est))
        ex.frames[-1].t_dut.extend(frame.t_dut)


@register_handler(P.Derive, replay=lambda ex, s: derive(ex, s))
def derive(ex: Any, s: P.Derive) -> None:
    try:
        spec = estimator(s.estimator)
        # the source as seen where the derivation is written: its own scope, then outwards
        src = next((found for found in (ex.scoped.of(sc, s.source) for sc in ex.scope_chain())
                    if found), [])
        if not src:
            raise ProcedureError(f"{s.estimator}: no results in '{s.source}' to work on")
        est = spec.func(src, **_kwargs(ex.plan, spec, s.params))
    except Exception as e:  # noqa: BLE001
        ex.estimate_failed(s.target, s.index, s.estimator, e)
        return
    ex.bind(s.target, s.index, est, scope=s.call)
