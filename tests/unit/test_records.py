"""Run records: record.json / results.json validate against their schemas, raw.h5 holds one group
per record step, the hashes in the record match the files."""

from __future__ import annotations

import hashlib
import json

import h5py
import numpy as np
import pytest

from inertest_dsl.check import check_file
from inertest_dsl.executor import Executor, Operator
from inertest_dsl.records import RecordDoc, ResultsDoc, schema, write_run
from rigs.fake import FakeRig


def _sha(p):
    return hashlib.sha256(p.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def run(repo_root, virtual_rig_path):
    plan = check_file(repo_root / "examples/methods/ak10_acceptance.itm", virtual_rig_path).plan
    rig = FakeRig.from_plan(plan, seed=3, options={"ch1": {"tau": 30.0}})
    return Executor(plan, rig, Operator(), keep_raw=True).run()


def test_write_run_validates_and_hashes_match(run, tmp_path):
    assert run.status == "completed", run.fault
    folder = write_run(run, tmp_path, simulated=True, dut={"serial": "SN-1"}, operator="tester",
                       seed=3, truth={"ak10": {"k1": 0.1}})
    rec = RecordDoc.model_validate_json((folder / "record.json").read_text())
    res = ResultsDoc.model_validate_json((folder / "results.json").read_text())
    assert rec.run_id == res.run_id == folder.name
    assert rec.simulated and rec.status == "completed" and rec.seed == 3
    assert rec.dut["serial"] == "SN-1" and rec.personnel[0]["name"] == "tester"
    assert rec.method["sha256"] == run.plan.method_sha256
    assert rec.method["text"] == run.plan.method_text
    assert rec.truth == {"ak10": {"k1": 0.1}}
    assert rec.results.sha256 == _sha(folder / rec.results.path)
    assert rec.raw_data.sha256 == _sha(folder / rec.raw_data.path)
    assert len(rec.steps) == len(run.steps) and rec.prompts == run.prompts
    assert rec.conditions["actual"]["T_dut_K"]["min"] <= rec.conditions["actual"]["T_dut_K"]["max"]
    assert len(res.estimates) == len(run.estimate_log)
    assert [e.target for e in res.estimates] == [t for t, _, _ in run.estimate_log]
    assert len(res.criteria) == len(run.plan.criteria)
    assert res.outcome == run.outcome
    for e in res.estimates:
        for p in e.parameters:
            assert p.U == pytest.approx(2 * p.u) and p.k == 2.0


def test_raw_h5_one_group_per_record_step(run, tmp_path):
    folder = write_run(run, tmp_path, simulated=True, dut={"serial": "SN-1"})
    record_steps = [s["n"] for s in run.steps if s["op"] == "record"]
    with h5py.File(folder / "raw.h5", "r") as h5:
        groups = sorted(h5.keys())
        assert len(groups) == len(record_steps) == len(run.readings)
        for g, n, rd in zip(groups, record_steps, run.readings):
            grp = h5[g]
            assert grp.attrs["step"] == n == rd.step
            row = json.loads(grp.attrs["row"])
            np.testing.assert_allclose(grp["channels/u"][()].mean(), row["u"], rtol=1e-12)
            assert len(grp["t"]) == row["n"] == len(grp["channels/u"])
            assert "context/T_dut" in grp and "context/angle.odg5.0" in grp


def test_two_runs_never_share_a_folder(run, tmp_path):
    a = write_run(run, tmp_path, simulated=True, dut={})
    b = write_run(run, tmp_path, simulated=True, dut={})
    assert a != b and a.exists() and b.exists()


def test_without_raw_samples(repo_root, virtual_rig_path, tmp_path):
    plan = check_file(repo_root / "examples/methods/imu_accel_8pos.itm", virtual_rig_path).plan
    r = Executor(plan, FakeRig.from_plan(plan), keep_raw=False).run()
    folder = write_run(r, tmp_path, simulated=True, dut={"serial": "1"})
    rec = RecordDoc.model_validate_json((folder / "record.json").read_text())
    assert rec.raw_data is None and not (folder / "raw.h5").exists()
    ResultsDoc.model_validate_json((folder / "results.json").read_text())


def test_schemas_published():
    for name in ("record", "results"):
        s = schema(name)
        assert s["title"] == f"inertest {name}.json" and "properties" in s
