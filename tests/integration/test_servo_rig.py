"""Servo mode on the FMU rig: crossings follow the exact servo rate, any motion command or the
safe state leaves servo mode, and a run that aborts in servo mode ends with the axis at rest."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "verification"))
import floated_kit as FK  # noqa: E402

from inertest_dsl import kinematics as K  # noqa: E402


@pytest.fixture()
def servo_rig(tmp_path):
    from rigs.fmu.rig import FmuRig

    rf = FK.write_rig(tmp_path)
    rig = FmuRig(rf, truth={"fg1": FK.truth(None, noise=False)})
    pos = rig.positioners["tt2"]
    C_b_p = K.triad(np.array([0, 1.0, 0]), np.array([1.0, 0, 0]), np.array([0, 0, 1.0]),
                    np.array([1.0, 0, 0]))
    rig.mount("table", C_b_p)
    pos.move_to(math.radians(90 + 50.45), axis=0)  # inner axis polar, pointing south and down
    yield rig, pos
    rig.close()


def test_crossings_match_the_exact_servo_rate(servo_rig):
    rig, pos = servo_rig
    t = FK.truth(None, noise=False)
    pos.servo_from(rig.device("gyro"), axis=1)
    pos.crossing_events(math.radians(10), 0.0, axis=1)
    rig.advance(30000.0)
    ev = pos.read_crossings(1)
    assert len(ev) >= 10 and all(e[3] == 1 for e in ev)
    # position S: IA = -p, f = (g c sin a, -g s, -g c cos a), a' = U - w*(a)
    lat, g = math.radians(50.45), 9.8107
    s, c = math.sin(lat), math.cos(lat)

    def rate(a):
        fO, fI, fS = g * c * math.sin(a), -g * s, -g * c * math.cos(a)
        w = (t["w0"] + t["kO"] * fO + t["kI"] * fI + t["kS"] * fS + t["kOS"] * fO * fS
             + t["kSS"] * fS ** 2 + t["kIO"] * fI * fO + t["kII"] * fI ** 2 + t["kIS"] * fI * fS)
        return K.EARTH_RATE - w

    x, wq = np.polynomial.legendre.leggauss(20)
    for e0, e1 in zip(ev[:-1], ev[1:]):
        a0, a1 = e0[1], e1[1]
        dt = sum(wi * 0.5 * (a1 - a0) / rate(0.5 * (a0 + a1) + 0.5 * (a1 - a0) * xi)
                 for xi, wi in zip(x, wq))
        assert e1[2] - e0[2] == pytest.approx(dt, rel=1e-10)


@pytest.mark.parametrize("leave", ["stop", "move", "rate", "safe_state"])
def test_motion_commands_and_safe_state_leave_servo_mode(servo_rig, leave):
    rig, pos = servo_rig
    gyro = rig.instruments["fg1"]
    pos.servo_from(rig.device("gyro"), axis=1)
    assert pos.servo_locked() and gyro.fmu.getter("mode") is not None
    {"stop": lambda: pos.stop(1), "move": lambda: pos.move_to(0.0, axis=1),
     "rate": lambda: pos.set_rate(0.01, axis=1), "safe_state": rig.safe_state}[leave]()
    assert not pos.servo_locked()
    if leave in ("stop", "safe_state"):
        assert abs(pos.rate(1)) < 1e-12


def test_a_run_aborted_in_servo_mode_ends_at_rest(tmp_path):
    """A crossing record whose timeout passes aborts; the safe state stops the servo axis."""
    from inertest_dsl.api import run_method
    from inertest_dsl.check import check_source
    from inertest_dsl.source import SourceText
    from rigs.fmu.rig import FmuRig

    rf = FK.write_rig(tmp_path)
    body = ("  mount dut on table: y along spindle, x along east\n"
            "  orient dut {y: polar_south, x: east}\n  table.servo from gyro.u_po\n"
            "  record crossings of table every 10 deg over 360 deg timeout 25 h as "
            "servo(position: \"S\")")
    text = FK.method("x").replace("  r = x\n", body + "\n")
    res = check_source(SourceText("abort.itm", text), rf)
    assert res.plan is not None, res.sink.render()
    # a drift of -5 deg/h slows the table to ~10 deg/h: 360 deg need 36 h > the 25 h timeout
    fr = FmuRig(rf, truth={"fg1": FK.truth(None, noise=False, w0=5 * FK.D)})
    try:
        r = run_method(res.plan, fr, dut={"serial": "x"}, keep_raw=False)
        pos = fr.positioners["tt2"]
        assert r.status == "aborted" and "timeout" in (r.fault or "")
        assert not pos.servo_locked() and abs(pos.rate(1)) < 1e-12
        assert pos.readers == {}
    finally:
        fr.close()
