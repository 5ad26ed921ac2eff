"""From run documents to the contents of ``record.json`` and ``results.json``.

:class:`RunState` folds a document stream (one run, or an interrupted run and its resumes) into
what the record says; the labelling helpers make every number say its unit: SI values stay SI and
carry their SI unit, and conditions and result indices are also given in the method's own unit.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from . import plan as P
from .documents import (EstimateDone, PromptAnswered, Reading, RunStart, RunStop, StepDone,
                        VerdictDone)
from .units import DISPLAY_UNIT, UnitError, from_si, si_unit_of_dimension, unit_info

REPO = Path(__file__).resolve().parent.parent


@dataclass
class Segment:
    """One uninterrupted stretch of a run: from a RunStart to its RunStop or to the crash."""

    start: RunStart
    last_utc: float  # wall-clock time of the last document journaled in the segment
    last_step: int = 0  # highest step number completed in the segment
    stop: RunStop | None = None


@dataclass
class RunState:
    """Everything the documents of a run folder say, latest document winning per key."""

    segments: list[Segment] = field(default_factory=list)
    steps: dict[int, StepDone] = field(default_factory=dict)
    restores: list[StepDone] = field(default_factory=list)  # steps a resume re-established
    readings: dict[int, Reading] = field(default_factory=dict)
    prompts: list[PromptAnswered] = field(default_factory=list)
    estimates: dict[tuple, EstimateDone] = field(default_factory=dict)  # (target, index) -> doc
    verdicts: list[VerdictDone] = field(default_factory=list)

    def add(self, doc: Any, utc: float = 0.0) -> None:
        if isinstance(doc, RunStart):
            self.segments.append(Segment(doc, utc or doc.start_utc))
            self.verdicts = []  # verdicts belong to the run that finishes
            return
        if not self.segments:
            return
        seg = self.segments[-1]
        seg.last_utc = max(seg.last_utc, utc)
        if isinstance(doc, StepDone) and doc.op.startswith("restore:"):
            self.restores.append(doc)  # numbered like the last step they follow
        elif isinstance(doc, StepDone):
            self.steps[doc.n] = doc
            if doc.status == "done":
                seg.last_step = max(seg.last_step, doc.n)
        elif isinstance(doc, Reading):
            # the record needs the row only: holding the raw block here kept every record's
            # samples of a run in memory (10 x 10 h at 100 Hz: gigabytes) until it ended
            self.readings[doc.n] = doc if doc.block is None else \
                doc.model_copy(update={"block": None})
        elif isinstance(doc, PromptAnswered):
            if not any(p.t == doc.t and p.text == doc.text for p in self.prompts):
                self.prompts.append(doc)
        elif isinstance(doc, EstimateDone):
            key = (doc.target, _key(doc.index))
            self.estimates.pop(key, None)  # re-insert: order of the last computation
            self.estimates[key] = doc
        elif isinstance(doc, VerdictDone):
            self.verdicts.append(doc)
        elif isinstance(doc, RunStop):
            seg.stop = doc
            seg.last_utc = max(seg.last_utc, doc.stop_utc)

    @property
    def start(self) -> RunStart:
        return self.segments[0].start

    @property
    def stop(self) -> RunStop | None:
        return self.segments[-1].stop if self.segments else None

    @property
    def status(self) -> str:
        return self.stop.status if self.stop is not None else "interrupted"

    def done_steps(self, limit: int | None = None) -> int:
        """Steps 1..k all done, k <= ``limit`` (the point a resume continues from)."""
        k = 0
        while (limit is None or k < limit) and k + 1 in self.steps \
                and self.steps[k + 1].status == "done":
            k += 1
        return k

    def interruptions(self, plan: P.Plan | None = None) -> list[dict[str, Any]]:
        """Each stretch that ended before the run did (killed, aborted), and its resume.

        With ``plan``, each also says ``during`` which section the run was stopped in: a run
        stopped in ``teardown`` had completed its sequence, and its resume runs the teardown
        again from its start (the steps after ``after_step`` are then not the next ones).
        """
        out = []
        for k, seg in enumerate(self.segments):
            nxt = self.segments[k + 1] if k + 1 < len(self.segments) else None
            if nxt is None and seg.stop is not None:
                break  # the run's own end, not an interruption
            if seg.stop is None:
                how = "killed: the journal ends without a RunStop"
            else:
                how = f"{seg.stop.status}: {seg.stop.fault}"
            out.append({"after_step": seg.last_step, "how": how,
                        **({} if plan is None else {"during": section_after(plan, seg.last_step)}),
                        "at_utc": iso(seg.stop.stop_utc if seg.stop else seg.last_utc),
                        "resumed_utc": iso(nxt.start.start_utc) if nxt else None,
                        "resumed_from_step": nxt.start.resumed_from_step if nxt else None})
        return out


def iso(t: float | None) -> str | None:
    """ISO 8601 UTC time of a POSIX time (None stays None)."""
    return None if t is None else datetime.fromtimestamp(t, timezone.utc).isoformat()


def sequence_steps(plan: P.Plan) -> int:
    """Steps a resume can continue after: setup and sequence (teardown always runs whole)."""
    return len(plan.setup) + len(plan.sequence)


def section_after(plan: P.Plan, done: int) -> str:
    """The section of the step after ``done`` completed steps: where a run was stopped."""
    if done < len(plan.setup):
        return "setup"
    return "sequence" if done < sequence_steps(plan) else "teardown"


def _key(index: Any) -> Any:
    return round(index, 9) if isinstance(index, float) else index


# ---------------------------------------------------------------- labels (units that are true)
def _method_value(si: float, unit: str, difference: bool = False) -> float | None:
    try:
        return from_si(si, unit, difference=difference)
    except (UnitError, ZeroDivisionError):
        return None


def si_label(unit: str) -> str:
    """The SI unit a value converted from ``unit`` is stored in (``mmHg`` -> ``Pa``)."""
    try:
        info = unit_info(unit)
    except UnitError:
        return ""
    if info.dimension == "humidity":
        return "1"  # relative humidity is stored as a fraction
    return si_unit_of_dimension(info.dimension) or info.si_unit


def label_condition(c: P.ConditionSpec) -> dict[str, Any]:
    """A nominal condition: SI value with its SI unit, and the same in the method's unit."""
    return {"name": c.name, "nominal": c.nominal, "tolerance": c.tolerance,
            "unit": si_label(c.unit), "method_unit": c.unit,
            "nominal_in_method_unit": _method_value(c.nominal, c.unit),
            "tolerance_in_method_unit": _method_value(c.tolerance, c.unit, difference=True)}


def label_actual(actual: dict[str, Any], nominal: list[P.ConditionSpec]) -> dict[str, Any]:
    """Add the SI unit to each measured ambient condition (min/max/mean are SI)."""
    units = {c.name: si_label(c.unit) for c in nominal}
    default = {"temperature": "K", "pressure": "Pa", "humidity": "1"}
    out = dict(actual)
    amb = out.get("ambient")
    if isinstance(amb, dict):
        out["ambient"] = {k: {**v, "unit": units.get(k) or default.get(k, "")}
                          for k, v in amb.items()}
    return out


def index_labels(plan: P.Plan) -> dict[tuple, tuple[str, str]]:
    """``(target, index) -> (SI unit, method unit)`` for every quantity index of the plan.

    The plan stores indices in SI. The unit written in the method is taken from the step when
    the checker recorded it (``index_unit``); otherwise the index's dimension is found from the
    command it indexes (a chamber setpoint, an angle, a rate) and shown in its display unit.
    """
    out: dict[tuple, tuple[str, str]] = {}
    last: dict[str, float] = {}
    for s in plan.commands():
        if isinstance(s, P.SetTemperature):
            last["temperature"] = s.setpoint
        elif isinstance(s, P.MoveAxis):
            last["angle"] = s.angle
        elif isinstance(s, (P.SetRate, P.Spin)):
            last["angular_rate"] = s.rate
        if not isinstance(s, (P.BeginCall, P.Derive)) or not isinstance(s.index, float):
            continue
        written = getattr(s, "index_unit", None)
        if written:
            try:
                out[(s.target, _key(s.index))] = (si_label(written), written)
                continue
            except UnitError:
                pass
        for dim, v in last.items():
            if abs(v - s.index) <= 1e-9 * max(1.0, abs(v)):
                out[(s.target, _key(s.index))] = (si_unit_of_dimension(dim),
                                                  DISPLAY_UNIT.get(dim, ""))
                break
    return out


def label_index(index: Any, labels: tuple[str, str] | None) -> dict[str, Any]:
    """``{"index_unit": "K", "index_in_method_unit": "25 degC"}`` for a quantity index."""
    if not isinstance(index, float) or labels is None:
        return {}
    si, unit = labels
    shown = _method_value(index, unit) if unit else None
    return {"index_unit": si,
            "index_in_method_unit": f"{shown:.6g} {unit}" if shown is not None else None}


def dut_fields(plan: P.Plan, given: dict[str, str]) -> dict[str, Any]:
    """The DUT as the method declares it (lists stay lists) plus the run's ``--dut`` fields."""
    return {"kind": plan.dut_kind, **{k: (list(v) if isinstance(v, (list, tuple)) else v)
                                      for k, v in plan.dut_fields.items()}, **given}


def method_id(plan: P.Plan) -> str:
    """The method's id: its file name without ``.itm``."""
    return Path(plan.method_file).stem


def _resolve(file: str) -> Path | None:
    for p in (Path(file), REPO / file):
        if p.is_file():
            return p
    return None


def procedure_files(plan: P.Plan) -> list[dict[str, Any]]:
    """Every procedure file the plan was elaborated from (stdlib plans), with its sha256."""
    out = []
    for f in sorted({s.where.file for s in plan.commands()} - {plan.method_file}):
        p = _resolve(f)
        out.append({"path": f, "sha256": hashlib.sha256(p.read_bytes()).hexdigest()
                    if p is not None else None})
    return out


def virtual_lab(rig_file: str) -> bool:
    """True when a driver rig file points at ``inertest lab serve`` (the virtual lab)."""
    try:
        text = Path(rig_file).read_text(encoding="utf-8")
    except OSError:
        return False
    from .errors import InertestError
    from .rigfile import load_rig

    if "written by inertest lab serve" in text:
        return True
    try:
        return "virtual_operator" in load_rig(rig_file).resources
    except InertestError:
        return False
