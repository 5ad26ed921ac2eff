"""Native block stepping reads bitwise what the per-sample Python loop read.

The same seeded virtual rig runs the same acquisitions (static, a rate run, after a head move,
the single-axis accelerometer with its own temperature sensor) once with the native stepper and
once with ``INERTEST_NATIVE_BLOCK=0``; every channel, time and context array must be equal bit
for bit. A failing FMI call inside the block raises the same RigError as the loop.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl.errors import RigError
from inertest_dsl.rigfile import load_rig

RIG = "examples/rigs/virtual.toml"


@pytest.fixture(scope="module", autouse=True)
def _built():
    from rigs.fmu.build import build_all

    build_all()


def _session(native: bool, monkeypatch) -> list:
    from rigs.fmu import window
    from rigs.fmu.rig import FmuRig

    monkeypatch.setenv("INERTEST_NATIVE_BLOCK", "1" if native else "0")
    rig = FmuRig(load_rig(RIG), seed=7)
    blocks = []
    try:
        imu = rig.device("imu")
        blocks.append(imu.acquire(2.5))
        rig.mount("table", np.eye(3))           # the DUT turns with the table: inputs per sample
        rig.device("table").set_rate(math.radians(40.0))
        blocks.append(imu.acquire(1.7))
        rig.device("table").stop()
        rig.device("head").move_to(math.radians(90.0), math.radians(20.0))
        blocks.append(rig.device("meter").acquire(1.3))
        blocks.append(imu.acquire(0.35, interval=0.05))
        used = {k: window._native(i) is not None for k, i in rig.instruments.items()
                if "_native_block" in i.__dict__}
    finally:
        rig.close()
    return blocks, used


def _arrays(blk):
    return {"t": blk.t, **{f"ch:{k}": v for k, v in blk.channels.items()},
            **{f"ctx:{k}": np.asarray(v) for k, v in blk.context.items()}}


def test_native_block_readings_are_bitwise_the_loops(monkeypatch):
    nat, used = _session(True, monkeypatch)
    loop, used_loop = _session(False, monkeypatch)
    assert used and all(used.values()) and not any(used_loop.values())
    for a, b in zip(nat, loop):
        A, B = _arrays(a), _arrays(b)
        assert A.keys() == B.keys()
        for k in A:
            assert A[k].dtype == B[k].dtype and A[k].tobytes() == B[k].tobytes(), k
    # the readings are not trivial (noise, a turning table)
    assert np.std(nat[0].channels["accel_x"]) > 0 and np.ptp(nat[1].channels["gyro_z"]) > 0


def test_a_failing_step_inside_the_block_raises_the_loops_error(monkeypatch):
    from rigs.fmu import blockstep

    monkeypatch.setenv("INERTEST_NATIVE_BLOCK", "1")
    from rigs.fmu.rig import FmuRig

    rig = FmuRig(load_rig(RIG), seed=7)
    try:
        inst = rig.instruments["imu1"]
        st = blockstep.block_stepper(inst.fmu, ("f_x", "f_y", "f_z", "w_x", "w_y", "w_z"),
                                     tuple(inst.channels()))
        out = np.empty((3, 6))
        st.run(inst.fmu.time, 0.01, 3, np.zeros(6), out)
        with pytest.raises(RigError) as e:      # a negative step size is refused by the FMU
            st.run(inst.fmu.time, -0.01, 3, np.zeros(6), out)
        assert e.value.function == "fmi2DoStep"
        with pytest.raises(ValueError, match="C-contiguous"):
            st.run(0.0, 0.01, 3, None, np.empty((6, 3)).T)
    finally:
        rig.close()
