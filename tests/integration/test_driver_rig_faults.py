"""Every injected fault ends in the safe state, with the record written and the cause named."""

from __future__ import annotations

import json
import threading

import pytest

from inertest_dsl.executor import Executor, Operator
from inertest_dsl.records import write_run
from tests.integration.lab_support import (IMU_RIG, THERMAL_METHOD, THERMAL_RIG, plan_for,
                                           virtual_lab, write_rig)

# wall-clock timing against time-scaled simulators: run in make test's serial phase
pytestmark = pytest.mark.wallclock

METHOD = """
method "fault drill"
version 1.0.0
purpose "a fault in the middle of a static series"
dut imu { model "BINS-3" serial required }
rig { head : dividing_head(axes: 1)  imu : imu }
sequence {
  for a in [0 deg, 90 deg, 180 deg, 270 deg, 0 deg, 90 deg, 180 deg, 270 deg] {
    head.move a
    wait 1 s
    record imu.accel for 4 s as position(mounting: "A", angle: a)
    wait 5 s
  }
}
teardown { head.move 0 deg }
"""


def _run_with_fault(tmp_path, inject, *, rig_text=IMU_RIG, method=METHOD, scale=40.0,
                    after=0.4, timeout=2.0):
    rig = write_rig(tmp_path, rig_text)
    plan = plan_for(method, rig)
    with virtual_lab(rig, scale, timeout=timeout) as (lab, drv, bridge):
        timer = threading.Timer(after, inject, args=(lab,))
        timer.start()
        try:
            result = Executor(plan, drv, Operator()).run()
        finally:
            timer.cancel()
            timer.join()
        trace = drv.transactions()
        folder = write_run(result, tmp_path / "runs", simulated=False, dut={"serial": "F1"},
                           transactions=trace)
        state = {dev: bridge.rig.positioners[dev].rate() for dev in bridge.rig.positioners}
    record = json.loads((folder / "record.json").read_text())
    return result, record, trace, state


def _assert_safe(result, record, cause: str):
    assert result.status == "aborted"
    assert cause in result.fault
    assert record["status"] == "aborted" and cause in record["fault"]
    assert record["transactions"], "every command and reply is recorded"


def test_interlock_trip_stops_and_records(tmp_path):
    result, record, trace, rates = _run_with_fault(
        tmp_path, lambda lab: lab.faults("odg5").trip_interlock())
    _assert_safe(result, record, "InterlockError")
    assert all(abs(r) < 1e-9 for r in rates.values())
    assert any("shutdown" in (t["command"] or "") or "interlock" in (t["command"] or "")
               or "mode" in (t["command"] or "") for t in trace[-20:])


def test_dropped_connection_aborts_after_retries(tmp_path):
    result, record, trace, _ = _run_with_fault(tmp_path, lambda lab: lab.faults("odg5").drop(None),
                                               timeout=0.3)
    _assert_safe(result, record, "CommunicationError")
    assert any(t["attempt"] > 0 for t in trace), "retries are logged"


def test_garbage_replies_abort(tmp_path):
    result, record, _, _ = _run_with_fault(tmp_path, lambda lab: lab.faults("odg5").garbage(None))
    _assert_safe(result, record, "CommunicationError")


def test_device_error_queue_aborts(tmp_path):
    result, record, _, _ = _run_with_fault(
        tmp_path, lambda lab: lab.faults("odg5").device_error("fault"))
    _assert_safe(result, record, "DeviceFault")


def test_imu_stream_garbage_aborts(tmp_path):
    result, record, _, _ = _run_with_fault(tmp_path, lambda lab: lab.faults("imu1").garbage(None))
    _assert_safe(result, record, "CommunicationError")


def test_transient_delay_is_retried_and_the_run_completes(tmp_path):
    result, record, trace, _ = _run_with_fault(
        tmp_path, lambda lab: lab.faults("odg5").delay(0.05, 2))
    assert result.status == "completed", result.fault
    assert record["status"] == "completed"
    assert len(result.readings) == 8


@pytest.mark.slow
def test_chamber_drift_after_soak_aborts_to_standby(tmp_path):
    rig = write_rig(tmp_path, THERMAL_RIG)
    plan = plan_for(THERMAL_METHOD, rig)
    with virtual_lab(rig, 100.0) as (lab, drv, bridge):
        guard = drv.guard_temperature

        def soaked_then_drift(role, target, band):  # the fault starts right after the 1st soak
            guard(role, target, band)
            lab.faults("ch1").drift("air_temperature", 0.05)  # K per simulated second

        drv.guard_temperature = soaked_then_drift
        result = Executor(plan, drv, Operator()).run()
        trace = drv.transactions()
        folder = write_run(result, tmp_path / "runs", simulated=False, dut={"serial": "F1"},
                           transactions=trace)
    record = json.loads((folder / "record.json").read_text())
    _assert_safe(result, record, "drifted out of")
    # the last chamber command is the standby setpoint (25 degC)
    sets = [t for t in trace if t["device"] == "ch1" and "SETP" in (t["command"] or "").upper()]
    assert sets and "25" in sets[-1]["command"]
