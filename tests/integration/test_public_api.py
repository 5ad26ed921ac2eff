"""The public API of ``inertest_dsl``: lazy, and the same run path as the CLI."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import inertest_dsl as it
from inertest_dsl.errors import ConfigError, MethodCheckError


def test_import_is_cheap_and_lazy():
    code = ("import sys, inertest_dsl as it; "
            "assert not [m for m in sys.modules if m.startswith('inertest_dsl.')], sys.modules; "
            "it.run_method; assert 'inertest_dsl.api' in sys.modules; "
            "assert 'rigs' not in sys.modules and 'stdlib_procedures' not in sys.modules")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_check_run_read_estimate(repo_root, virtual_rig_path, tmp_path):
    method = repo_root / "examples/methods/imu_accel_8pos.itm"
    res = it.check_file(method, virtual_rig_path)
    assert res.ok and res.plan is not None
    kinds = []
    run = it.run_method(method, virtual_rig_path, dut={"serial": "API-1"}, out=tmp_path,
                        seed=5, callbacks=(lambda d: kinds.append(d.kind),))
    assert run.status == "completed" and run.outcome == "PASS"
    assert kinds[0] == "run_start" and kinds[-1] == "run_stop"
    rec = it.read_run(run.folder)
    assert rec.status == "completed" and rec.record.seed == 5 and rec.record.dut["serial"] == "API-1"
    assert [e.target for e in rec.results.estimates] == ["acc"]
    # the estimator on the run's own rows: as rows, and as a dict of numpy columns
    rows = [rd.row for rd in run.readings]
    g = res.plan.site["gravity"]
    est = it.estimate("imu.accel_triad_8pos", rows, gravity=g)
    cols = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    est2 = it.estimate("imu.accel_triad_8pos", cols, gravity=g)
    ref = run.estimates["acc"]
    for name, p in ref.parameters.items():
        assert est.parameters[name].value == pytest.approx(p.value, rel=1e-9, abs=1e-15)
        assert est2.parameters[name].value == pytest.approx(p.value, rel=1e-9, abs=1e-15)


def test_errors_before_anything_runs(repo_root, virtual_rig_path, tmp_path):
    with pytest.raises(MethodCheckError, match="not run: the method has errors"):
        it.run_method(repo_root / "examples/methods/broken.itm", virtual_rig_path,
                      dut={"serial": "1"})
    with pytest.raises(it.UsageError, match="requires DUT field"):
        it.run_method(repo_root / "examples/methods/imu_accel_8pos.itm", virtual_rig_path,
                      dut={})
    with pytest.raises(ConfigError, match="unknown estimator 'imu.nope'"):
        it.estimate("imu.nope", [])
    with pytest.raises(ConfigError, match="no parameter 'bogus'"):
        it.estimate("imu.accel_triad_8pos", [], bogus=1)
    with pytest.raises(ConfigError, match="not a run folder"):
        it.read_run(tmp_path)


def test_a_record_that_cannot_be_written_is_an_error_not_a_pass(repo_root, virtual_rig_path,
                                                                 tmp_path, capsys, monkeypatch):
    from inertest_dsl import records
    from inertest_dsl.cli import main

    def full(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(records, "write_files", full)
    rc = main(["run", str(repo_root / "examples/methods/imu_accel_8pos.itm"), "--rig",
               str(virtual_rig_path), "--dut", "serial=1", "--quiet", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 1
    assert err.startswith("error: the run record was not written") and "No space left" in err
    assert err.count("\n") == 1
    folder = next(p for p in tmp_path.iterdir() if p.is_dir())
    assert (folder / "journal.jsonl").is_file()  # the journal still has the whole run


def test_a_bare_exception_opening_the_rig_is_one_line(repo_root, virtual_rig_path, tmp_path,
                                                      capsys, monkeypatch):
    from inertest_dsl import rigopen
    from inertest_dsl.cli import main

    def refused(*a, **k):
        raise Exception("could not connect: [Errno 111] Connection refused")

    monkeypatch.setattr(rigopen, "open_rig", refused)
    rc = main(["run", str(repo_root / "examples/methods/imu_accel_8pos.itm"), "--rig",
               str(virtual_rig_path), "--dut", "serial=1", "--quiet", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 1 and err == ("error: the rig could not be opened: Exception: could not "
                               "connect: [Errno 111] Connection refused\n")
