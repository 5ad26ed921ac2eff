"""Real-hardware run: skipped unless INERTEST_HARDWARE is set (and INERTEST_RIG names the rig).

On the lab bench: ``INERTEST_HARDWARE=1 INERTEST_RIG=rigs/lab-b.toml INERTEST_METHOD=m.itm
.venv/bin/python -m pytest tests/hardware``. The method runs through the real drivers with an
operator at the console; the run record must be complete.
"""

from __future__ import annotations

import json
import os

import pytest

require_hardware = pytest.mark.skipif("INERTEST_HARDWARE" not in os.environ,
                                      reason="needs the real rig; set INERTEST_HARDWARE=1 on the "
                                             "lab bench")


@require_hardware
def test_method_on_the_real_rig(tmp_path):
    from inertest_dsl.cli import main

    rig = os.environ["INERTEST_RIG"]
    method = os.environ["INERTEST_METHOD"]
    rc = main(["run", method, "--rig", rig, "--path", "drivers", "--out", str(tmp_path),
               "--dut", f"serial={os.environ.get('INERTEST_SERIAL', 'bench')}"])
    assert rc == 0
    folder = next(p for p in tmp_path.iterdir() if p.is_dir())
    record = json.loads((folder / "record.json").read_text())
    assert record["simulated"] is False and record["transactions"]
