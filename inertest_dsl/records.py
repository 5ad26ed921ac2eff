"""Run records: ``record.json``, ``raw.h5`` (samples per record step), ``results.json``.

The documents are pydantic models, so their JSON Schemas are published
(``inertest schema record|results``) and every written file validates against them.
"""

from __future__ import annotations

import getpass
import hashlib
import json
import math
import uuid
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, Field

from . import __version__
from .estimates import Estimate
from .executor import RunResult


class FileRef(BaseModel):
    path: str
    sha256: str


class RecordDoc(BaseModel):
    """``record.json``: what was run, on what, by whom, when, under which conditions."""

    run_id: str
    simulated: bool
    interpreter: str
    method: dict[str, Any]
    rig: dict[str, Any]
    dut: dict[str, Any]
    personnel: list[dict[str, str]]
    date_utc: dict[str, str]
    site: dict[str, Any]
    conditions: dict[str, Any]
    seed: int | None = None
    truth: dict[str, Any] = Field(default_factory=dict)
    status: str
    fault: str | None = None
    virtual_time_s: float
    wall_time_s: float
    steps: list[dict[str, Any]]
    prompts: list[dict[str, Any]]
    raw_data: FileRef | None = None
    results: FileRef | None = None
    transactions: list[dict[str, Any]] = Field(default_factory=list)
    equipment: list[dict[str, Any]] = Field(default_factory=list)


class ParameterDoc(BaseModel):
    name: str
    value: float
    unit: str
    u: float
    U: float
    k: float = 2.0
    dof: float | None = None
    flags: list[str] = Field(default_factory=list)


class EstimateDoc(BaseModel):
    target: str
    index: float | str | None = None
    procedure: str
    parameters: list[ParameterDoc]
    covariance: list[list[float]] | None = None
    cov_names: list[str] = Field(default_factory=list)
    residuals: list[float] = Field(default_factory=list)
    residual_rms: float = 0.0
    flags: list[str] = Field(default_factory=list)
    warnings: list[str] = Field(default_factory=list)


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


class ResultsDoc(BaseModel):
    """``results.json``: every estimate and every criterion with its outcome."""

    run_id: str
    simulated: bool
    status: str
    outcome: str
    estimates: list[EstimateDoc]
    criteria: list[CriterionDoc]


def schema(name: str) -> dict:
    model = {"record": RecordDoc, "results": ResultsDoc}[name]
    s = model.model_json_schema()
    s["title"] = f"inertest {name}.json"
    return s


def _finite(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(float(x)) else float(x)


def estimate_doc(target: str, index: Any, est: Estimate) -> EstimateDoc:
    params = [ParameterDoc(name=p.name, value=float(p.value), unit=p.unit, u=float(p.u),
                           U=float(p.U), dof=_finite(p.dof), flags=list(p.flags))
              for p in est.parameters.values()]
    cov = None
    if est.covariance is not None:
        c = np.asarray(est.covariance, dtype=float)
        cov = [[float(v) for v in r] for r in np.nan_to_num(c)]
    return EstimateDoc(target=target, index=index, procedure=est.procedure, parameters=params,
                       covariance=cov, cov_names=list(est.cov_names),
                       residuals=[float(r) for r in np.asarray(est.residuals, float).ravel()],
                       residual_rms=est.residual_rms, flags=list(est.flags),
                       warnings=list(est.warnings))


def _iso(t: float) -> str:
    return datetime.fromtimestamp(t, timezone.utc).isoformat()


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def write_run(result: RunResult, out_dir: str | Path, *, simulated: bool, dut: dict[str, str],
              operator: str | None = None, seed: int | None = None,
              truth: dict[str, Any] | None = None,
              transactions: list[dict[str, Any]] | None = None,
              equipment: list[dict[str, Any]] | None = None) -> Path:
    """Write the run folder and return its path; the folder never overwrites an older run."""
    plan = result.plan
    stamp = datetime.fromtimestamp(result.start_utc, timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    run_id = f"{stamp}-{uuid.uuid4().hex[:8]}"
    folder = Path(out_dir) / run_id
    folder.mkdir(parents=True, exist_ok=False)
    raw_ref = _write_raw(result, folder / "raw.h5") if any(r.block is not None
                                                           for r in result.readings) else None
    results = ResultsDoc(
        run_id=run_id, simulated=simulated, status=result.status, outcome=result.outcome,
        estimates=[estimate_doc(t, i, e) for t, i, e in result.estimate_log],
        criteria=[CriterionDoc(text=v.text, target=v.target, index=v.index, parameter=v.parameter,
                               value=_finite(v.value), u=_finite(v.u),
                               limits=[_finite(v.limits[0]), _finite(v.limits[1])],
                               pass_band=[_finite(v.pass_band[0]), _finite(v.pass_band[1])]
                               if v.pass_band else None, decision=v.rule, k=v.k,
                               outcome=v.outcome, reason=v.reason) for v in result.verdicts])
    res_path = folder / "results.json"
    res_path.write_text(results.model_dump_json(indent=2), encoding="utf-8")
    T = [r.row["T_dut"] for r in result.readings if "T_dut" in r.row]
    actual = {"T_dut_K": {"min": min(T), "max": max(T), "mean": float(np.mean(T))}} if T else {}
    actual.update(result.conditions)
    record = RecordDoc(
        run_id=run_id, simulated=simulated, interpreter=f"inertest {__version__}",
        method={"file": plan.method_file, "title": plan.title, "version": plan.version,
                "sha256": plan.method_sha256, "text": plan.method_text},
        rig={"file": plan.rig_file, "sha256": plan.rig_sha256,
             "roles": [r.model_dump() for r in plan.roles]},
        dut={"kind": plan.dut_kind, **{k: str(v) for k, v in plan.dut_fields.items()}, **dut},
        personnel=[{"name": operator or getpass.getuser(), "role": "operator"}],
        date_utc={"start": _iso(result.start_utc), "end": _iso(result.stop_utc)},
        site=plan.site,
        conditions={"nominal": [c.model_dump() for c in plan.conditions], "actual": actual},
        seed=seed, truth=truth or {}, status=result.status, fault=result.fault,
        virtual_time_s=result.t_virtual, wall_time_s=result.wall,
        steps=[{k: v for k, v in s.items()} for s in result.steps], prompts=result.prompts,
        raw_data=raw_ref, results=FileRef(path="results.json", sha256=_sha(res_path)),
        transactions=transactions or [], equipment=equipment or [])
    (folder / "record.json").write_text(record.model_dump_json(indent=2), encoding="utf-8")
    return folder


def _write_raw(result: RunResult, path: Path) -> FileRef:
    import h5py

    with h5py.File(path, "w") as h5:
        for i, r in enumerate(result.readings):
            if r.block is None:
                continue
            g = h5.create_group(f"record_{i:04d}")
            g.attrs["step"] = r.step
            g.attrs["row"] = json.dumps({k: v for k, v in r.row.items()
                                         if isinstance(v, (int, float, str))})
            g.create_dataset("t", data=np.asarray(r.block.t), compression="gzip")
            for name, x in r.block.channels.items():
                g.create_dataset(f"channels/{name}", data=np.asarray(x), compression="gzip")
            for name, x in r.block.context.items():
                g.create_dataset(f"context/{name.replace(':', '.')}", data=np.asarray(x),
                                 compression="gzip")
    return FileRef(path=path.name, sha256=_sha(path))
