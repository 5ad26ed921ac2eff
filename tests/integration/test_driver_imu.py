"""Xsens MTData2 over UDP: framing, decoding, drops, corrupt frames, status faults."""

from __future__ import annotations

import pytest

from inertest_dsl.errors import CommunicationError, DeviceFault
from rigs.drivers.imu_stream import decode_mtdata2, encode_mtdata2
from rigs.simulators import Lab
from rigs.simulators.testing import port_is_closed

# wall-clock timing against time-scaled simulators: run in make test's serial phase
pytestmark = pytest.mark.wallclock

SCALE = 10.0


def test_frame_round_trip_and_checksum() -> None:
    f = encode_mtdata2(7, 1.2345, (0.1, -0.2, 9.8), (0.01, 0.02, 0.03), 25.5, 0)
    assert f[:3] == bytes([0xFA, 0xFF, 0x36]) and sum(f[1:]) % 256 == 0
    s = decode_mtdata2(f)
    assert s is not None and s.counter == 7 and s.t_dev == pytest.approx(1.2345)
    assert s.accel[2] == pytest.approx(9.8, rel=1e-6) and s.gyro[1] == pytest.approx(0.02, rel=1e-6)
    assert decode_mtdata2(f[:-1] + bytes([(f[-1] + 1) & 0xFF])) is None
    assert decode_mtdata2(b"\xfa\xff\x36") is None


@pytest.fixture
def lab():
    devices = {"imu": {"kind": "imu", "driver": {"transport": "udp", "resource": "udp://10.0.0.8:5000", "dialect": "xsens-mti"}}}
    with Lab.from_config(devices, time_scale=SCALE) as lab:
        yield lab
    assert all(port_is_closed(r) for r in lab.resources.values())


@pytest.fixture
def imu(lab: Lab):
    d = lab.driver("imu", timeout=0.3)
    yield d
    d.close()


def test_stream_decodes_to_channels(imu) -> None:
    block = imu.acquire(2.0)
    assert 150 <= block.t.size <= 215
    assert block.channels["acc_z"].mean() == pytest.approx(9.80665, rel=1e-6)
    dt = block.t[1:] - block.t[:-1]
    assert dt.mean() == pytest.approx(0.01, rel=1e-6)
    assert set(imu.channels()) >= {"acc_x", "gyr_z", "temp"}


def test_drops_are_counted_and_bad_frames_skipped(lab: Lab, imu) -> None:
    """Frames 20-24 of the stream dropped, the next 3 corrupted: placed by frame count, not by a
    timer (a 0.03-s timer inside a 0.1-s capture fired late under load, or early before the
    capture's first frame, which the gap count needs)."""
    server = lab.servers["imu"]
    server.max_lag = float("inf")      # a starved server sends late, never skips (a gap too)
    # the first subscription: the server's first frame is the capture's first
    lab.faults("imu").drop(5, after=20).garbage(3, after=20)   # garbage counts sent frames
    block = imu.acquire(3.0)           # 0.3 s wall; the faults come at 0.2-0.28 s of it
    assert server.skipped == 0
    assert imu.bad_frames == 3 and imu.dropped == 5 + 3     # a corrupt frame is a lost sample
    assert block.t.size >= 100         # the faulted frames lie well inside the capture


def test_a_fault_after_n_chances_fires_on_the_next_one() -> None:
    from rigs.simulators.faults import Faults

    f = Faults().drop(2, after=3)
    assert [f.take("drop") for _ in range(7)] == [False] * 3 + [True] * 2 + [False] * 2
    f.garbage(None, after=1)
    assert [f.take("garbage") for _ in range(3)] == [False, True, True]
    f.clear().delay(0.1, 1, after=2)
    assert [f.take("delay") for _ in range(4)] == [False, False, True, False]
    with pytest.raises(ValueError):
        f.drop(1, after=-1)


def test_all_garbage_is_communication_error(lab: Lab, imu) -> None:
    lab.faults("imu").garbage(None)
    with pytest.raises(CommunicationError):
        imu.acquire(0.5)


def test_status_fault_is_device_fault(lab: Lab, imu) -> None:
    lab.faults("imu").device_error()
    with pytest.raises(DeviceFault):
        imu.acquire(0.5)
