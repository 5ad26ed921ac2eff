"""Keysight E36xx-style supplies on the driver path: the DUT supply voltage and the Helmholtz
coil currents, against the loopback simulator (limits before commands, readbacks, output off as
the safe state) and through the drivers on the FMU-backed lab (accel.supply_sensitivity and
emc.accel_helmholtz recover the injected sensitivities)."""

from __future__ import annotations

import numpy as np
import pytest

from inertest_dsl.errors import CapabilityError, ConfigError, DeviceFault
from inertest_dsl.executor import Executor, Operator
from inertest_dsl.rig import Exciter
from rigs.drivers import make_driver
from rigs.simulators import Lab
from rigs.simulators.testing import port_is_closed
from tests.integration.lab_dynamic import EMC_METHODS, EMC_RIG, EMC_TRUTH
from tests.integration.lab_support import plan_for, virtual_lab, write_rig

pytestmark = pytest.mark.wallclock

SCALE = 100.0
RES = "TCPIP::10.0.0.7::5025::SOCKET"


def _devices():
    return {
        "ps1": {"kind": "power_supply", "envelope": {"voltage": ["0 V", "18 V"], "current": "0.5 A"},
                "driver": {"transport": "scpi", "dialect": "keysight-e36xx", "resource": RES}},
        "ps2": {"kind": "power_supply", "envelope": {"voltage": ["0 V", "18 V"]},
                "driver": {"transport": "scpi", "dialect": "keysight-e36xx", "resource": RES,
                           "power_on": "15 V"}},
        "hc1": {"kind": "helmholtz", "envelope": {"field": "2 mT", "current": "20 A"},
                "parameters": {"par_coil_constant_1": 1e-4, "par_coil_constant_2": 2e-4,
                               "par_coil_constant_3": 5e-5},
                "driver": {"transport": "scpi", "dialect": "keysight-e36xx", "resource": RES,
                           "outputs": [1, 2, 3], "compliance": "12 V"},
                "sim": {"load_ohm": 0.5}},
    }


@pytest.fixture
def lab():
    with Lab.from_config(_devices(), time_scale=SCALE) as lab:
        yield lab
    assert all(port_is_closed(r) for r in lab.resources.values())


def _open(lab, dev_id):
    d = lab.driver(dev_id, timeout=0.5)
    d.connect()
    d.enable()
    return d


def test_dut_supply_voltage_with_readback_and_limits(lab) -> None:
    ps = _open(lab, "ps1")
    try:
        assert isinstance(ps, Exciter)
        lines = [e.command for e in ps.transport.trace]
        assert "VOLT:PROT 18.000" in lines and "CURR 0.5000" in lines   # from the envelope
        n = len(ps.transport.trace)
        with pytest.raises(CapabilityError, match=r"19 V outside \[0, 18\] V"):
            ps.excite("voltage", {"voltage": 19.0})
        assert len(ps.transport.trace) == n                            # nothing sent
        ps.excite("voltage", {"voltage": 15.0})
        rb = ps.readbacks[-2:]
        assert rb[0]["quantity"] == "voltage" and rb[0]["readback"] == pytest.approx(15.0)
        assert rb[1]["readback"] == pytest.approx(0.15)                # 15 V into 100 ohm
        assert any(e.command == "MEAS:VOLT?" and e.reply for e in ps.transport.trace)
        assert ps.safe_state() == []
        assert ps.voltage() == 0.0
        assert [e.command for e in ps.transport.trace if e.command != "SYST:ERR?"][-2] == "OUTP OFF"
    finally:
        ps.close()


def test_declared_nominal_supply_is_on_from_connect_and_is_the_safe_level(lab) -> None:
    ps = _open(lab, "ps2")
    try:
        assert ps.voltage() == pytest.approx(15.0)          # powered from the connect on
        ps.excite("voltage", {"voltage": 17.0})
        assert ps.safe_state() == []
        assert ps.voltage() == pytest.approx(15.0)          # back at its nominal level, on
        ps.off()
        assert ps.voltage() == 0.0
    finally:
        ps.close()


def test_coil_currents_follow_the_body_attitude(lab) -> None:
    hc = _open(lab, "hc1")
    try:
        C = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # body x -> north
        hc.excite("field", {"field": 1e-3, "axis": (1.0, 0.0, 0.0)}, C)
        assert hc.currents == pytest.approx([0.0, 5.0, 0.0])           # 1 mT / 2e-4 T/A
        hc.follow(np.eye(3))                                           # turned: body x east
        assert hc.currents == pytest.approx([10.0, 0.0, 0.0])
        hc.excite("field", {"field": -1e-3, "axis": (1.0, 0.0, 0.0)}, np.eye(3))
        lines = [e.command for e in hc.transport.trace if e.command != "SYST:ERR?"]
        rev = lines.index("OUTP:REL:POL REV")
        assert lines[rev - 1] == "OUTP OFF"                            # relay never under current
        assert hc.readbacks[-3]["readback"] == pytest.approx(10.0)
        n = len(hc.transport.trace)
        with pytest.raises(CapabilityError, match="coil current 30 A exceeds 20 A"):
            hc.excite("field", {"field": 1.5e-3, "axis": (0, 0, 1)}, np.eye(3))
        assert len(hc.transport.trace) == n
    finally:
        hc.close()


def test_a_readback_that_disagrees_is_a_fault(lab) -> None:
    ps = _open(lab, "ps1")
    try:
        lab.hosts["ps1"].drift("voltage_1", 1.0)                       # 1 V per device second
        with pytest.raises(DeviceFault, match="reads"):
            ps.excite("voltage", {"voltage": 12.0})
    finally:
        ps.close()


def test_coil_binding_needs_the_coil_constants() -> None:
    dev = _devices()["hc1"]
    del dev["parameters"]["par_coil_constant_2"]
    with pytest.raises(ConfigError, match="par_coil_constant_2"):
        make_driver(dev, device_id="hc1", source="lab.toml")


@pytest.mark.parametrize("pid", sorted(EMC_METHODS))
def test_emc_plans_on_the_driver_path_recover_the_truth(tmp_path, pid) -> None:
    rig = write_rig(tmp_path, EMC_RIG)
    plan = plan_for(EMC_METHODS[pid], rig)
    with virtual_lab(rig, 40.0) as (lab, drv, bridge):
        res = Executor(plan, drv, Operator()).run()
        trace = drv.transactions()
        coils = bridge.rig.exciters["hc1"]
        assert np.all(coils.I_meas == 0.0)                            # safe state: outputs off
    assert res.status == "completed", res.fault
    est = res.estimates["cal"]
    for name, want in EMC_TRUTH[pid].items():
        p = est.parameters[name]
        assert abs(p.value - want) < 4 * p.u + 1e-12, (name, p.value, p.u, want)
    cmds = [t["command"] or "" for t in trace]
    assert any(c.startswith("MEAS:") for c in cmds)
    assert any(c.startswith("VOLT ") if pid.startswith("accel") else c.startswith("CURR ")
               for c in cmds)
