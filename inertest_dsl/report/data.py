"""What a report shows, read from a run folder alone (finished, aborted, killed or resumed).

:func:`load` reads the record and results (rebuilt from the journal when the run did not write
them), the plan the run executed, the journal's readings and step times, and opens raw series
only when a figure asks for them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

from .. import plan as P
from ..documents import EstimateDoc, Reading, StepDone
from ..journal import JOURNAL, read_journal
from ..records import RunRecord, load_plan, read_run


@dataclass
class EstimateData:
    """One estimate with the readings it was computed from (rows in step order)."""

    doc: EstimateDoc
    rows: list[dict[str, Any]] = field(default_factory=list)
    steps: list[int] = field(default_factory=list)  # step number of each row

    @property
    def key(self) -> str:
        return label_of(self.doc.target, self.doc.index_in_method_unit or self.doc.index)


def label_of(target: str, index: Any) -> str:
    if index is None:
        return target
    if isinstance(index, float):
        return f"{target}[{index:.6g}]"
    return f"{target}[{index}]"


@dataclass
class ReportData:
    """A run folder as a report reads it."""

    folder: Path
    run: RunRecord
    plan: P.Plan | None
    readings: dict[int, Reading]
    steps: dict[int, StepDone]
    estimates: list[EstimateData]
    raw_cache: dict[int, Any] = field(default_factory=dict)

    @property
    def record(self):
        return self.run.record

    @property
    def results(self):
        return self.run.results

    @property
    def channel_unit(self) -> str:
        """The DUT's output unit (``V`` for ``output voltage``), as its raw channels carry it."""
        from ..journal import OUTPUT_UNITS

        out = self.record.dut.get("output", "voltage")
        out = out[0] if isinstance(out, list) and out else out
        return OUTPUT_UNITS.get(str(out), "output unit")

    def estimates_of(self, family: str) -> Iterator[EstimateData]:
        """Estimates whose procedure id starts with ``family`` (``noise.``)."""
        return (e for e in self.estimates if e.doc.procedure.startswith(family))

    def step_times(self) -> list[tuple[float, float, StepDone]]:
        return [(s.t_start, s.t_stop, s) for _, s in sorted(self.steps.items())]

    def commands(self) -> list[tuple[Any, StepDone | None]]:
        """Each plan step with its StepDone (None: not run)."""
        if self.plan is None:
            return []
        return [(c, self.steps.get(n)) for n, c in enumerate(self.plan.commands(), 1)]

    def raw(self, step: int) -> dict[str, Any] | None:
        """``{"t": array, "channels": {...}, "context": {...}}`` of record step ``step``."""
        if step not in self.raw_cache:
            self.raw_cache[step] = self._load_raw(step)
        return self.raw_cache[step]

    def _load_raw(self, step: int) -> dict[str, Any] | None:
        from ..journal import raw_name

        path = self.folder / raw_name(step)
        out = None
        if path.is_file():
            import h5py
            import numpy as np

            try:
                with h5py.File(path, "r") as h5:
                    out = {"t": np.asarray(h5["t"]),
                           "channels": {k: np.asarray(v) for k, v in h5.get("channels", {}).items()},
                           "context": {k: np.asarray(v) for k, v in h5.get("context", {}).items()}}
            except (OSError, KeyError):
                out = None
        return out


def _key(index: Any) -> Any:
    return round(index, 9) if isinstance(index, float) else index


def _call_targets(plan: P.Plan | None) -> dict[int, tuple[str, Any]]:
    """Procedure call id -> (target, index) of the estimate its readings feed."""
    out: dict[int, tuple[str, Any]] = {}
    if plan is None:
        return out
    for s in plan.commands():
        if isinstance(s, P.BeginCall) and s.target:
            out[s.id] = (s.target, _key(s.index))
    return out


def _parent_calls(plan: P.Plan | None) -> dict[int, int]:
    """Nested call id -> id of the enclosing call (readings of an inner call feed both)."""
    out: dict[int, int] = {}
    if plan is None:
        return out
    stack: list[int] = []
    for s in plan.commands():
        if isinstance(s, P.BeginCall):
            if stack:
                out[s.id] = stack[-1]
            stack.append(s.id)
        elif isinstance(s, P.EndCall) and stack:
            stack.pop()
    return out


def load(folder: str | Path) -> ReportData:
    """Read everything a report needs from ``folder``.

    Raises
    ------
    ConfigError
        Not a run folder, or damaged files (one line).
    """
    folder = Path(folder)
    run = read_run(folder)
    try:
        plan = load_plan(folder)
    except Exception:  # noqa: BLE001 - a report of a folder without plan.json still shows results
        plan = None
    readings: dict[int, Reading] = {}
    steps: dict[int, StepDone] = {}
    if (folder / JOURNAL).is_file():
        for doc in read_journal(folder).docs:
            if isinstance(doc, Reading):
                readings[doc.n] = doc
            elif isinstance(doc, StepDone) and not doc.op.startswith("restore:"):
                steps[doc.n] = doc
    targets, parents = _call_targets(plan), _parent_calls(plan)
    by_key: dict[tuple, EstimateData] = {}
    ests = []
    for doc in run.results.estimates:
        e = EstimateData(doc)
        ests.append(e)
        by_key[(doc.target, _key(doc.index))] = e
    for n in sorted(readings):
        call = readings[n].call
        while call is not None:
            e = by_key.get(targets.get(call, ("", None)))
            if e is not None:
                e.rows.append(dict(readings[n].row))
                e.steps.append(n)
                break
            call = parents.get(call)
    return ReportData(folder, run, plan, readings, steps, ests)


def finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
