"""The Lab: every shipped dialect served at once, raw pyvisa-py clients, clean shutdown."""

from __future__ import annotations

import threading

import pyvisa
import pytest

from rigs.dialects import available, load_dialect
from rigs.simulators import Lab, serve
from rigs.simulators.testing import port_is_closed


def rig_devices() -> dict:
    devices = {}
    for name in available():
        d = load_dialect(name)
        kind = {"modbus": "modbus", "udp": "udp"}.get(d.transport, "scpi")
        devices[name.replace("-", "_")] = {"kind": d.kind, "driver": {"kind": kind, "resource": "lab-address", "dialect": name}}
    return devices


def test_lab_serves_every_dialect_on_loopback_and_closes() -> None:
    with Lab.from_config(rig_devices(), time_scale=100) as lab:
        res = lab.resources
        assert len(res) == len(available())
        for r in res.values():
            assert "127.0.0.1" in r
        ports = list(res.values())
    assert all(port_is_closed(r) for r in ports)


@pytest.mark.parametrize("name", [n for n in available() if load_dialect(n).transport in ("scpi", "ascii")
                                  and "identify" in load_dialect(n).commands])
def test_raw_pyvisa_identify(name: str) -> None:
    d = load_dialect(name)
    devices = {"x": {"kind": d.kind, "driver": {"transport": "scpi", "resource": "-", "dialect": name}}}
    rm = pyvisa.ResourceManager("@py")
    with Lab.from_config(devices) as lab:
        inst = rm.open_resource(lab.resources["x"], read_termination=d.io.read_termination,
                                write_termination=d.io.write_termination, timeout=2000)
        reply = inst.query(d.commands["identify"].sends[0]).strip()
        inst.close()
        assert d.identity["vendor"] in reply or d.identity["model"] in reply


def test_acutrol_wire_format_has_the_reply_prefix() -> None:
    d = load_dialect("acutrol")
    devices = {"t": {"kind": "rotary_table", "driver": {"transport": "scpi", "resource": "-", "dialect": "acutrol"}}}
    rm = pyvisa.ResourceManager("@py")
    with Lab.from_config(devices) as lab:
        inst = rm.open_resource(lab.resources["t"], read_termination="\r\n", write_termination="\r\n", timeout=2000)
        raw = inst.query(":interlock:close 1")
        inst.close()
    assert len(raw) == d.io.reply_prefix_bytes + 2 and raw.endswith("OK")


def test_serve_prints_resources_and_lab_dies_with_its_owner() -> None:
    lines: list[str] = []
    holder: dict = {}

    def owner() -> None:
        holder["lab"] = serve({"t": {"kind": "rotary_table", "driver": {"transport": "scpi", "resource": "-", "dialect": "acutrol"}}},
                              time_scale=10, block=False, out=lines.append)

    th = threading.Thread(target=owner)
    th.start()
    th.join()
    lab = holder["lab"]
    assert lines and lines[0].startswith("t\tacutrol\tTCPIP::127.0.0.1::")
    for _ in range(40):
        if lab.closed:
            break
        threading.Event().wait(0.05)
    assert lab.closed and port_is_closed(lab.resources["t"])
