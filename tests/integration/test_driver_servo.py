"""Servo mode on the driver path: a floated-gyro servo scheme through the acutrol-servo dialect
(external-input mode, crossing latch) on the FMU-backed lab, against the same plan on the FMU
rig; the checker keeps E306 for a dialect without those and accepts one with them.

Tolerance rule of the two paths as in test_driver_centrifuge: every estimate within
4 sqrt(u_fmu^2 + u_drivers^2) of the other path's.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

from inertest_dsl.check import check_source
from inertest_dsl.source import SourceText
from tests.integration.lab_dynamic import SERVO_METHOD, SERVO_RIG
from tests.integration.lab_support import both_paths, virtual_lab, write_rig

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "verification"))
import floated_kit as FK  # noqa: E402

pytestmark = pytest.mark.wallclock

SCALE = 20000.0   # a quarter revolution at about 12 deg/h takes 7.5 h of lab time per position


def servo_lab(rig, truth):
    """The lab at SCALE; the monitor polls every 10 lab minutes (30 ms of wall time)."""
    return virtual_lab(rig, SCALE, seed=3, truth=truth, monitor_period=600.0)


def test_servo_scheme_on_drivers_agrees_with_the_fmu_rig(tmp_path) -> None:
    truth = {"fg1": FK.truth(None, noise=True)}

    def out_of_servo_at_rest(bridge) -> None:
        tt2 = bridge.rig.positioners["tt2"]
        assert not tt2.servos and abs(float(tt2.state[1, 1])) < 1e-12

    r_fmu, r_drv, trace = both_paths(tmp_path, SERVO_RIG, SERVO_METHOD, SCALE, truth=truth,
                                     seed=3, monitor_period=600.0, on_lab=out_of_servo_at_rest)
    a, b = r_fmu.estimates["r"], r_drv.estimates["r"]
    for name, p in a.parameters.items():
        q = b.parameters[name]
        assert abs(p.value - q.value) < 4 * math.hypot(p.u, q.u), (name, p.value, q.value, p.u, q.u)
    t = truth["fg1"]
    g_I = b.parameters["g_sens_I"]
    assert abs(g_I.value - t["kI"]) < 4 * g_I.u
    cmds = [e["command"] or "" for e in trace]
    assert any(c.startswith(":external:source 2, 1") for c in cmds)   # inner axis, input 1
    assert any(c.startswith(":mode:external 2") for c in cmds)
    assert any(c.startswith(":crossing:arm 2, 10.000000") for c in cmds)
    assert sum(c.startswith(":crossing:read?") for c in cmds) >= 2


def test_E306_only_for_a_dialect_without_the_servo_mode(tmp_path) -> None:
    for dialect, refused in (("acutrol", True), ("acutrol-servo", False)):
        rig = write_rig(tmp_path, SERVO_RIG.replace('"acutrol-servo"', f'"{dialect}"'),
                        name=f"{dialect}.toml")
        res = check_source(SourceText("servo.itm", SERVO_METHOD), rig)
        codes = {d.code for d in res.sink.items}
        assert ("E306" in codes) is refused, res.sink.render()
        if refused:
            assert "declares no external-input mode" in res.sink.render()


def test_safe_state_in_servo_mode_ends_out_of_servo_at_rest(tmp_path) -> None:
    import numpy as np

    from inertest_dsl import kinematics as K

    rig = write_rig(tmp_path, SERVO_RIG)
    with servo_lab(rig, {"fg1": FK.truth(None, noise=False)}) as (lab, drv, bridge):
        table = drv.device("table")
        drv.mount("table", K.triad(np.array([0, 1.0, 0]), np.array([1.0, 0, 0]),
                                   np.array([0, 0, 1.0]), np.array([1.0, 0, 0])))
        table.move_to(math.radians(90 + 50.45), axis=0)        # inner axis polar
        table.servo_from(drv.device("gyro"), axis=1, lock_window=60.0)
        tt2 = bridge.rig.positioners["tt2"]
        assert 1 in tt2.servos and table.servo_locked(1)
        drv.safe_state()
        assert not tt2.servos
        assert np.all(np.abs(tt2.state[:, 1]) < 1e-12)        # both axes at rest
        cmds = [e["command"] or "" for e in drv.transactions()]
        ext = max(i for i, c in enumerate(cmds) if c.startswith(":mode:external"))
        assert any(c.startswith(":mode:rate 2") for c in cmds[ext:])
        assert any(c.startswith(":interlock:open 2") for c in cmds[ext:])
