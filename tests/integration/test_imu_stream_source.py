"""The UDP IMU stream accepts only the unit's datagrams and binds to the unit's interface."""

from __future__ import annotations

import socket
import threading

import numpy as np
import pytest

from inertest_dsl.errors import ConfigError
from rigs.drivers import make_driver
from rigs.drivers.imu_stream import ImuStreamAcquirer, encode_mtdata2, is_replay
from tests.integration.lab_support import IMU_RIG, virtual_lab, write_rig

JUNK_ACCEL = (100.0, -100.0, 100.0)


def _inject(port: int, stop: threading.Event, counter0: int = 0) -> threading.Thread:
    """Another local socket spraying valid-looking frames (junk values) and junk bytes."""
    def run() -> None:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            k = counter0
            while not stop.is_set():
                k += 1
                frame = encode_mtdata2(k, k * 0.01, JUNK_ACCEL, (1.0, 1.0, 1.0), 99.0)
                s.sendto(frame, ("127.0.0.1", port))
                s.sendto(b"\xfa\xff\x36 junk", ("127.0.0.1", port))
                stop.wait(0.002)

    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t


# counts datagrams a thread sprays during a capture of a fraction of a wall second: serial phase
@pytest.mark.wallclock
def test_frames_from_another_socket_are_ignored_and_recorded(tmp_path):
    rig = write_rig(tmp_path, IMU_RIG)
    with virtual_lab(rig, 10.0) as (lab, drv, bridge):
        imu = drv.device("imu")
        acq = drv.drivers["imu1"]
        acq.open()
        host, port = acq._sock.getsockname()
        assert host == "127.0.0.1", "bound to the interface that reaches the unit, not 0.0.0.0"
        stop = threading.Event()
        t = _inject(port, stop)
        try:
            block = imu.acquire(1.0, channels=["accel_x", "accel_y", "accel_z"])
        finally:
            stop.set()
            t.join()
        names = ("accel_x", "accel_y", "accel_z")
        acc = np.column_stack([block.channels[c] for c in names])
        assert np.all(np.abs(acc) < 20.0), "no injected frame reached the samples"
        assert acq.rejected > 20 and acq.bad_frames == 0
        clean = imu.acquire(1.0, channels=list(names))  # nobody injecting: the reference
        ref = np.column_stack([clean.channels[c] for c in names]).mean(axis=0)
        assert np.allclose(acc.mean(axis=0), ref, atol=0.01 * np.linalg.norm(ref))
        entry = [e for e in drv.transactions() if e["device"] == "imu1" and e["kind"] == "stream"]
        assert len(entry) == 2 and entry[1]["error"] is None, "the clean acquisition"
        assert entry[0]["error"].startswith("ignored ")
        assert f"{acq.rejected} datagram(s) from other sources 127.0.0.1:" in entry[0]["error"]


# counts datagrams a thread sprays during a capture of a fraction of a wall second: serial phase
@pytest.mark.wallclock
def test_listen_mode_accepts_only_the_configured_source():
    unit = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    unit.bind(("127.0.0.1", 0))
    unit_port = unit.getsockname()[1]
    acq = ImuStreamAcquirer("udp-listen://0.0.0.0:0", "xsens-mti", timeout=0.5,
                            source=f"127.0.0.1:{unit_port}")
    stop = threading.Event()
    threads: list[threading.Thread] = []
    try:
        acq.open()
        host, port = acq._sock.getsockname()
        assert host == "127.0.0.1", "udp-listen://0.0.0.0 still binds to the unit's interface"

        def stream() -> None:
            k = 0
            while not stop.is_set():
                k += 1
                unit.sendto(encode_mtdata2(k, k * 0.01, (0.0, 0.0, 9.8), (0.0,) * 3, 25.0),
                            ("127.0.0.1", port))
                if k % 5 == 0:      # a replay from the unit's own address: counter repeats
                    unit.sendto(encode_mtdata2(k, k * 0.01, JUNK_ACCEL, (0.0,) * 3, 25.0),
                                ("127.0.0.1", port))
                stop.wait(0.005)

        threads.append(threading.Thread(target=stream, daemon=True))
        threads[0].start()
        threads.append(_inject(port, stop, 40000))
        block = acq.acquire(0.5, channels=["acc_x", "acc_z"])
    finally:
        stop.set()
        for t in threads:  # before the sockets close: a sender mid-loop hit a closed socket
            t.join()
        acq.close()
        unit.close()
    assert np.all(block.channels["acc_z"] == pytest.approx(9.8, abs=1e-5))
    assert acq.rejected > 10 and acq.replayed > 3
    assert "replayed frame(s)" in acq.trace[-1].error


def test_bind_any_must_be_said_explicitly():
    acq = ImuStreamAcquirer("udp://127.0.0.1:9", "xsens-mti", bind="any")
    try:
        acq.open()
        assert acq._sock.getsockname()[0] == "0.0.0.0"
    finally:
        acq.close()


def test_replay_rule():
    assert not is_replay(None, 5)
    assert not is_replay(5, 6) and not is_replay(65535, 0) and not is_replay(10, 200)
    assert is_replay(6, 6) and is_replay(6, 5) and is_replay(0, 65535)


@pytest.mark.parametrize("binding, message", [
    ({"bind": "everywhere"}, r"devices\.imu1\.driver\.bind: expected \"auto\", \"any\" or a "),
    ({"source": "10.0.0.8:99999"}, r"devices\.imu1\.driver\.source: port '99999'"),
    ({"source": "no such host.invalid"}, r"driver\.source: 'no such host\.invalid' is neither"),
    ({"resource": "udp-listen://0.0.0.0:5000"}, r"udp-listen resource needs source"),
])
def test_bad_udp_options_are_one_line_config_errors(binding, message):
    device = {"kind": "imu", "driver": {"transport": "udp", "dialect": "xsens-mti",
                                        "resource": "udp://10.0.0.8:5000", **binding}}
    with pytest.raises(ConfigError, match=message) as e:
        make_driver(device, device_id="imu1", source="rig.toml")
    assert "\n" not in str(e.value) and str(e.value).startswith("rig.toml: ")
