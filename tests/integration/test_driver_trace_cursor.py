"""The driver rig's transaction trace read by cursor: nothing lost, nothing twice, safe order.

The executor asks ``rig.transactions(since=n)`` after every step; the union of the per-step
slices and the ``RunStop`` tail must be exactly the rig's full trace. The safe state must go
exciters, positioners, chambers, whatever order the rig file declares the devices in.
"""

from __future__ import annotations

import math

import pytest

from inertest_dsl import documents as D
from inertest_dsl.executor import Executor, Operator
from tests.integration.lab_support import (IMU_METHOD, IMU_RIG, THERMAL_RIG, plan_for,
                                           virtual_lab, write_rig)

# drivers against the FMU-backed virtual lab at x20-x40 with 0.5-s wall timeouts: run in
# make test's serial phase, where no parallel worker starves the lab
pytestmark = pytest.mark.wallclock


def _key(t: dict) -> tuple:
    return (t["device"], t["t_start"], t["t_end"], t["kind"], t["command"], t["reply"],
            t["attempt"], t["error"])


def test_per_step_slices_and_the_tail_are_the_whole_trace(tmp_path):
    rig = write_rig(tmp_path, IMU_RIG)
    plan = plan_for(IMU_METHOD, rig)
    docs: list = []
    with virtual_lab(rig, 20) as (lab, drv, bridge):
        result = Executor(plan, drv, Operator(), subscribers=[docs.append]).run()
        full = drv.transactions()
        assert drv.transactions(since=len(full)) == []
        assert drv.transactions(since=3) == full[3:]
    assert result.status == "completed", result.fault
    steps = [d for d in docs if isinstance(d, D.StepDone)]
    stop = [d for d in docs if isinstance(d, D.RunStop)]
    assert len(stop) == 1 and len(steps) > 3
    union = [t for s in steps for t in s.transactions] + list(stop[0].transactions)
    assert len(full) > 50 and any("demand:position" in (t["command"] or "") for t in full)
    assert [_key(t) for t in union] == [_key(t) for t in full], "every command and reply, once"
    assert any(s.transactions for s in steps[1:]), "steps carry their own traffic"
    assert any(t["kind"] == "safe_state" for t in stop[0].transactions)
    assert [t["t_start"] for t in full] == sorted(t["t_start"] for t in full)
    assert result.transactions == union


def test_a_trimmed_driver_trace_loses_nothing_already_collected(tmp_path):
    rig = write_rig(tmp_path, IMU_RIG)
    with virtual_lab(rig, 20) as (lab, drv, bridge):
        head = drv.drivers["odg5"]
        head.transport.trace_limit = 5
        for _ in range(4):
            head.angle()
        first = drv.transactions()
        for _ in range(12):  # more than the bounded trace keeps between two reads
            head.angle()
        later = drv.transactions(since=len(first))
        assert drv.transactions()[:len(first)] == first
        assert len(later) == 5, "the 5 the driver still held, none of the earlier ones twice"
        assert all(t["device"] == "odg5" for t in later)


# the chamber and the meter declared before the positioner: the order must come from the kinds
_CHAMBER_FIRST = THERMAL_RIG.replace('name = "two-path thermal"', 'name = "chamber first"')
_HEAD, _REST = _CHAMBER_FIRST.split("[devices.ch1]")
_SITE, _ODG = _HEAD.split("[devices.odg5]")
_CHAMBER_FIRST = _SITE + "[devices.ch1]" + _REST.split("[roles]")[0] + "[devices.odg5]" + _ODG \
    + "[roles]" + _REST.split("[roles]")[1]


def test_safe_state_goes_positioners_then_chambers_then_channels(tmp_path):
    rig = write_rig(tmp_path, _CHAMBER_FIRST)
    assert list(rig.devices)[0] == "ch1", "the fixture declares the chamber first"
    with virtual_lab(rig, 40, timeout=0.5) as (lab, drv, bridge):
        drv.device("head").set_rate(math.radians(10))
        drv.device("chamber").set_temperature(313.15, 5.0 / 60.0)
        drv.safe_state()
        entries = [t for t in drv.transactions() if t["kind"] == "safe_state"]
        assert [t["device"] for t in entries] == ["odg5", "ch1", "dmm1"]
        assert entries[0]["t_end"] <= entries[1]["t_start"] <= entries[1]["t_end"] \
            <= entries[2]["t_start"], "one device after the other"
        assert lab.hosts["ch1"].read("setpoint") == pytest.approx(298.15, abs=0.01)
