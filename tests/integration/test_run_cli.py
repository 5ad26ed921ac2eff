"""`inertest run` / `inertest estimate` end to end through inertest_dsl.cli.main."""

from __future__ import annotations

import json

import numpy as np
import pytest

from inertest_dsl.check import check_file
from inertest_dsl.cli import main
from inertest_dsl.executor import Executor, Operator
from inertest_dsl.records import RecordDoc
from inertest_dsl.rigfile import load_rig

EXAMPLES = ["imu_accel_8pos.itm", "ak10_acceptance.itm", "imu_gyro_rates.itm"]


@pytest.mark.parametrize("method", EXAMPLES)
def test_run_examples_exit_0(repo_root, virtual_rig_path, tmp_path, capsys, method):
    rc = main(["run", str(repo_root / "examples/methods" / method), "--rig", str(virtual_rig_path),
               "--dut", "serial=T-1", "--quiet", "--out", str(tmp_path), "--seed", "4"])
    out = capsys.readouterr()
    assert rc == 0, out.err
    folders = [p for p in tmp_path.iterdir() if p.is_dir()]  # beside catalog.sqlite
    assert len(folders) == 1 and f"run record: {folders[0]}" in out.out
    rec = RecordDoc.model_validate_json((folders[0] / "record.json").read_text())
    assert rec.status == "completed" and rec.seed == 4 and rec.dut["serial"] == "T-1"
    assert rec.truth  # the injected truth is recorded with a simulated run


def test_broken_method_exit_1_and_nothing_run(repo_root, virtual_rig_path, tmp_path, capsys):
    out_dir = tmp_path / "runs"
    rc = main(["run", str(repo_root / "examples/methods/broken.itm"), "--rig", str(virtual_rig_path),
               "--dut", "serial=1", "--quiet", "--out", str(out_dir)])
    err = capsys.readouterr().err
    assert rc == 1
    assert "not run: the method has errors (nothing was sent to the rig)" in err
    assert "error" in err and not out_dir.exists()


def test_missing_dut_serial_exit_2(repo_root, virtual_rig_path, tmp_path, capsys):
    rc = main(["run", str(repo_root / "examples/methods/imu_accel_8pos.itm"), "--rig",
               str(virtual_rig_path), "--quiet", "--out", str(tmp_path)])
    assert rc == 2
    assert "--dut serial=" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


METHOD_8POS = """method "8pos for the CSV"
version 1.0.0
purpose "estimate from a CSV"

dut imu {
  model "BINS-3"
}

rig {
  head : dividing_head(axes: 1, spindle: horizontal)
  imu  : imu
}

sequence {
  acc = imu.accel_triad_8pos(head: head, imu: imu, average: 5 s, settle: 1 s)
}
"""


def test_estimate_from_a_dry_run_csv(virtual_rig_path, tmp_path, capsys):
    from rigs.fmu.build import build_all
    from rigs.fmu.rig import FmuRig

    build_all()
    m = tmp_path / "m.itm"
    m.write_text(METHOD_8POS)
    res = check_file(m, virtual_rig_path)
    rig = FmuRig(load_rig(virtual_rig_path), seed=2)
    try:
        r = Executor(res.plan, rig, Operator()).run()
    finally:
        rig.close()
    assert r.status == "completed", r.fault
    est = r.estimates["acc"]
    chans = [f"accel_{j}" for j in "xyz"]
    lines = ["# readings of a dry run", "mounting,angle [deg]," + ",".join(
        f"{c} [V],{c}_u [mV]" for c in chans) + ",closure"]
    for rd in r.readings:
        row = rd.row
        lines.append(f"{row['mounting']},{float(np.degrees(row['angle']))!r}," + ",".join(
            f"{float(row[c])!r},{float(row[c + '_u']) * 1e3!r}" for c in chans) + f",{row.get('closure', 'no')}")
    csv = tmp_path / "x.csv"
    csv.write_text("\n".join(lines) + "\n")
    g = res.plan.site["gravity"]
    gu = res.plan.site["gravity_u"]
    rc = main(["estimate", "imu.accel_triad_8pos", "--data", str(csv), "--json",
               "--set", f"gravity={g!r} m/s^2", "--set", f"gravity_u={gu!r} m/s^2"])
    out = capsys.readouterr()
    assert rc == 0, out.err
    doc = json.loads(out.out)
    assert doc["procedure"] == "imu.accel_triad_8pos"
    assert set(doc["parameters"]) == set(est.parameters)
    for name, p in est.parameters.items():
        q = doc["parameters"][name]
        assert q["unit"] == p.unit
        assert q["value"] == pytest.approx(p.value, rel=1e-9, abs=1e-15), name
        assert q["u"] == pytest.approx(p.u, rel=1e-6), name


def test_estimate_help_lists_the_columns(capsys):
    rc = main(["estimate", "imu.accel_triad_8pos", "--help"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "CSV columns" in out
    for col in ("accel_x", "accel_x_u", "mounting", "angle", "f_x"):
        assert f"  {col} " in out
    assert "gravity" in out and "outputs:" in out


def test_estimate_bad_unit_one_line_error(tmp_path, capsys):
    csv = tmp_path / "bad.csv"
    csv.write_text("mounting,angle [deg],accel_x [furlong]\nA,0,0.1\n")
    rc = main(["estimate", "imu.accel_triad_8pos", "--data", str(csv)])
    err = capsys.readouterr().err
    assert rc == 1
    assert err.count("\n") == 1 and "unknown unit 'furlong'" in err and err.startswith("error: ")


def test_estimate_unknown_estimator_exit_2(capsys):
    assert main(["estimate", "imu.nope", "--data", "x.csv"]) == 2
    assert "unknown estimator" in capsys.readouterr().err
