"""Whole record windows natively (rigs/fmu/window_native.py) read bitwise what the loop read.

The native program steps the DUT, the other instruments, the positioners and the chamber for
many equipment blocks per C call. The same seeded rig runs the same acquisitions with it and
with ``INERTEST_NATIVE_BLOCK=0`` (the per-block Python loop): static records of several blocks
and a partial one, a chamber ramping (the DUT temperature changes every block), a window
streamed in chunks of two blocks, the accelerometer and the rate gyro with their own
temperature sensors, another table turning beside the DUT, a decimated record, a table that starts turning inside the window (the
native call stops after the block in which the pose changes, the loop takes the rest) and a
rig without a chamber. Every channel, time and context array must be equal bit for bit, and
the rig's clock, step count and equipment state after each window too.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl.errors import RigError
from inertest_dsl.rigfile import load_rig
from tests.rig_sections import accelerometer, device, dividing_head, rig_text, site

RIG = "examples/rigs/virtual.toml"
DEVICES = {"imu1", "ak10", "rg1"}      # no centrifuge, no exciter: the native program applies


@pytest.fixture(scope="module", autouse=True)
def _built():
    from rigs.fmu.build import build_all

    build_all()


@pytest.fixture
def calls(monkeypatch):
    """(blocks asked, blocks done) of every native program call."""
    from rigs.fmu import blockstep

    log: list[tuple[int, int]] = []
    run = blockstep.BlockProgram.run

    def spy(self, t0, h, m, n_blocks, out):
        res = run(self, t0, h, m, n_blocks, out)
        log.append((n_blocks, res[0]))
        return res

    monkeypatch.setattr(blockstep.BlockProgram, "run", spy)
    return log


def _state(rig) -> dict:
    return {"t": rig.t, "steps": rig.steps,
            **{f"pos:{k}": p.state.copy() for k, p in rig.positioners.items()},
            **{f"ch:{k}": list(c.values) for k, c in rig.chambers.items()},
            **{f"time:{i.name}": i.time for i in rig.instances}}


def _session(rig) -> list:
    out = []
    imu = rig.device("imu")
    out += [imu.acquire(2.5), _state(rig)]
    rig.device("chamber").set_temperature(318.15, ramp=0.5)    # 0.5 K/s: T moves every block
    out += [imu.acquire(12.0), _state(rig)]
    out += [*imu.acquire_blocks(7.3, block_samples=250), _state(rig)]   # chunks of 2 blocks
    out += [rig.device("meter").acquire(3.2), _state(rig)]
    rig.device("table2").fmu.set(cmd_mode_1=1, cmd_rate_1=math.radians(10.0))  # not the mount
    out += [imu.acquire(4.0), _state(rig)]
    out += [rig.device("rate_gyro").acquire(2.0), _state(rig)]
    out += [imu.acquire(2.35, interval=0.05), _state(rig)]
    rig.mount("table", np.eye(3))
    rig.device("table").fmu.set(cmd_mode_1=1, cmd_rate_1=math.radians(30.0))  # starts now
    out += [imu.acquire(3.0), _state(rig)]
    rig.device("table").stop()
    out += [imu.acquire(1.5), _state(rig)]
    return out


def _same(nat: list, loop: list) -> None:
    assert len(nat) == len(loop)
    for a, b in zip(nat, loop):
        if isinstance(a, dict):
            assert a.keys() == b.keys()
            for k in a:
                assert np.asarray(a[k]).tobytes() == np.asarray(b[k]).tobytes(), k
            continue
        A = {"t": a.t, **a.channels, **{f"ctx:{k}": np.asarray(v) for k, v in a.context.items()}}
        B = {"t": b.t, **b.channels, **{f"ctx:{k}": np.asarray(v) for k, v in b.context.items()}}
        assert A.keys() == B.keys()
        for k in A:
            assert A[k].dtype == B[k].dtype and A[k].tobytes() == B[k].tobytes(), k


def _run(path, native: bool, monkeypatch, session, devices=DEVICES) -> list:
    from rigs.fmu.rig import FmuRig

    monkeypatch.setenv("INERTEST_NATIVE_BLOCK", "1" if native else "0")
    rig = FmuRig(load_rig(path), seed=11, devices=devices)
    try:
        return session(rig)
    finally:
        rig.close()


def test_native_windows_are_bitwise_the_loops(monkeypatch, calls):
    nat = _run(RIG, True, monkeypatch, _session)
    asked = list(calls)
    loop = _run(RIG, False, monkeypatch, _session)
    assert len(calls) == len(asked)         # the loop made no native call
    _same(nat, loop)
    # many blocks per call, and the call that stopped when the table began to turn
    assert max(a for a, _ in asked) >= 12 and any(d < a for a, d in asked)
    ramp = nat[2].context["T_dut"]
    assert len(np.unique(ramp)) >= 11      # the DUT temperature moves from block to block
    assert np.ptp(nat[-4].context["rate:rt1:0"]) > 0               # it did turn
    assert np.ptp(nat[-10].context["angle:rt2:0"]) > 0              # natively, beside the DUT
    assert np.std(nat[0].channels["accel_x"]) > 0


NO_CHAMBER = rig_text("no chamber", [
    site(), dividing_head(),
    device("imu9", "imu", fmu="imu_triads",
           channels=["accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"],
           envelope={"input_range": "10 g", "rate_range": "400 deg/s", "sample_rate": "100 Hz"}),
    accelerometer("ak9")], {"head": "odg5", "imu": "imu9", "meter": "ak9.u"})


def _no_chamber(rig) -> list:
    out = [rig.device("imu").acquire(3.3), _state(rig)]
    rig.device("head").move_to(math.radians(90.0), math.radians(20.0))
    return out + [rig.device("meter").acquire(2.0), _state(rig)]


def test_a_rig_without_a_chamber(monkeypatch, calls, tmp_path):
    path = tmp_path / "rig.toml"
    path.write_text(NO_CHAMBER, encoding="utf-8")
    nat = _run(path, True, monkeypatch, _no_chamber, devices=None)
    assert calls and max(a for a, _ in calls) >= 3
    _same(nat, _run(path, False, monkeypatch, _no_chamber, devices=None))


def _failing(rig):
    rig.device("imu").acquire(1.0)
    with pytest.raises(RigError) as e:      # a negative sample period: fmi2DoStep refuses it
        rig.device("imu").acquire(0.02, interval=-0.01)
    return [(e.value.function, e.value.status, str(e.value)), _state(rig)]


def test_a_failing_step_raises_the_loops_error(monkeypatch, calls):
    nat = _run(RIG, True, monkeypatch, _failing)
    assert calls and calls[-1] == (1, 0)
    loop = _run(RIG, False, monkeypatch, _failing)
    assert nat[0] == loop[0] and nat[0][0] == "fmi2DoStep"
    _same(nat[1:], loop[1:])
