"""Safe-state drills on the driver rig: one device failing, or the whole lab stalled.

Every device's safe state must be attempted whatever an earlier one raised (pyvisa-py raises a
bare ``Exception``), every failure must be in the transaction trace, and one ``RigError`` must
summarise them. Safety is asserted on the simulators' own state.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time

import pytest

from inertest_dsl.errors import RigError
from inertest_dsl.rigfile import load_rig
from rigs.drivers.rig import DriverRig
from tests.integration.lab_support import SOAK_DRILL_METHOD, THERMAL_RIG, virtual_lab, write_rig

# wall-clock timing against time-scaled simulators: run in make test's serial phase
pytestmark = pytest.mark.wallclock

SCALE = 40.0
BARE = "could not connect: [Errno 111] Connection refused"


def _busy(drv: DriverRig) -> None:
    """Head turning, chamber driving towards 40 degC: nothing is safe yet."""
    drv.device("head").set_rate(math.radians(10))
    drv.device("chamber").set_temperature(313.15, 5.0 / 60.0)


def _entries(drv: DriverRig) -> dict[str, dict]:
    return {t["device"]: t for t in drv.transactions() if t["kind"] == "safe_state"}


def _bare(*_a, **_k):
    raise Exception(BARE)  # exactly what pyvisa-py raises when a reconnect fails


def test_a_bare_exception_in_one_device_leaves_the_others_safe(tmp_path, monkeypatch):
    rig = write_rig(tmp_path, THERMAL_RIG)
    with virtual_lab(rig, SCALE, timeout=0.5) as (lab, drv, bridge):
        _busy(drv)
        head = drv.drivers["odg5"]
        monkeypatch.setattr(head.transport, "_once", _bare)   # the table's link is gone
        with pytest.raises(RigError) as exc:
            drv.safe_state()
        msg = str(exc.value)
        assert msg.startswith("safe state incomplete: odg5:") and BARE in msg
        assert "ch1" not in msg and "dmm1" not in msg
        assert exc.value.status == "incomplete"
        entries = _entries(drv)
        assert set(entries) == {"odg5", "ch1", "dmm1"}, "every device was attempted"
        assert entries["odg5"]["reply"] == "failed" and BARE in entries["odg5"]["error"]
        assert entries["ch1"]["reply"] == "safe" and entries["ch1"]["error"] is None
        assert any(t["device"] == "odg5" and t["error"] and BARE in t["error"]
                   for t in drv.transactions() if t["kind"] != "safe_state"), \
            "the failed I/O itself is in the trace"
        # the chamber reached standby on the simulator, although the table came first
        assert lab.hosts["ch1"].read("setpoint") == pytest.approx(298.15, abs=0.01)


def test_a_driver_whose_safe_state_raises_does_not_stop_the_rest(tmp_path, monkeypatch):
    rig = write_rig(tmp_path, THERMAL_RIG)
    with virtual_lab(rig, SCALE, timeout=0.5) as (lab, drv, bridge):
        _busy(drv)
        ch = drv.drivers["ch1"]
        monkeypatch.setattr(ch, "set_temperature", _bare)
        monkeypatch.setattr(ch, "safe_state", _bare)
        with pytest.raises(RigError, match=r"ch1: standby setpoint: Exception: could not"):
            drv.safe_state()
        assert set(_entries(drv)) == {"odg5", "ch1", "dmm1"}
        assert abs(lab.hosts["odg5"].read("rate")) < 1e-6, "the table is at rest"
        monkeypatch.undo()
        drv.safe_state()  # idempotent: once the link is back, it completes without error
        assert lab.hosts["ch1"].read("setpoint") == pytest.approx(298.15, abs=0.01)


def _lab_process(tmp_path):
    src = write_rig(tmp_path, THERMAL_RIG)
    bound = tmp_path / "bound.toml"
    proc = subprocess.Popen([sys.executable, "-m", "inertest_dsl.cli", "lab", "serve", src.path,
                             "--time-scale", str(SCALE), "--write-rig", str(bound),
                             "--for", "300"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, cwd=os.getcwd())
    deadline = time.monotonic() + 60
    for line in proc.stdout:  # type: ignore[union-attr]
        if "rig file bound" in line:
            break
        if time.monotonic() > deadline:
            break
    assert bound.exists(), "the lab did not start"
    return proc, load_rig(bound)


def test_safe_state_with_the_lab_stalled_past_the_timeout(tmp_path):
    proc, rig = _lab_process(tmp_path)
    drv = None
    try:
        drv = DriverRig(rig, resources=rig.resources, time_scale=SCALE,
                        driver_options={d: {"timeout": 0.3} for d in rig.devices})
        _busy(drv)
        os.kill(proc.pid, signal.SIGSTOP)            # the lab freezes: nothing answers
        try:
            with pytest.raises(RigError) as exc:
                drv.safe_state()
        finally:
            os.kill(proc.pid, signal.SIGCONT)
        msg = str(exc.value)
        for dev in ("odg5", "ch1", "dmm1"):
            assert f"{dev}: " in msg or dev == "dmm1", msg     # the DMM has nothing to make safe
        entries = _entries(drv)
        assert set(entries) == {"odg5", "ch1", "dmm1"}
        assert entries["odg5"]["reply"] == entries["ch1"]["reply"] == "failed"
        # the lab is back: once it has worked off the requests queued while it was frozen (the
        # machine may be loaded, so patient timeouts now), the safe state completes
        for d in drv.drivers.values():
            d.transport.timeout = 3.0
            d.transport.reset()
        for attempt in range(3):
            try:
                drv.safe_state()
                break
            except RigError:
                if attempt == 2:
                    raise
                time.sleep(1.0)
        head = drv.drivers["odg5"]
        assert abs(head.rate()) < math.radians(0.01)
        assert head.interlocks_closed() is False
        assert drv.drivers["ch1"].air_temperature() < 313.15
    finally:
        if drv is not None:
            drv.close()
        proc.terminate()
        proc.wait(timeout=20)




def _kill_in_the_soak(proc, runs, stop, limit: float = 120.0) -> None:
    """SIGKILL ``proc`` once a run's journal under ``runs`` has two sequence steps done."""
    import json

    deadline = time.monotonic() + limit
    while not stop.wait(0.05) and time.monotonic() < deadline:
        for journal in runs.glob("*/journal.jsonl"):
            done = 0
            for line in journal.read_text().splitlines():
                try:
                    d = json.loads(line)
                except ValueError:  # the line being written
                    continue
                done += d.get("kind") == "step_done" and d.get("section") == "sequence"
            if done >= 2:
                os.kill(proc.pid, signal.SIGKILL)
                return
    if not stop.is_set():
        os.kill(proc.pid, signal.SIGKILL)  # never reached the soak: the asserts will say so


def test_lab_killed_mid_run_ends_in_a_record_with_the_fault(tmp_path, capsys):
    """SIGKILL of the whole lab mid-soak: one-line error, exit 1, a record naming the fault, and
    every device's safe state attempted and recorded (nothing answers, so each one failed)."""
    import json
    import threading

    from inertest_dsl.cli import main

    proc, rig = _lab_process(tmp_path)
    method = tmp_path / "m.itm"
    method.write_text(SOAK_DRILL_METHOD, encoding="utf-8")
    # the lab dies once the run is in the soak (its journal has the move and the setpoint
    # done), not after a fixed delay: on a loaded machine, checking and connecting alone took
    # longer than the 3 s the drill used to wait, and the kill hit the startup instead
    stop = threading.Event()
    killer = threading.Thread(target=_kill_in_the_soak, args=(proc, tmp_path / "runs", stop))
    killer.start()
    try:
        rc = main(["run", str(method), "--rig", rig.path, "--path", "drivers", "--time-scale",
                   str(SCALE), "--dut", "serial=K1", "--yes", "--quiet",
                   "--out", str(tmp_path / "runs")])
    finally:
        stop.set()
        killer.join()
        proc.kill()
        proc.wait(timeout=20)
    err = capsys.readouterr().err
    assert rc == 1, err
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1].startswith("run aborted: ")
    folder = next(p for p in (tmp_path / "runs").iterdir() if p.is_dir())
    record = json.loads((folder / "record.json").read_text())
    assert record["status"] in ("aborted", "failed") and record["fault"]
    assert "safe state" in record["fault"]
    safe = {t["device"]: t for t in record["transactions"] if t["kind"] == "safe_state"}
    assert {"odg5", "ch1"} <= set(safe), safe
    assert safe["odg5"]["reply"] == safe["ch1"]["reply"] == "failed"
