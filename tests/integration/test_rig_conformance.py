"""Rig conformance: FakeRig, FmuRig and DriverRig (on the loopback lab) keep one boundary.

Every rig is opened through its ``inertest.rigs`` factory from the same rig file: a two-axis
table, a climatic chamber and a voltmeter. What the executor calls must work the same on each.
"""

from __future__ import annotations

import contextlib
import math
import tomllib

import numpy as np
import pytest

from inertest_dsl.errors import CapabilityError
from inertest_dsl.rig import (Acquirer, Ambient, ConditionGuard, Mount, RateAxis, Rig,
                              RotaryAxis, RunRecordSource, SampleBlock, Settling,
                              ThermalChamber, predicate)
from inertest_dsl.rigopen import open_rig
from rigs.simulators.fmu_bridge import FmuBridge
from rigs.simulators.lab import Lab
from tests.integration.lab_support import REPO, servers_closed, write_rig

RIG = f"""
name = "conformance"
[site]
latitude = "50.45 deg"
gravity = "9.8107 m/s^2"

[devices.table]
kind = "table_2axis"
axes = 2
fmu = "positioner"
driver = {{ transport = "scpi", dialect = "acutrol", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
[devices.table.envelope]
angle = ["-720 deg", "720 deg"]
rate = "30 deg/s"
accel = "60 deg/s^2"

[devices.ch1]
kind = "climatic_chamber"
fmu = "climatic_chamber"
driver = {{ transport = "ascii", dialect = "thermotron", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
safe_temperature = "25 degC"
[devices.ch1.envelope]
temperature = ["-70 degC", "100 degC"]
ramp = "5 K/min"

[devices.dmm1]
kind = "accelerometer"
fmu = "accel_single_axis"
truth = "{REPO}/rigs/truth/ak10_nominal.toml"
driver = {{ transport = "scpi", dialect = "keysight-344xx", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
channels = ["u"]

[roles]
head = "table"
chamber = "ch1"
meter = "dmm1.u"
"""

SCALE = 20.0
TOL = math.radians(0.01)


@contextlib.contextmanager
def _driver_rig(tmp_path):
    """The lab's FMU-backed simulators, and the drivers rig opened on them by its factory."""
    rf = write_rig(tmp_path, RIG)
    bridge = FmuBridge.from_rig(rf, seed=3)
    devices = tomllib.loads(rf.text)["devices"]
    try:
        with Lab.from_config(devices, time_scale=SCALE,
                             physics=bridge.physics_for(devices)) as lab:
            bridge.attach(lab.clock)
            bound = RIG + "\n[resources]\n" + "".join(
                f'{k} = "{v}"\n' for k, v in lab.resources.items())
            rig = open_rig(write_rig(tmp_path, bound, "bound.toml"), "drivers",
                           time_scale=SCALE, on_mount=bridge.mount)
            try:
                yield rig, lab
            finally:
                rig.close()
        assert servers_closed(lab)
    finally:
        bridge.close()


@pytest.fixture(params=["fake", "fmu", "drivers"])
def rig(request, tmp_path):
    if request.param == "drivers":
        with _driver_rig(tmp_path) as (r, lab):
            r.lab = lab
            yield r
        return
    r = open_rig(write_rig(tmp_path, RIG), request.param, seed=3)
    try:
        yield r
    finally:
        r.close()


def _released(rig) -> bool:
    if hasattr(rig, "instances"):                       # FmuRig: every FMU terminated
        return rig.instances == []
    if hasattr(rig, "drivers"):                         # DriverRig: every link closed
        return all(getattr(getattr(d, "transport", None), "_res", None) is None
                   and getattr(d, "_sock", None) is None for d in rig.drivers.values())
    return rig.closed >= 1                              # FakeRig counts its closes


def test_the_rig_and_its_devices_satisfy_the_protocols(rig):
    for proto in (Rig, Mount, Ambient, ConditionGuard, RunRecordSource):
        assert isinstance(rig, proto), proto.__name__
    head, chamber, meter = rig.device("head"), rig.device("chamber"), rig.device("meter")
    for proto in (RotaryAxis, RateAxis, Settling):
        assert isinstance(head, proto), proto.__name__
    assert isinstance(chamber, ThermalChamber) and isinstance(meter, Acquirer)
    assert not isinstance(chamber, RotaryAxis) and not isinstance(meter, ThermalChamber)
    assert not isinstance(meter, RateAxis)


def test_record_data(rig):
    assert isinstance(rig.simulated, bool) and isinstance(rig.truth, dict)
    if rig.simulated and not hasattr(rig, "drivers") and hasattr(rig, "instances"):
        assert "dmm1" in rig.truth, "the FMU rig reports the injected model values"
    equipment = rig.equipment()
    assert {e["device"] for e in equipment} >= {"table", "ch1", "dmm1"}
    amb = rig.ambient()
    assert all(isinstance(v, float) for v in amb.values())
    assert isinstance(rig.transactions(), list)


def test_axis_argument_addresses_one_axis(rig):
    head = rig.device("head")
    head.move_to(math.radians(30), axis=1)
    assert abs(head.angle(1) - math.radians(30)) < TOL
    assert abs(head.angle(0)) < TOL, "axis 0 did not move"
    head.move_to(math.radians(-10), math.radians(20), axis=0)
    assert abs(head.angle(0) + math.radians(10)) < TOL
    assert abs(head.angle(1) - math.radians(30)) < TOL
    assert predicate(head, "settled", "head")()
    if hasattr(rig, "drivers"):       # the commands really went to axis 2 of the controller
        sent = [t["command"] for t in rig.transactions() if t["device"] == "table"]
        assert any(c.startswith(":demand:position 2,") for c in sent)
        hosts = rig.lab.axis_hosts["table"]
        assert abs(hosts[1].read("angle") - math.radians(30)) < TOL


def test_rate_and_stop_per_axis(rig):
    head = rig.device("head")
    head.set_rate(math.radians(10), axis=0)
    head.set_rate(math.radians(-5), axis=1)
    assert abs(head.rate(0) - math.radians(10)) < math.radians(0.05)
    assert abs(head.rate(1) + math.radians(5)) < math.radians(0.05)
    head.stop(1)
    rig.clock.wait(2.0)
    assert abs(head.rate(1)) < math.radians(0.01)
    assert abs(head.rate(0) - math.radians(10)) < math.radians(0.05), "axis 0 still turns"
    head.stop()
    rig.clock.wait(2.0)
    assert abs(head.rate(0)) < math.radians(0.01)


def test_an_axis_the_device_lacks_is_refused(rig):
    head = rig.device("head")
    with pytest.raises(CapabilityError, match="no axis 2"):
        head.move_to(0.1, axis=2)


def test_clock_advances(rig):
    t0 = rig.clock.now()
    rig.clock.wait(3.0)
    dt = rig.clock.now() - t0
    assert 3.0 <= dt < 3.0 + (1.5 if hasattr(rig, "drivers") else 1e-6)


def test_acquire_has_the_context_of_both_axes(rig):
    rig.device("head").move_to(math.radians(90), axis=1)
    rig.mount("head", np.eye(3))
    block = rig.device("meter").acquire(1.0)
    assert isinstance(block, SampleBlock) and list(block.channels) == ["u"]
    n = len(block.t)
    assert n >= 1 and np.all(np.diff(block.t) > 0)
    for k in (0, 1):
        assert len(block.context[f"angle:table:{k}"]) == n
    assert abs(block.context["angle:table:1"].mean() - math.radians(90)) < TOL


def test_chamber_and_guard(rig):
    ch = rig.device("chamber")
    ch.set_temperature(303.15, 5.0 / 60.0)
    rig.clock.wait(5.0)
    T = ch.air_temperature()
    assert 250.0 < T < 350.0
    out = ch.out_temperature()
    assert out is None or 250.0 < out < 350.0
    rig.guard_temperature("chamber", 303.15, 50.0)


def test_safe_state_is_idempotent_and_close_releases(rig):
    head = rig.device("head")
    head.set_rate(math.radians(10), axis=0)
    head.set_rate(math.radians(10), axis=1)
    rig.safe_state()
    rig.safe_state()  # after it, a driver rig's monitor rightly sees open interlocks: no waits
    assert abs(head.rate(0)) < math.radians(0.01) and abs(head.rate(1)) < math.radians(0.01)
    if hasattr(rig, "lab"):           # the simulators' own state, not the driver's belief
        for host in rig.lab.axis_hosts["table"]:
            assert abs(host.read("rate")) < 1e-6
    rig.close()
    rig.close()
    assert _released(rig)
