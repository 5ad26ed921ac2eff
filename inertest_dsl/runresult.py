"""The in-process view of a run, built only from the run documents it was sent.

:class:`RunResult` is itself a subscriber: the executor sends it every document first, so what a
caller reads here is exactly what the record writer, the journal and the console received.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from . import documents as D
from . import plan as P
from .estimates import Estimate
from .rig import SampleBlock
from .scopes import ScopedResults
from .verdicts import Verdict


@dataclass
class Reading:
    """One averaged record step: the estimator row plus its raw samples (when kept)."""

    step: int
    call: int | None
    row: dict[str, Any]
    block: SampleBlock | None


def verdict_from_doc(c: D.CriterionDoc) -> Verdict:
    """The :class:`Verdict` a criterion document describes (None limits are infinite)."""
    lo, hi = (c.limits + [None, None])[:2]
    limits = (-math.inf if lo is None else lo, math.inf if hi is None else hi)
    band = None
    if c.pass_band is not None:
        blo, bhi = (c.pass_band + [None, None])[:2]
        band = (-math.inf if blo is None else blo, math.inf if bhi is None else bhi)
    return Verdict(c.text, c.target, c.index, c.parameter, c.value, c.u, limits, band,
                   c.decision, c.k, c.outcome, c.reason)


@dataclass
class RunResult:
    """What a run did, collected from its documents (call it with each document)."""

    plan: P.Plan
    run_id: str = ""
    status: str = "running"  # completed | aborted | failed
    fault: str | None = None
    steps: list[dict] = field(default_factory=list)
    prompts: list[dict] = field(default_factory=list)
    readings: list[Reading] = field(default_factory=list)
    estimates: dict[str, Any] = field(default_factory=dict)  # target -> Estimate | {index: Estimate}
    estimate_log: list[tuple[str, Any, Estimate]] = field(default_factory=list)
    estimate_errors: list[D.EstimateDone] = field(default_factory=list)
    verdicts: list[Verdict] = field(default_factory=list)
    conditions: dict[str, dict] = field(default_factory=dict)
    transactions: list[dict] = field(default_factory=list)
    t_virtual: float = 0.0
    wall: float = 0.0
    start_utc: float = 0.0
    stop_utc: float = 0.0
    start: D.RunStart | None = None
    stop: D.RunStop | None = None
    documents: list[Any] = field(default_factory=list)
    folder: Any = None  # the run folder, when a record writer wrote one
    keep_blocks: bool = True  # False: raw samples went to disk, readings keep the rows only
    _scoped: ScopedResults = field(default_factory=ScopedResults, repr=False)

    @property
    def outcome(self) -> str:
        if self.stop is not None:
            return self.stop.outcome
        return "ABORTED"

    def __call__(self, doc: Any) -> None:
        kind = doc.kind
        if kind == "reading" and not self.keep_blocks and doc.block is not None:
            doc = doc.model_copy(update={"block": None})
        self.documents.append(doc)
        if kind == "step_done":
            self.steps.append(doc.model_dump(exclude={"run_id", "kind", "transactions"}))
            self.transactions.extend(doc.transactions)
        elif kind == "reading":
            self.readings.append(Reading(doc.n, doc.call, dict(doc.row), doc.block))
        elif kind == "prompt":
            self.prompts.append({"t": doc.t, "text": doc.text, "confirm": doc.confirm,
                                 "answer": doc.answer})
        elif kind == "estimate":
            self._estimate(doc)
        elif kind == "verdict":
            self.verdicts.append(verdict_from_doc(doc.criterion))
        elif kind == "run_start":
            self.start, self.run_id, self.start_utc = doc, doc.run_id, doc.start_utc
        elif kind == "run_stop":
            self.stop = doc
            self.status, self.fault = doc.status, doc.fault
            self.t_virtual, self.wall, self.stop_utc = doc.t_virtual, doc.wall, doc.stop_utc
            self.conditions = dict(doc.conditions)
            self.transactions.extend(doc.transactions)

    def _estimate(self, doc: D.EstimateDone) -> None:
        if doc.error is not None or doc.target is None:
            if doc.error is not None:
                self.estimate_errors.append(doc)
            return
        est = doc.live if doc.live is not None else D.estimate_from_doc(doc.estimate)
        self.estimate_log.append((doc.target, doc.index, est))
        self._scoped.bind(self.estimates, doc.scope, doc.target, doc.index, est)
