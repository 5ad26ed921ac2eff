"""`orient` resolved through the kinematics of 1- and 2-axis positioners (conventions §5.9)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from inertest_dsl.check import check_source
from inertest_dsl.executor import Executor
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from rigs.fmu.rig import FmuRig

REPO = Path(__file__).resolve().parents[2]
G = 9.8107

RIG = f"""
[site]
latitude = "50.45 deg"
gravity = "{G} m/s^2"

[devices.t2]
kind = "table_2axis"
axes = 2
fmu = "positioner"
[devices.t2.envelope]
angle = ["-1e6 deg", "1e6 deg"]
rate = "100 deg/s"
accel = "100 deg/s^2"

[devices.imu1]
kind = "imu"
fmu = "imu_triads"
truth = "{REPO}/rigs/truth/imu_nominal.toml"

[roles]
t = "t2"
imu = "imu1"
"""


def _method(orient: str) -> str:
    return f"""
method "orient"
version 1.0.0
purpose "orientation by inverse kinematics"
dut imu {{ model "X" serial required }}
rig {{ t : table_2axis(axes: 2)  imu : imu }}
setup {{ mount dut on t: z along up, x along east }}
sequence {{
  orient dut {orient}
  record imu.accel for 1 s as position(n: 1)
}}
"""


def _plan(tmp_path, orient: str):
    p = tmp_path / "rig.toml"
    p.write_text(RIG)
    rig = load_rig(p)
    res = check_source(SourceText("m.itm", _method(orient)), rig)
    return res, rig


def _f(res) -> np.ndarray:
    rec = next(s for s in res.plan.sequence if s.op == "record")
    return np.array([rec.nominal["f_x"], rec.nominal["f_y"], rec.nominal["f_z"]]) / G


def test_gravity_only_target_on_a_two_axis_table(tmp_path):
    res, _ = _plan(tmp_path, "x up")
    assert res.ok, res.sink.render()
    assert np.allclose(_f(res), [1, 0, 0], atol=1e-9)


def test_full_target_on_a_two_axis_table(tmp_path):
    res, _ = _plan(tmp_path, "{ -y: up, x: east }")
    assert res.ok, res.sink.render()
    assert np.allclose(_f(res), [0, -1, 0], atol=1e-9)


def test_tilt_about_a_body_axis(tmp_path):
    res, _ = _plan(tmp_path, "tilt 30 deg about y from z up")
    assert res.ok, res.sink.render()
    s, c = math.sin(math.radians(-30)), math.cos(math.radians(-30))
    assert np.allclose(_f(res), [s, 0, c], atol=1e-9)


def test_unreachable_full_target_on_a_dividing_head():
    rig = load_rig(REPO / "examples/rigs/virtual.toml")
    method = """
method "orient"
version 1.0.0
purpose "unreachable"
dut imu { model "X" serial required }
rig { head : dividing_head(axes: 1)  imu : imu }
setup { mount dut on head: x along spindle, z along zero_mark }
sequence { orient dut x up, y north }
"""
    res = check_source(SourceText("m.itm", method), rig)
    assert "E270" in res.sink.codes()


def test_dry_run_reads_the_orientation(tmp_path):
    res, rig = _plan(tmp_path, "x up")
    fmu = FmuRig(rig, seed=1)
    try:
        r = Executor(res.plan, fmu).run()
    finally:
        fmu.close()
    assert r.status == "completed", r.fault
    row = r.readings[0].row
    truth = fmu.truth["imu1"]
    expected = truth["B_a_1"] + truth["K_11"] * G
    assert abs(row["accel_x"] - expected) < 5 * row["accel_x_u"] + 1e-6


# --- regression: a positioner without a kinematic chain made scipy's 'lm' raise ValueError
# (its start pose had more angles than the orientation gives residuals)
@pytest.mark.parametrize("n_axes", [4, 7, 8])
@pytest.mark.parametrize("orient", ["x up", "{ -y: up, x: east }"])
def test_orient_on_a_positioner_without_a_chain_is_a_located_error(tmp_path, n_axes, orient):
    p = tmp_path / "rig.toml"
    p.write_text(RIG.replace("axes = 2", f"axes = {n_axes}"))
    method = _method(orient).replace("axes: 2", f"axes: {n_axes}")
    res = check_source(SourceText("m.itm", method), load_rig(p))
    assert not res.ok
    text = res.sink.render()
    assert "m.itm:9:3: error E270" in text and f"{n_axes} axes" in text, text


def test_solve_orientation_with_fewer_residuals_than_axes():
    """A redundant chain (gravity-only target: 3 residuals, 4 or 5 axes) is solved, not raised."""
    from inertest_dsl import kinematics as K

    chain = [np.array(v, float) for v in ([0, 0, 1], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 0])]
    for n in (4, 5):
        phi = K.solve_orientation(chain[:n], np.eye(3),
                                  [(np.array([1.0, 0, 0]), np.array([0, 0, 1.0]))], [0.0] * n)
        assert phi is not None and len(phi) == n
        assert np.allclose(K.chain(chain[:n], phi, np.eye(3)) @ [1, 0, 0], [0, 0, 1], atol=1e-9)
    with pytest.raises(ValueError, match="start angles"):
        K.solve_orientation(chain[:2], np.eye(3), [(np.eye(3)[0], np.eye(3)[2])], [0.0] * 3)
