"""A dry-run record carries the simulated conditions and the equipment (REC-10, 15, 16)."""

from __future__ import annotations

import json
from pathlib import Path

from inertest_dsl.cli import main
from inertest_dsl.records import RecordDoc

REPO = Path(__file__).resolve().parents[2]


def test_dry_run_record_has_conditions_and_equipment(tmp_path):
    rc = main(["run", str(REPO / "examples/methods/imu_accel_8pos.itm"), "--rig",
               str(REPO / "examples/rigs/virtual.toml"), "--dut", "serial=R1", "--quiet",
               "--out", str(tmp_path)])
    assert rc == 0
    folder = next(p for p in tmp_path.iterdir() if p.is_dir())
    record = RecordDoc.model_validate_json((folder / "record.json").read_text())
    assert record.simulated and record.dut["serial"] == "R1"
    ambient = record.conditions["actual"]["ambient"]
    assert set(ambient) == {"temperature", "pressure", "humidity"}
    assert all(a["within"] for a in ambient.values())
    assert {c["name"] for c in record.conditions["nominal"]} == {"temperature", "pressure",
                                                                "humidity"}
    models = {e["model"] for e in record.equipment}
    assert {"positioner", "imu_triads"} <= models
    assert all(len(e["fmu_sha256"]) == 64 for e in record.equipment)
    results = json.loads((folder / "results.json").read_text())
    assert results["outcome"] == "PASS"
