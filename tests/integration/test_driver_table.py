"""Rate tables (Acutrol, Ideal Aerosmith dialects) against their loopback simulators."""

from __future__ import annotations

import logging
import math
import time

import pytest

from inertest_dsl.errors import CapabilityError, CommunicationError, DeviceFault, InterlockError
from inertest_dsl.rig import RateAxis, RotaryAxis
from rigs.simulators import Lab
from rigs.simulators.testing import port_is_closed

# wall-clock timing against time-scaled simulators: run in make test's serial phase
pytestmark = pytest.mark.wallclock

TABLES = ["acutrol", "aerosmith"]
SCALE = 100.0


@pytest.fixture(params=TABLES)
def lab(request: pytest.FixtureRequest):
    devices = {"t1": {"kind": "rotary_table",
                      "envelope": {"rate": "400 deg/s", "accel": "200 deg/s^2", "angle": ["-720 deg", "720 deg"]},
                      "driver": {"transport": "scpi", "resource": "TCPIP::10.0.0.5::9888::SOCKET",
                                 "dialect": request.param}}}
    with Lab.from_config(devices, time_scale=SCALE) as lab:
        yield lab
    assert all(port_is_closed(r) for r in lab.resources.values())


@pytest.fixture
def table(lab: Lab):
    t = lab.driver("t1", timeout=0.3, settle_timeout=20.0)
    t.enable()
    yield t
    t.close()


def test_move_rate_stop_and_trace(table) -> None:
    assert isinstance(table, RotaryAxis) and isinstance(table, RateAxis)
    table.move_to(math.radians(90))
    assert table.angle() == pytest.approx(math.radians(90), abs=math.radians(0.001))
    table.set_rate(math.radians(20))
    assert table.rate() == pytest.approx(math.radians(20), rel=0.03)
    table.stop()
    table.move_to(math.radians(-30))
    assert table.angle() == pytest.approx(math.radians(-30), abs=math.radians(0.001))
    tr = table.transport.trace
    assert tr and all(e.t_end >= e.t_start for e in tr)
    assert any(e.kind == "query" and e.reply for e in tr)
    assert [e.t_start for e in tr] == sorted(e.t_start for e in tr)


def test_envelope_is_checked_before_sending(table) -> None:
    n = len(table.transport.trace)
    with pytest.raises(CapabilityError):
        table.set_rate(math.radians(500))
    with pytest.raises(CapabilityError):
        table.move_to(math.radians(1000))
    assert len(table.transport.trace) == n


def test_one_dropped_connection_is_retried(lab: Lab, table, caplog: pytest.LogCaptureFixture) -> None:
    lab.faults("t1").drop(1)
    with caplog.at_level(logging.WARNING):
        a = table.angle()
    assert math.isfinite(a)
    assert any("retry" in r.getMessage() for r in caplog.records)
    assert any(e.error for e in table.transport.trace)


def test_persistent_drop_is_communication_error(lab: Lab, table) -> None:
    lab.faults("t1").drop(None)
    with pytest.raises(CommunicationError):
        table.angle()


def test_slow_replies_time_out(lab: Lab, table) -> None:
    lab.faults("t1").delay(0.5, count=None)
    with pytest.raises(CommunicationError):
        table.angle()
    lab.faults("t1").clear()
    assert math.isfinite(table.angle())


def test_garbage_once_recovers_persistent_fails(lab: Lab, table) -> None:
    lab.faults("t1").garbage(1)
    assert math.isfinite(table.angle())
    lab.faults("t1").garbage(None)
    with pytest.raises(CommunicationError):
        table.angle()


def test_device_error_is_device_fault(lab: Lab, table) -> None:
    lab.faults("t1").device_error("fault")
    with pytest.raises(DeviceFault) as exc:
        table.move_to(math.radians(10))
    assert not isinstance(exc.value, InterlockError)


def test_tripped_interlock_is_interlock_error(lab: Lab, table) -> None:
    lab.faults("t1").trip_interlock()
    with pytest.raises(InterlockError):
        table.move_to(math.radians(10))
    if table.io.has("interlock_status"):
        assert table.interlocks_closed() is False
    lab.faults("t1").reset_interlock()
    table.mode = None
    table.enable()
    table.move_to(math.radians(5))


def test_drift_out_of_tolerance_fails_settle(lab: Lab, table) -> None:
    lab.faults("t1").drift("angle", math.radians(0.01))      # 0.01 deg/s creep
    table.settle_timeout = 3.0
    with pytest.raises(DeviceFault) as exc:
        table.move_to(math.radians(45))
    assert exc.value.status == "settle_timeout"


def test_safe_state_never_raises_after_link_loss(lab: Lab, table) -> None:
    lab.faults("t1").drop(None)
    table.safe_state()


def test_a_signal_between_query_and_reply_does_not_shift_the_replies(
        lab: Lab, table, caplog: pytest.LogCaptureFixture) -> None:
    """SIGTERM (RunInterrupted, a KeyboardInterrupt) lands while a reply is in flight: the late
    reply must not answer the safe-state commands that follow (the link is dropped and reopened)."""
    import signal

    from inertest_dsl.executor import RunInterrupted

    def interrupt(signum, frame):
        raise RunInterrupted("SIGTERM received")

    old = signal.signal(signal.SIGALRM, interrupt)
    lab.faults("t1").delay(0.2, count=1)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.05)
        with pytest.raises(RunInterrupted):
            table.angle()
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    time.sleep(0.3)  # the delayed reply has now been sent
    table.move_to(0.5)
    table.stop()
    assert math.isfinite(table.angle())
    # a stale reply would have answered the next command ("unexpected reply", a resend)
    assert not [r for r in caplog.records if "unexpected reply" in r.getMessage()]
    assert any(e.error and "RunInterrupted" in e.error for e in table.transport.trace)
