"""Records that say what they mean: true units, the DUT as declared, method identity, times,
procedure-file hashes, and 'simulated' for the virtual lab (one test per class)."""

from __future__ import annotations

import hashlib
from datetime import datetime

import pytest

from inertest_dsl.check import check_file
from inertest_dsl.executor import Executor, Operator
from inertest_dsl.records import (RecordDoc, ResultsDoc, RecordWriter, documents_from_result,
                                  read_run)
from inertest_dsl.journal import Journal
from inertest_dsl.record_build import label_actual
from inertest_dsl.units import to_si
from rigs.fake import FakeRig


@pytest.fixture(scope="module")
def ak10(repo_root, virtual_rig_path):
    plan = check_file(repo_root / "examples/methods/ak10_acceptance.itm", virtual_rig_path).plan
    rig = FakeRig.from_plan(plan, seed=3, options={"ch1": {"tau": 30.0}})
    return plan, Executor(plan, rig, Operator(), keep_raw=False).run()


def _write(tmp_path, plan, result, *, simulated=True, rig_file=None):
    docs = documents_from_result(result, "RUN-U", simulated=simulated, dut={"serial": "SN-9"})
    if rig_file is not None:
        docs[0] = docs[0].model_copy(update={"rig_file": str(rig_file)})
    folder = tmp_path / "RUN-U"
    j, w = Journal.for_plan(folder, plan), RecordWriter(folder, plan)
    for d in docs:
        j(d)
        w(d)
    rec = RecordDoc.model_validate_json((folder / "record.json").read_text())
    res = ResultsDoc.model_validate_json((folder / "results.json").read_text())
    return folder, rec, res


def test_conditions_are_si_labelled_si_and_given_in_the_method_unit(tmp_path, ak10):
    plan, result = ak10
    _, rec, _ = _write(tmp_path, plan, result)
    nominal = {c["name"]: c for c in rec.conditions["nominal"]}
    p, t, h = nominal["pressure"], nominal["temperature"], nominal["humidity"]
    assert p["unit"] == "Pa" and p["nominal"] == pytest.approx(to_si(750, "mmHg"))
    assert p["method_unit"] == "mmHg" and p["nominal_in_method_unit"] == pytest.approx(750)
    assert p["tolerance_in_method_unit"] == pytest.approx(30)
    assert t["unit"] == "K" and t["nominal"] == pytest.approx(298.15)
    assert t["nominal_in_method_unit"] == pytest.approx(25) and t["method_unit"] == "degC"
    assert t["tolerance_in_method_unit"] == pytest.approx(t["tolerance"])  # a difference
    assert h["unit"] == "1" and h["nominal_in_method_unit"] == pytest.approx(65)
    assert rec.conditions["actual"]["T_dut_K"]["unit"] == "K"
    measured = {"ambient": {"pressure": {"min": 1e5, "max": 1e5, "mean": 1e5},
                            "temperature": {"min": 296.15, "max": 296.15, "mean": 296.15}}}
    ambient = label_actual(measured, plan.conditions)["ambient"]  # the FMU rig's, as measured
    assert ambient["pressure"]["unit"] == "Pa" and ambient["temperature"]["unit"] == "K"


def test_indices_keep_si_and_say_the_method_unit(tmp_path, ak10):
    plan, result = ak10
    _, _, res = _write(tmp_path, plan, result)
    cal = [e for e in res.estimates if e.target == "cal"]
    assert [e.index_in_method_unit for e in cal] == ["25 degC", "-40 degC", "70 degC"]
    assert all(e.index_unit == "K" for e in cal)
    assert cal[0].index == pytest.approx(298.15)  # the SI value stays
    tc = next(e for e in res.estimates if e.target == "tc")
    assert tc.index is None and tc.index_unit is None


def test_dut_is_as_declared_output_a_list(tmp_path, ak10):
    plan, result = ak10
    _, rec, res = _write(tmp_path, plan, result)
    for dut in (rec.dut, res.dut):
        assert dut["output"] == ["voltage"] and dut["serial"] == "SN-9"
        assert dut["model"] == "AK-10" and dut["kind"] == "accelerometer"


def test_method_identity_and_times_in_both_files(tmp_path, ak10):
    plan, result = ak10
    _, rec, res = _write(tmp_path, plan, result)
    for doc in (rec, res):
        assert doc.method["id"] == "ak10_acceptance" and doc.method["version"] == "1.2.0"
        assert doc.method["sha256"] == plan.method_sha256
        start = datetime.fromisoformat(doc.date_utc["start"])
        end = datetime.fromisoformat(doc.date_utc["end"])
        assert start.timestamp() == pytest.approx(result.start_utc)
        assert end >= start and end.timestamp() == pytest.approx(result.stop_utc)


def test_procedure_files_hashed_beside_the_method(tmp_path, ak10, repo_root):
    plan, result = ak10
    _, rec, _ = _write(tmp_path, plan, result)
    files = {p["path"]: p["sha256"] for p in rec.method["procedure_files"]}
    assert "stdlib_procedures/plans/accel_static.itm" in files
    for path, sha in files.items():
        assert sha == hashlib.sha256((repo_root / path).read_bytes()).hexdigest()


def test_simulated_for_a_driver_run_on_the_virtual_lab(tmp_path, ak10, virtual_rig_path):
    plan, result = ak10
    lab = tmp_path / "lab.toml"
    lab.write_text(virtual_rig_path.read_text() + '\n[resources]   # written by inertest lab '
                   'serve\nvirtual_operator = "tcp://127.0.0.1:1"\n')
    _, rec, res = _write(tmp_path / "a", plan, result, simulated=False, rig_file=lab)
    assert rec.simulated and res.simulated
    real = tmp_path / "real.toml"
    real.write_text(virtual_rig_path.read_text())
    _, rec, res = _write(tmp_path / "b", plan, result, simulated=False, rig_file=real)
    assert not rec.simulated and not res.simulated


def test_results_of_a_killed_run_read_back(tmp_path, ak10):
    plan, result = ak10
    folder, rec, _ = _write(tmp_path, plan, result)
    (folder / "record.json").unlink()
    run = read_run(folder)
    assert not run.final and run.status == "completed"  # killed after its RunStop was journaled
    assert run.results.dut["serial"] == "SN-9"
