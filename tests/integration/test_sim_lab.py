"""The Lab: every shipped dialect served at once, raw pyvisa-py clients, clean shutdown."""

from __future__ import annotations

import threading

import pyvisa
import pytest

from rigs.dialects import available, load_dialect
from rigs.simulators import Lab, serve
from rigs.simulators.testing import port_is_closed
from tests.integration.lab_support import HandClock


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


def test_a_physics_that_syncs_itself_is_not_advanced_first_as_well() -> None:
    from rigs.simulators.physics import PhysicsHost

    class Spy:
        def __init__(self, syncs: bool) -> None:
            self.syncs_on_access, self.advanced = syncs, 0

        def advance(self, dt: float) -> None:
            self.advanced += 1

        def command(self, name: str, value: object) -> None:
            pass

        def read(self, name: str) -> float:
            return 1.0

    clock = HandClock()
    own, plain = Spy(True), Spy(False)
    for spy in (own, plain):
        host = PhysicsHost(spy, clock)
        clock.t += 1.0
        host.read("x")
        clock.t += 1.0
        host.command("y", 1)
    assert own.advanced == 0 and plain.advanced == 2
    host = PhysicsHost(own, clock)
    clock.t += 1.0
    host.sync()                        # an explicit sync still advances it
    assert own.advanced == 1


def test_a_bridged_device_catches_the_lab_up_once_per_access(tmp_path) -> None:
    """One bridge catch-up per read or command: the host's advance and the bridged read each
    synced to their own "now", the second covering the time the first took (a lab behind by a
    ratio r answered in (r + r^2) of it: unbounded lag from r = 0.62 under load)."""
    import tomllib

    from rigs.simulators.fmu_bridge import FmuBridge
    from rigs.simulators.physics import PhysicsHost
    from tests.integration.lab_support import write_rig
    from tests.integration.test_fmu_bridge_grid import RIG

    bridge = FmuBridge.from_rig(write_rig(tmp_path, RIG), seed=1)
    clock = HandClock()
    bridge.attach(clock)
    calls: list[float | None] = []
    sync = bridge.sync
    bridge.sync = lambda t=None: (calls.append(t), sync(t))[1]  # type: ignore[method-assign]
    try:
        phys = bridge.physics_for(tomllib.loads(RIG)["devices"])
        hosts = {k: PhysicsHost(p, clock) for k, p in phys.items()}
        accesses = [lambda: hosts["shk1"].read("level"), lambda: hosts["dmm1"].read("voltage"),
                    lambda: hosts["shk1"].command("off", None)]
        for access in accesses:
            clock.t += 0.5
            n = len(calls)
            access()
            assert len(calls) == n + 1
        assert bridge.rig.t >= clock.t - 1e-9
    finally:
        bridge.close()
