"""SIGTERM, SIGHUP and SIGINT to ``inertest run`` mid-run abort it like Ctrl-C: teardown, safe
state, a record with status aborted whose fault names the signal, a one-line message, exit 1.

The run is the real CLI path in a subprocess; a probe subscriber (added around
``api.run_method``) prints a line once the third step is done, so the signal lands mid-run.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
METHOD = """method "signal drill"
version 1.0.0
purpose "a long dry run to be signalled"
dut imu { model "BINS-3" serial required }
rig { head : dividing_head(axes: 1, spindle: horizontal)  imu : imu }
setup { mount dut on head: z along spindle, y along zero_mark }
sequence {
  for k in 1 to 400 {
    head.move 90 deg
    record imu for 60 s as position(angle: 90 deg)
    head.move 0 deg
    record imu for 60 s as position(angle: 0 deg)
  }
}
teardown { head.move 0 deg }
"""
PROBE = """
import sys
import inertest_dsl.api as api
from inertest_dsl.cli import main

run_method = api.run_method

def probe(doc):
    if doc.kind == "step_done" and doc.n == 3:
        print("MID-RUN", flush=True)

def with_probe(*a, callbacks=(), **kw):
    return run_method(*a, callbacks=(*callbacks, probe), **kw)

api.run_method = with_probe
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_signal_mid_run_aborts_with_teardown_safe_state_and_record(tmp_path, sig):
    from rigs.fmu.build import build_all

    build_all()
    method = tmp_path / "m.itm"
    method.write_text(METHOD)
    probe = tmp_path / "probe.py"
    probe.write_text(PROBE)
    out = tmp_path / "runs"
    proc = subprocess.Popen([sys.executable, str(probe), "run", str(method), "--rig",
                             str(REPO / "examples/rigs/virtual.toml"), "--dut", "serial=S1",
                             "--quiet", "--out", str(out)], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert line.strip() == "MID-RUN", line + proc.stderr.read()
        proc.send_signal(sig)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    name = signal.Signals(sig).name
    assert proc.returncode == 1, stderr
    assert "Traceback" not in stderr
    assert stderr.strip().splitlines() == [f"run aborted: RunInterrupted: {name} received"]
    folder = next(p for p in out.iterdir() if p.is_dir())
    record = json.loads((folder / "record.json").read_text())
    assert record["status"] == "aborted" and name in record["fault"]
    steps = record["steps"]
    assert steps[-1]["section"] == "teardown" and steps[-1]["status"] == "done"
    failed = [s for s in steps if s["status"] == "failed"]
    assert len(failed) <= 1 and len([s for s in steps if s["section"] == "sequence"]) < 20
    results = json.loads((folder / "results.json").read_text())
    assert results["status"] == "aborted"
