"""`inertest lab serve` in a subprocess, and `inertest run --path drivers` against it."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.integration.lab_support import IMU_RIG

# wall seconds after which a lab whose test died stops by itself; a test never waits for it:
# it terminates the lab as soon as its run has ended
ORPHAN_GUARD = 900
STARTUP = 120  # s: at most this long for the lab to bind its ports (FMU builds under load)

METHOD = """
method "lab smoke test"
version 1.0.0
purpose "a short static series through the real drivers"
unattended allowed
dut imu { model "BINS-3" serial required }
rig { head : dividing_head(axes: 1)  imu : imu }
sequence {
  for a in [0 deg, 90 deg] {
    head.move a
    record imu.accel for 2 s as position(angle: a)
  }
}
teardown { head.move 0 deg }
"""


@pytest.mark.wallclock  # a x20 lab in another process: in the serial phase, as the lab tests
def test_lab_serve_and_run_through_drivers(tmp_path):
    rig = tmp_path / "lab.toml"
    rig.write_text(IMU_RIG, encoding="utf-8")
    bound = tmp_path / "bound.toml"
    method = tmp_path / "smoke.itm"
    method.write_text(METHOD, encoding="utf-8")
    # the lab lives until the run has ended (terminated below); --for only bounds an orphan
    cmd = [sys.executable, "-m", "inertest_dsl.cli", "lab", "serve", str(rig), "--fmu",
           "--time-scale", "20", "--for", str(ORPHAN_GUARD), "--write-rig", str(bound)]
    server = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        lines = []
        t0 = time.monotonic()
        while not bound.exists() and time.monotonic() - t0 < STARTUP:
            line = server.stdout.readline()
            if line:
                lines.append(line)
            elif server.poll() is not None:
                break
        assert bound.exists(), "".join(lines)
        ports = [int(ln.split("::")[2]) for ln in lines if "TCPIP::" in ln]
        assert ports and all(ln.split()[0] in ("odg5", "imu1") for ln in lines[:2])
        run = subprocess.run([sys.executable, "-m", "inertest_dsl.cli", "run", str(method),
                              "--rig", str(bound), "--path", "drivers", "--time-scale", "20",
                              "--dut", "serial=S1", "--yes", "--quiet", "--out",
                              str(tmp_path / "runs")], capture_output=True, text=True,
                             timeout=120)
        assert run.returncode == 0, run.stdout + run.stderr
        folder = next(p for p in (tmp_path / "runs").iterdir() if p.is_dir())
        record = json.loads((folder / "record.json").read_text())
        assert record["simulated"] is True  # drivers, but against the virtual lab (issue 7.17)
        assert record["transactions"]
        assert any(p["answer"].startswith("yes") for p in record["prompts"]) or not record["prompts"]
    finally:
        server.terminate()
        server.wait(timeout=10)
    assert server.returncode is not None  # the lab process is gone, and its ports with it


def test_yes_refused_without_unattended(tmp_path):
    rig = tmp_path / "lab.toml"
    rig.write_text(IMU_RIG, encoding="utf-8")
    method = tmp_path / "m.itm"
    method.write_text(METHOD.replace("unattended allowed\n", ""), encoding="utf-8")
    run = subprocess.run([sys.executable, "-m", "inertest_dsl.cli", "run", str(method), "--rig",
                          str(rig), "--path", "drivers", "--dut", "serial=1", "--yes"],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    assert "unattended allowed" in run.stderr


@pytest.mark.wallclock  # a x40 lab in another process: in the serial phase
def test_virtual_lab_remounts_reach_the_model(tmp_path):
    """Through `lab serve --fmu` in another process, the operator's remounts move the model."""
    repo = Path(__file__).resolve().parents[2]
    bound = tmp_path / "bound.toml"
    server = subprocess.Popen([sys.executable, "-m", "inertest_dsl.cli", "lab", "serve",
                               str(repo / "examples/rigs/virtual-lab.toml"), "--fmu",
                               "--time-scale", "40", "--for", str(ORPHAN_GUARD),
                               "--write-rig", str(bound)],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        t0 = time.monotonic()
        while not bound.exists() and time.monotonic() - t0 < STARTUP and server.poll() is None:
            server.stdout.readline()
        assert bound.exists()
        run = subprocess.run([sys.executable, "-m", "inertest_dsl.cli", "run",
                              str(repo / "examples/methods/imu_accel_8pos.itm"), "--rig",
                              str(bound), "--path", "drivers", "--time-scale", "40", "--dut",
                              "serial=S2", "--quiet", "--out", str(tmp_path / "runs")],
                             input="y\n" * 10, capture_output=True, text=True, timeout=180)
        assert run.returncode == 0, run.stdout + run.stderr
        folder = next(p for p in (tmp_path / "runs").iterdir() if p.is_dir())
        results = json.loads((folder / "results.json").read_text())
        params = {p["name"]: p for p in results["estimates"][0]["parameters"]}
        truth = {"scale_factor_x": 0.10211, "scale_factor_y": 0.10187, "scale_factor_z": 0.10203,
                 "bias_x": 0.0052, "bias_y": -0.0031, "bias_z": 0.0078}
        for name, value in truth.items():
            assert abs(params[name]["value"] - value) < 4 * params[name]["u"], name
    finally:
        server.terminate()
        server.wait(timeout=10)
