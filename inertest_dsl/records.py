"""Run records: ``record.json`` and ``results.json``, built from the run documents.

:class:`RecordWriter` is a subscriber: it folds the documents of a run (see
:mod:`inertest_dsl.documents`) and writes both files atomically at ``RunStop``. The same
builder makes them from a journal alone (:func:`rebuild_from_journal`, for a killed run:
status ``interrupted``), and :func:`read_run` reads any run folder, finished, aborted or killed.
The documents are pydantic models, so their JSON Schemas are published
(``inertest schema record|results``) and every written file validates against them.
"""

from __future__ import annotations

import getpass
import hashlib
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

from pydantic import BaseModel, Field, ValidationError

from . import __version__
from . import record_build as B
from .documents import (CriterionDoc, EstimateDoc, ParameterDoc, RunStart,  # noqa: F401
                        RunStop, estimate_doc)  # ParameterDoc: re-exported for old imports
from .errors import ConfigError
from .journal import (JOURNAL, PLAN_FILE, RAW_INDEX, SOURCES_FILE, JournalContents, read_journal,
                      write_atomic, write_raw_index)
from .plan import Plan


class FileRef(BaseModel):
    path: str
    sha256: str


class RecordDoc(BaseModel):
    """``record.json``: what was run, on what, by whom, when, under which conditions."""

    run_id: str
    simulated: bool
    interpreter: str
    method: dict[str, Any]  # file, id, title, version, sha256, text, procedure_files
    rig: dict[str, Any]
    dut: dict[str, Any]
    personnel: list[dict[str, str]]
    date_utc: dict[str, str | None]
    site: dict[str, Any]
    conditions: dict[str, Any]
    seed: int | None = None
    truth: dict[str, Any] = Field(default_factory=dict)
    status: str  # completed | aborted | failed | interrupted
    fault: str | None = None
    virtual_time_s: float
    wall_time_s: float
    steps: list[dict[str, Any]]
    prompts: list[dict[str, Any]]
    raw_data: FileRef | None = None  # raw.h5, the index of the per-step raw files
    raw_files: list[FileRef] = Field(default_factory=list)
    results: FileRef | None = None
    journal: str | None = None
    interruptions: list[dict[str, Any]] = Field(default_factory=list)  # kills/aborts + resumes
    transactions: list[dict[str, Any]] = Field(default_factory=list)
    equipment: list[dict[str, Any]] = Field(default_factory=list)


class ResultsDoc(BaseModel):
    """``results.json``: every estimate and every criterion with its outcome."""

    run_id: str
    simulated: bool
    status: str
    outcome: str
    method: dict[str, Any] = Field(default_factory=dict)  # id, title, version, sha256
    dut: dict[str, Any] = Field(default_factory=dict)
    date_utc: dict[str, str | None] = Field(default_factory=dict)
    estimates: list[EstimateDoc]
    estimate_errors: list[dict[str, Any]] = Field(default_factory=list)
    criteria: list[CriterionDoc]


def schema(name: str) -> dict:
    model = {"record": RecordDoc, "results": ResultsDoc}[name]
    s = model.model_json_schema()
    s["title"] = f"inertest {name}.json"
    return s


def new_run_id(utc: float | None = None) -> str:
    """A run id that names its folder (the executor's: UTC start stamp + 8 random hex)."""
    from .executor import new_run_id as _new

    return _new(utc)


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


# ---------------------------------------------------------------- building
def build(state: B.RunState, plan: Plan, folder: Path,
          operator: str | None = None) -> tuple[RecordDoc, ResultsDoc]:
    """``record.json`` and ``results.json`` contents of ``state`` (not written)."""
    start, stop = state.start, state.stop
    status = state.status
    simulated = start.simulated or B.virtual_lab(start.rig_file)
    end_utc = stop.stop_utc if stop is not None else state.segments[-1].last_utc
    dates = {"start": B.iso(start.start_utc), "end": B.iso(end_utc)}
    dut = B.dut_fields(plan, dict(start.dut))
    method = {"file": plan.method_file, "id": B.method_id(plan), "title": plan.title,
              "version": plan.version, "sha256": plan.method_sha256}
    labels = B.index_labels(plan)
    estimates, errors = [], []
    for (target, key), d in state.estimates.items():
        if d.estimate is None:
            errors.append({"target": target, "index": d.index, "procedure": d.procedure,
                           "error": d.error})
            continue
        extra = B.label_index(d.index, labels.get((target, key)))
        estimates.append(d.estimate.model_copy(update=extra) if extra else d.estimate)
    results = ResultsDoc(
        run_id=start.run_id, simulated=simulated, status=status,
        outcome=stop.outcome if stop is not None else "INTERRUPTED",
        method=method, dut=dut, date_utc=dates, estimates=estimates, estimate_errors=errors,
        criteria=[v.criterion for v in state.verdicts])
    T = [r.row["T_dut"] for r in state.readings.values() if isinstance(r.row.get("T_dut"), float)]
    actual: dict[str, Any] = {"T_dut_K": {"min": min(T), "max": max(T), "mean": sum(T) / len(T),
                                          "unit": "K"}} if T else {}
    if stop is not None:
        actual.update(B.label_actual(stop.conditions, plan.conditions))
    steps, trace = [], []
    for n in sorted(state.steps):
        for s in [state.steps[n]] + [r for r in state.restores if r.n == n]:
            steps.append(s.model_dump(exclude={"run_id", "kind", "transactions"}))
            trace.extend(s.transactions)
    if stop is not None:
        trace.extend(stop.transactions)
    wall = sum((seg.stop.wall if seg.stop is not None else seg.last_utc - seg.start.start_utc)
               for seg in state.segments)
    t_virtual = stop.t_virtual if stop is not None else max(
        (s.t_stop for s in state.steps.values()), default=0.0)
    raw = sorted(folder.glob("raw/record_*.h5"))
    record = RecordDoc(
        run_id=start.run_id, simulated=simulated, interpreter=f"inertest {__version__}",
        method={**method, "text": plan.method_text, "procedure_files": procedure_files(folder, plan)},
        rig={"file": plan.rig_file, "sha256": plan.rig_sha256,
             "roles": [r.model_dump() for r in plan.roles]},
        dut=dut, personnel=[{"name": operator or start.operator or getpass.getuser(),
                             "role": "operator"}],
        date_utc=dates, site=plan.site,
        conditions={"nominal": [B.label_condition(c) for c in plan.conditions],
                    "actual": actual},
        seed=start.seed, truth=start.truth, status=status,
        fault=stop.fault if stop is not None else
        f"interrupted after step {state.done_steps()} of {start.n_steps}, in the "
        f"{B.section_after(plan, state.done_steps())} (the journal ends without a RunStop)",
        virtual_time_s=t_virtual, wall_time_s=wall, steps=steps,
        prompts=[p.model_dump(exclude={"run_id", "kind"}) for p in state.prompts],
        raw_data=FileRef(path=RAW_INDEX, sha256=_sha(folder / RAW_INDEX))
        if (folder / RAW_INDEX).is_file() else None,
        raw_files=[FileRef(path=f"raw/{p.name}", sha256=_sha(p)) for p in raw],
        journal=JOURNAL if (folder / JOURNAL).is_file() else None,
        interruptions=state.interruptions(plan), transactions=trace,
        equipment=start.equipment)
    return record, results


def procedure_files(folder: Path, plan: Plan) -> list[dict[str, Any]]:
    """The procedure files' hashes as the journal took them at RunStart (else hashed now)."""
    try:
        return json.loads((folder / SOURCES_FILE).read_text(encoding="utf-8"))["procedure_files"]
    except (OSError, ValueError, KeyError):
        return B.procedure_files(plan)


def write_files(record: RecordDoc, results: ResultsDoc, folder: Path) -> None:
    """Write ``results.json`` then ``record.json`` (which holds its hash), each atomically."""
    res_bytes = results.model_dump_json(indent=2).encode("utf-8")
    write_atomic(folder / "results.json", res_bytes)
    record = record.model_copy(update={"results": FileRef(
        path="results.json", sha256=hashlib.sha256(res_bytes).hexdigest())})
    write_atomic(folder / "record.json", record.model_dump_json(indent=2).encode("utf-8"))


class RecordWriter:
    """Subscriber that writes ``record.json`` and ``results.json`` at ``RunStop``.

    Parameters
    ----------
    folder : path
        The run folder (the journal creates it at ``RunStart``; created here if absent).
    plan : Plan
        The plan being run (method text, roles, site, nominal conditions of the record).
    prior : iterable of (document, utc)
        Documents of the interrupted run a resume continues (from :func:`read_journal`).
    operator : str, optional
        Operator name; default the RunStart's, else the login name.
    """

    def __init__(self, folder: str | Path, plan: Plan, *, prior: Iterable[tuple[Any, float]] = (),
                 operator: str | None = None) -> None:
        self.folder, self.plan, self.operator = Path(folder), plan, operator
        self.state = B.RunState()
        for doc, utc in prior:
            self.state.add(doc, utc)
        self.written: Path | None = None

    def __call__(self, doc: Any) -> None:
        self.state.add(doc, time.time())
        if isinstance(doc, RunStop):
            self.write()

    def write(self) -> Path:
        self.folder.mkdir(parents=True, exist_ok=True)
        write_files(*build(self.state, self.plan, self.folder, self.operator), self.folder)
        self.written = self.folder
        return self.folder


class RunFolderWriter:
    """Subscriber that keeps a run folder: the journal as the run goes, the record and the
    report (``report.html``) at its end.

    The folder is ``out/RUN_ID``, created at ``RunStart`` (``folder`` is None before). Dry runs
    (a simulated RunStart) fsync the journal every 0.5 s, real runs after every document.

    Parameters
    ----------
    plan : Plan
        The plan being run.
    out : path
        Where run folders go.
    keep_raw : bool
        Write the raw samples of every record step (``raw/``).
    """

    def __init__(self, plan: Plan, out: str | Path, *, keep_raw: bool = True,
                 operator: str | None = None) -> None:
        self.plan, self.out, self.keep_raw, self.operator = plan, Path(out), keep_raw, operator
        self.folder: Path | None = None
        self._subs: list[Any] = []

    def __call__(self, doc: Any) -> None:
        from .journal import Journal

        if isinstance(doc, RunStart) and self.folder is None:
            self.folder = self.out / doc.run_id
            journal = Journal.for_plan(self.folder, self.plan,
                                       fsync_interval=0.5 if doc.simulated else 0.0)
            from .report import ReportWriter

            self._subs = [journal, RecordWriter(self.folder, self.plan, operator=self.operator),
                          ReportWriter(self.folder)]
        if not self.keep_raw and getattr(doc, "block", None) is not None:
            doc = doc.model_copy(update={"block": None})
        for sub in self._subs:
            sub(doc)

    def open_raw_stream(self, run_id: str, step: int, call: int | None = None) -> Any:
        """The journal's raw-file writer for a long record step (see ``Journal``)."""
        if not self.keep_raw or not self._subs:
            return None
        return self._subs[0].open_raw_stream(run_id, step, call)


# ---------------------------------------------------------------- reading back
@dataclass(frozen=True)
class RunRecord:
    """A run folder read back (finished, aborted, or killed and rebuilt from its journal)."""

    folder: Path
    record: RecordDoc
    results: ResultsDoc
    final: bool  # True: the run wrote its own record.json/results.json; False: rebuilt
    done_steps: int  # steps 1..done_steps completed
    n_steps: int
    torn: bool = False  # the journal's last line was cut by the crash

    @property
    def status(self) -> str:
        return self.record.status

    @property
    def run_id(self) -> str:
        return self.record.run_id

    def estimate(self, target: str, index: Any = None) -> EstimateDoc | None:
        """The estimate bound to ``target`` (and ``index``, SI), or None."""
        for e in self.results.estimates:
            if e.target == target and (e.index == index or (
                    isinstance(e.index, float) and isinstance(index, (int, float))
                    and abs(e.index - index) < 1e-9)):
                return e
        return None


def load_plan(folder: Path) -> Plan:
    try:
        return Plan.model_validate_json((folder / PLAN_FILE).read_bytes())
    except OSError as e:
        raise ConfigError(f"{folder}: no readable {PLAN_FILE} ({e.strerror})") from None
    except ValidationError as e:
        raise ConfigError(f"{folder / PLAN_FILE}: damaged ({str(e).splitlines()[0]})") from None


def state_of(journal: JournalContents) -> B.RunState:
    state = B.RunState()
    for doc, utc in zip(journal.docs, journal.utc):
        state.add(doc, utc)
    if not state.segments:
        raise ConfigError(f"{journal.folder}: the journal holds no RunStart")
    return state


def rebuild_from_journal(folder: str | Path, *, write: bool = False,
                         journal: JournalContents | None = None) -> RunRecord:
    """Build the record of a run folder from its journal alone (``write``: also write the files)."""
    folder = Path(folder)
    journal = journal if journal is not None else read_journal(folder)
    state = state_of(journal)
    plan = load_plan(folder)
    if write:
        raw = [f"raw/{p.name}" for p in sorted(folder.glob("raw/record_*.h5"))]
        if raw:
            write_raw_index(folder, raw)
    record, results = build(state, plan, folder)
    if write:
        write_files(record, results, folder)
    return RunRecord(folder, record, results, final=False,
                     done_steps=state.done_steps(),
                     n_steps=state.start.n_steps, torn=journal.torn)


def read_run(run_dir: str | Path) -> RunRecord:
    """Read a run folder: its final files when the run wrote them, else its journal.

    Raises
    ------
    ConfigError
        Not a run folder (neither final files nor a journal), or damaged files (one line).
    """
    folder = Path(run_dir)
    if not folder.is_dir():
        raise ConfigError(f"{folder}: no such run folder")
    rec_p, res_p = folder / "record.json", folder / "results.json"
    journal = read_journal(folder) if (folder / JOURNAL).is_file() else None
    # final files are the truth unless the journal went on after them (a resumed run killed)
    if rec_p.is_file() and res_p.is_file() and (journal is None or journal.stop is not None):
        try:
            record = RecordDoc.model_validate_json(rec_p.read_bytes())
            results = ResultsDoc.model_validate_json(res_p.read_bytes())
        except ValidationError as e:
            raise ConfigError(f"{folder}: damaged record ({str(e).splitlines()[0]})") from None
        done = 0
        for s in record.steps:
            if s.get("n") == done + 1 and s.get("status") == "done":
                done += 1
        n_steps = journal.start.n_steps if journal is not None and journal.start is not None \
            else len(record.steps)
        return RunRecord(folder, record, results, final=True, done_steps=done, n_steps=n_steps)
    if journal is not None:
        return rebuild_from_journal(folder, journal=journal)
    raise ConfigError(f"{folder}: not a run folder (no record.json, no {JOURNAL})")


# ---------------------------------------------------------------- compatibility
def documents_from_result(result: Any, run_id: str, *, simulated: bool, dut: dict[str, str],
                          operator: str | None = None, seed: int | None = None,
                          truth: dict[str, Any] | None = None,
                          transactions: list[dict[str, Any]] | None = None,
                          equipment: list[dict[str, Any]] | None = None) -> list[Any]:
    """The document stream of a finished :class:`~inertest_dsl.executor.RunResult`."""
    from .documents import EstimateDone, PromptAnswered, Reading, StepDone, VerdictDone

    plan = result.plan
    n_steps = len(plan.setup) + len(plan.sequence) + len(plan.teardown)
    docs: list[Any] = [RunStart(
        run_id=run_id, title=plan.title, version=plan.version, method_file=plan.method_file,
        method_sha256=plan.method_sha256, rig_file=plan.rig_file, rig_sha256=plan.rig_sha256,
        simulated=simulated, dut=dict(dut), seed=seed, start_utc=result.start_utc,
        n_steps=n_steps, operator=operator, equipment=equipment or [], truth=truth or {})]
    readings = {r.step: r for r in result.readings}
    for s in result.steps:
        docs.append(StepDone(run_id=run_id, **{k: v for k, v in s.items()
                                               if k in StepDone.model_fields}))
        r = readings.get(s["n"])
        if r is not None:
            docs.append(Reading(run_id=run_id, n=r.step, call=r.call, row=r.row, block=r.block))
    for p in result.prompts:
        docs.append(PromptAnswered(run_id=run_id, **p))
    for target, index, est in result.estimate_log:
        docs.append(EstimateDone(run_id=run_id, target=target, index=index,
                                 procedure=est.procedure,
                                 estimate=estimate_doc(target, index, est), live=est))
    units = {(c.target, c.parameter, c.text): c.unit for c in plan.criteria}
    for v in result.verdicts:
        docs.append(VerdictDone(run_id=run_id, criterion=CriterionDoc(
            text=v.text, target=v.target, index=v.index, parameter=v.parameter,
            value=_finite(v.value), u=_finite(v.u),
            limits=[_finite(v.limits[0]), _finite(v.limits[1])],
            pass_band=[_finite(v.pass_band[0]), _finite(v.pass_band[1])]
            if v.pass_band else None, decision=v.rule, k=v.k, outcome=v.outcome,
            reason=v.reason, unit=units.get((v.target, v.parameter, v.text), ""))))
    docs.append(RunStop(run_id=run_id, status=result.status, outcome=result.outcome,
                        fault=result.fault, t_virtual=result.t_virtual, wall=result.wall,
                        stop_utc=result.stop_utc, conditions=result.conditions,
                        transactions=transactions or []))
    return docs


def _finite(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(float(x)) else float(x)


def write_run(result: Any, out_dir: str | Path, *, simulated: bool, dut: dict[str, str],
              operator: str | None = None, seed: int | None = None,
              truth: dict[str, Any] | None = None,
              transactions: list[dict[str, Any]] | None = None,
              equipment: list[dict[str, Any]] | None = None) -> Path:
    """Write the run folder of a finished RunResult (journal, raw files, record, results).

    Kept for callers that run an :class:`Executor` themselves; a run with subscribers writes
    the same folder as it goes. The folder never overwrites an older run.
    """
    from .journal import Journal

    run_id = getattr(result, "run_id", "") or new_run_id(result.start_utc)
    if (Path(out_dir) / run_id).exists():
        run_id = new_run_id(result.start_utc)
    folder = Path(out_dir) / run_id
    journal = Journal.for_plan(folder, result.plan)
    writer = RecordWriter(folder, result.plan, operator=operator)
    docs = list(getattr(result, "documents", None) or [])
    if docs:  # the run's own documents: re-stamped only when the folder name had to change
        docs = [d if d.run_id == run_id else d.model_copy(update={"run_id": run_id})
                for d in docs]
        s = docs[0]
        docs[0] = s.model_copy(update={  # what the caller knows that the executor was not told
            "simulated": simulated, "dut": {**s.dut, **dut}, "operator": operator or s.operator,
            "seed": s.seed if seed is None else seed, "truth": truth or s.truth,
            "equipment": equipment or s.equipment})
    else:
        docs = documents_from_result(result, run_id, simulated=simulated, dut=dut,
                                     operator=operator, seed=seed, truth=truth,
                                     transactions=transactions, equipment=equipment)
    for doc in docs:
        journal(doc)
        writer(doc)
    return folder
