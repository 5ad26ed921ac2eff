"""SIGTERM to ``inertest run --path drivers`` mid-run: the same abort as a dry run (teardown,
safe state, a record whose fault names the signal), asserted on the simulators' own state.

The subprocess serves the FMU-backed virtual lab in-process, then runs the real CLI against it
with the soak's handler wrapped to say when the run has entered the soak.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tests.integration.lab_support import SOAK_DRILL_METHOD

# wall-clock timing against time-scaled simulators: run in make test's serial phase
pytestmark = pytest.mark.wallclock

REPO = Path(__file__).resolve().parents[2]
METHOD = SOAK_DRILL_METHOD
SCRIPT = """
import json, sys, tomllib
from pathlib import Path
from inertest_dsl.cli import main
from inertest_dsl.rigfile import load_rig
from rigs.simulators.fmu_bridge import FmuBridge
from rigs.simulators.lab import Lab
from tests.integration.lab_support import THERMAL_RIG


tmp = Path(sys.argv[1])
src = tmp / "lab.toml"
src.write_text(THERMAL_RIG)
rig = load_rig(src)
bridge = FmuBridge.from_rig(rig, seed=2)
devices = tomllib.loads(rig.text)["devices"]

from inertest_dsl import handlers, plan as P
from inertest_dsl.dispatch import register_handler

def soak(ex, s):  # the soak handler, saying when it has been entered
    print("SOAKING", flush=True)
    return handlers.soak(ex, s)

register_handler(P.SoakUntilStable, replay=handlers._track_soak)(soak)
with Lab.from_config(devices, time_scale=40, physics=bridge.physics_for(devices)) as lab:
    bridge.attach(lab.clock)
    bound = tmp / "bound.toml"
    bound.write_text(rig.text + "\\n[resources]\\n" + "".join(
        f'{k} = "{v}"\\n' for k, v in lab.resources.items()))
    rc = main(["run", sys.argv[2], "--rig", str(bound), "--path", "drivers", "--time-scale",
               "40", "--dut", "serial=S1", "--yes", "--quiet", "--out", str(tmp / "runs")])
    state = {"rate": lab.hosts["odg5"].read("rate"), "setpoint": lab.hosts["ch1"].read("setpoint")}
    print("STATE " + json.dumps(state), flush=True)
bridge.close()
sys.exit(rc)
"""


def test_sigterm_mid_driver_run_reaches_the_safe_state_and_records(tmp_path):
    from rigs.fmu.build import build_all

    build_all()
    method = tmp_path / "m.itm"
    method.write_text(METHOD)
    script = tmp_path / "drill.py"
    script.write_text(SCRIPT)
    env = {**os.environ, "PYTHONPATH": str(REPO)}  # the script uses tests.integration.lab_support
    proc = subprocess.Popen([sys.executable, str(script), str(tmp_path), str(method)], cwd=REPO,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # the signal goes once the run is inside the soak (>= 45 s wall at x40): a fixed second
        # after the temperature step could land between the steps on a loaded machine
        line = proc.stdout.readline()
        assert line.strip() == "SOAKING", line + proc.stderr.read()
        proc.send_signal(signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1, stderr
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines()[-1] == "run aborted: RunInterrupted: SIGTERM received"
    state = json.loads(next(ln for ln in stdout.splitlines() if ln.startswith("STATE "))[6:])
    assert abs(state["rate"]) < 1e-6 and state["setpoint"] == pytest.approx(298.15, abs=0.01)
    folder = next(p for p in (tmp_path / "runs").iterdir() if p.is_dir())
    record = json.loads((folder / "record.json").read_text())
    assert record["status"] == "aborted" and "SIGTERM" in record["fault"]
    soak = next(s for s in record["steps"] if s["op"] == "soak")
    assert soak["status"] == "failed"
    assert [s["status"] for s in record["steps"] if s["section"] == "teardown"] == ["done"]
    assert any(t["kind"] == "safe_state" for t in record["transactions"])
