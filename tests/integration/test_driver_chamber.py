"""Chambers over Modbus (F4, F4T, CSZ) and ASCII/SCPI (Espec, Thermotron, F4T SCPI) vs simulators."""

from __future__ import annotations

import logging
import time

import pytest

from inertest_dsl.errors import CapabilityError, CommunicationError, DeviceFault, InterlockError
from inertest_dsl.rig import ThermalChamber
from rigs.dialects import load_dialect
from rigs.simulators import Lab
from rigs.simulators.testing import port_is_closed

# wall-clock timing against time-scaled simulators: run in make test's serial phase
pytestmark = pytest.mark.wallclock

MODBUS = ["watlow-f4", "watlow-f4t", "csz"]
ASCII = ["espec", "thermotron", "watlow-f4t-scpi"]
SCALE = 200.0


def _device(dialect: str) -> dict:
    kind = "modbus" if dialect in MODBUS else "scpi"
    binding = {"transport": kind, "dialect": dialect}
    binding["address" if kind == "modbus" else "resource"] = (
        {"host": "10.0.0.9", "port": 502, "device_id": 1} if kind == "modbus"
        else "TCPIP::10.0.0.9::5025::SOCKET")
    return {"kind": "climatic_chamber", "envelope": {"temperature": ["-70 degC", "150 degC"], "ramp": "10 K/min"},
            "sim": {"tau": 20.0, "tau_out": 40.0, "ramp_max": 0.5}, "driver": binding}


@pytest.fixture(params=MODBUS + ASCII)
def lab(request: pytest.FixtureRequest):
    with Lab.from_config({"ch": _device(request.param)}, time_scale=SCALE) as lab:
        yield lab
    assert all(port_is_closed(r) for r in lab.resources.values())


@pytest.fixture
def chamber(lab: Lab):
    c = lab.driver("ch", timeout=0.25)
    c.connect()
    yield c
    c.close()


def test_setpoint_moves_air_temperature(lab: Lab, chamber) -> None:
    assert isinstance(chamber, ThermalChamber)
    t_start = chamber.air_temperature()
    assert t_start == pytest.approx(296.15, abs=0.2)
    chamber.run()
    ramp = 8.0 / 60.0 if lab.dialects["ch"].commands.get("set_ramp") else None
    chamber.set_temperature(273.15 + 35.0, ramp=ramp)
    deadline = time.monotonic() + 3.0       # ramp 12 K at 8 K/min, then 5 tau: ~200 s simulated
    while time.monotonic() < deadline and abs(chamber.air_temperature() - 308.15) > 0.1:
        time.sleep(0.05)
    assert chamber.air_temperature() == pytest.approx(273.15 + 35.0, abs=0.3)
    out = chamber.out_temperature()
    assert out is None or t_start - 0.2 < out < 273.15 + 35.1
    chamber.stop()


def test_envelope_checks(chamber) -> None:
    with pytest.raises(CapabilityError):
        chamber.set_temperature(273.15 + 200)
    with pytest.raises(CapabilityError):
        chamber.set_temperature(300.0, ramp=1.0)        # 60 K/min > 10 K/min


def test_ramp_without_a_ramp_verb_is_capability_error(lab: Lab, chamber) -> None:
    d = lab.dialects["ch"]
    if "set_ramp" in d.commands or "ramp_rate" in d.registers:
        pytest.skip("dialect can ramp")
    with pytest.raises(CapabilityError):
        chamber.set_temperature(300.0, ramp=1.0 / 60)


def test_one_drop_is_retried(lab: Lab, chamber, caplog: pytest.LogCaptureFixture) -> None:
    lab.faults("ch").drop(1)
    with caplog.at_level(logging.WARNING):
        assert chamber.air_temperature() > 0
    assert any("retry" in r.getMessage() for r in caplog.records)


def test_persistent_faults_are_communication_errors(lab: Lab, chamber) -> None:
    for arm in (lambda f: f.drop(None), lambda f: f.garbage(None), lambda f: f.delay(0.4, None)):
        lab.faults("ch").clear()
        arm(lab.faults("ch"))
        with pytest.raises(CommunicationError):
            chamber.air_temperature()
    lab.faults("ch").clear()
    assert chamber.air_temperature() > 0


def test_device_error_is_device_fault(lab: Lab, chamber) -> None:
    lab.faults("ch").device_error("fault")
    with pytest.raises(DeviceFault) as exc:
        chamber.set_temperature(300.0)
    assert not isinstance(exc.value, InterlockError)


def test_interlock_trip_is_interlock_error(lab: Lab, chamber) -> None:
    d = lab.dialects["ch"]
    if not (d.errors.interlock or any(a.kind == "interlock" for a in d.alarms)):
        pytest.skip(f"{d.name} has no interlock indication (protocols.md documents none)")
    lab.faults("ch").trip_interlock()
    with pytest.raises(InterlockError):
        chamber.set_temperature(300.0)
        chamber.run()


@pytest.mark.parametrize("dialect", MODBUS)
def test_raw_pymodbus_client_sees_the_documented_register_map(dialect: str) -> None:
    from pymodbus.client import ModbusTcpClient

    d = load_dialect(dialect)
    pv = d.registers["pv"]
    with Lab.from_config({"ch": _device(dialect)}, time_scale=SCALE) as lab:
        port = lab.ports["ch"]
        client = ModbusTcpClient("127.0.0.1", port=port, timeout=1, retries=0)
        assert client.connect()
        rr = client.read_holding_registers(pv.address, count=pv.width, device_id=1)
        assert not rr.isError()
        if pv.type == "float32":
            v = client.convert_from_registers(rr.registers, client.DATATYPE.FLOAT32, word_order=pv.word_order)
        else:
            v = rr.registers[0] / pv.scale
        assert v == pytest.approx(23.0, abs=0.1)                 # degC on the wire
        bad = client.read_holding_registers(pv.address, count=1, device_id=7)
        assert bad.isError() or bad is None
        client.close()
    assert port_is_closed(f"modbus-tcp://127.0.0.1:{port}/1")
