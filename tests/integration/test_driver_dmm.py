"""Keysight 344xx timed capture against the SCPI simulator (pyvisa-py client)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl.errors import CapabilityError, CommunicationError, DeviceFault
from inertest_dsl.rig import Acquirer
from rigs.simulators import Lab
from rigs.simulators.physics import dmm_physics
from rigs.simulators.testing import port_is_closed

# wall-clock timing against time-scaled simulators (0.3-s wall timeouts on a x50 timed
# capture): run in make test's serial phase, where no parallel worker starves the lab
pytestmark = pytest.mark.wallclock

SCALE = 50.0


def signal(t: float) -> float:
    return 0.5 + 0.1 * math.sin(2 * math.pi * 0.5 * t)


@pytest.fixture
def lab():
    devices = {"dmm": {"kind": "daq", "driver": {"transport": "scpi", "resource": "TCPIP::10.0.0.7::5025::SOCKET",
                                                 "dialect": "keysight-344xx", "channel": "ax"}}}
    with Lab.from_config(devices, time_scale=SCALE, physics={"dmm": dmm_physics(signal)}) as lab:
        yield lab
    assert all(port_is_closed(r) for r in lab.resources.values())


@pytest.fixture
def dmm(lab: Lab):
    d = lab.driver("dmm", timeout=0.3)
    yield d
    d.close()


def test_timed_capture_returns_the_signal_on_the_run_clock(lab: Lab, dmm) -> None:
    assert isinstance(dmm, Acquirer) and list(dmm.channels()) == ["ax"]
    assert dmm.identify()["model"] == "34465A"
    block = dmm.acquire(4.0, 0.05)
    assert block.t.size == 80 and np.allclose(np.diff(block.t), 0.05)
    v = block.channels["ax"]
    assert v.min() > 0.39 and v.max() < 0.61 and v.std() > 0.05
    sent = [e.command for e in dmm.transport.trace]
    for cmd in ("TRIG:SOUR BUS", "SAMP:SOUR TIM", "SAMP:TIM 0.05", "SAMP:COUN 80", "INIT", "*TRG", "FETC?"):
        assert cmd in sent


def test_bad_configuration_is_device_fault(dmm) -> None:
    with pytest.raises(DeviceFault):
        dmm.configure_dc_voltage(range_v=5000.0)          # -222 Data out of range


def test_injected_error_is_device_fault(lab: Lab, dmm) -> None:
    lab.faults("dmm").device_error("fault")
    with pytest.raises(DeviceFault):
        dmm.acquire(0.2, 0.02)


def test_unknown_channel_is_capability_error(dmm) -> None:
    with pytest.raises(CapabilityError):
        dmm.acquire(0.1, channels=["gyro"])


def test_transport_faults(lab: Lab, dmm) -> None:
    lab.faults("dmm").drop(1)
    assert dmm.identify()["vendor"].startswith("Keysight")
    lab.faults("dmm").garbage(None)
    with pytest.raises(CommunicationError):
        dmm.identify()
