"""Centrifuge, Helmholtz coils and supply on the FMU rig: closed forms through the real FMUs.

A noise-free accelerometer (k1 = 1 V/(m/s^2), K0 = 0, no misalignment) reads its IA specific
force directly, so the arm kinematics (+w^2 R toward the spin axis, w_dot R along the motion,
+g along the spin axis), the radius error, the body-fixed coil field and the supply voltage are
checked against their closed forms.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl import kinematics as K
from inertest_dsl.errors import CapabilityError
from inertest_dsl.rigfile import load_rig
from tests.rig_sections import (accelerometer, centrifuge, dividing_head, helmholtz, power_supply,
                                 rig_text, site)

G = 9.8107


def rig_toml(dR: float, Bamb: float) -> str:
    return rig_text("exciter test", [
        site(gravity_u=None, azimuth=None), dividing_head(settle=None),
        centrifuge(radius=0.8, rate="600 rpm", acceleration="60 g", accel="5 rad/s^2",
                   parameters={"par_radius_error": dR}),
        helmholtz(constants=(1e-4, 2e-4, 1e-4), parameters={"par_B_amb_3": Bamb}),
        power_supply(),
        accelerometer("ak1", input_range=None, sample_rate=None, parameters={
            "k1": 1.0, "K0": 0.0, "allan_N": 0.0, "mag_sens_bias_x": 100.0,
            "supply_sens_bias": 0.01, "V_nom": 15.0})],
        {"head": "odg5", "arm": "cf1", "coils": "hc1", "supply": "ps1", "meter": "ak1.u"})

INWARD_SPIN = K.triad(np.array([1.0, 0, 0]), np.array([0, 0, 1.0]),
                      np.array(K.ARM_DIRECTIONS["inward"]), np.array(K.ARM_DIRECTIONS["spin"]))


@pytest.fixture
def rig(tmp_path):
    def make(dR: float = 0.0, Bamb: float = 0.0):
        from rigs.fmu.rig import FmuRig

        p = tmp_path / "rig.toml"
        p.write_text(rig_toml(dR, Bamb), encoding="utf-8")
        r = FmuRig(load_rig(p), seed=1)
        opened.append(r)
        return r

    opened: list = []
    yield make
    for r in opened:
        r.close()


def _u(rig, seconds: float = 0.2) -> float:
    """Mean reading after 2 s: the DUT's own second-order dynamics settle after each change."""
    rig.advance(2.0, 0.1)
    return float(np.mean(rig.device("meter").acquire(seconds).channels["u"]))


def test_arm_kinematics_closed_form():
    """f^c = (-w^2 R, w_dot R, g): an inward IA reads +w^2 R, along-motion w_dot R, spin +g."""
    f, w, C = K.centrifuge_pose(10.0, 2.0, 0.5, 0.3, INWARD_SPIN, G, 0.0)
    assert f == pytest.approx([50.0, -1.0, G], abs=1e-12)  # y = -x cross z: against the motion
    assert w[2] == pytest.approx(10.0, abs=1e-3)
    assert np.allclose(C @ C.T, np.eye(3), atol=1e-14)
    # a counter-rotating stage at -w cancels the arm rate seen by the sensor
    _, w2, _ = K.centrifuge_pose(10.0, 0.0, 0.5, 0.3, np.eye(3), G, 0.0, stage_angle=-0.3,
                                 stage_rate=-10.0)
    assert abs(w2[2]) < 1e-3


def test_spin_schedule_is_computed_never_printed():
    """The standard series at R = 1 m: w = sqrt(a/R) exactly, n = 60 w / 2 pi (errata: the
    textbook's printed rpm of the top level is slightly high)."""
    levels = [5e3, 1e4, 2e4, 4e4, 6e4, 8e4, 1e5]
    for a, w, n in K.spin_table(levels, 1.0):
        assert w == math.sqrt(a)
        assert n == 60.0 * math.sqrt(a) / (2 * math.pi)
    assert K.spin_table([1e5], 1.0)[0][2] == pytest.approx(3019.75, abs=0.005)


def test_dut_on_the_arm_reads_w2R_and_the_radius_error(rig):
    r = rig(dR=0.004)
    r.mount("arm", INWARD_SPIN)
    arm = r.device("arm")
    assert _u(r) == pytest.approx(0.0, abs=1e-12)
    w = math.sqrt(20 * 9.80665 / 0.8)
    arm.set_rate(w)
    assert arm.rate_stable()
    assert _u(r) == pytest.approx(w * w * 0.804, rel=1e-12)  # true radius R + dR
    assert r.device("arm").rate() == pytest.approx(w, rel=1e-12)
    arm.stop()
    assert arm.settled() and _u(r) == pytest.approx(0.0, abs=1e-9)


def test_tangential_acceleration_on_the_ramp(rig):
    r = rig()
    C = K.triad(np.array([1.0, 0, 0]), np.array([0, 0, 1.0]),
                np.array(K.ARM_DIRECTIONS["along_motion"]), np.array(K.ARM_DIRECTIONS["spin"]))
    r.mount("arm", C)
    r.device("arm").fmu.set(cmd_mode=1, cmd_rate=40.0)
    r.advance(1.0, 0.1)  # mid-ramp at 5 rad/s^2 (the ramp lasts 8 s)
    assert r.device("arm").rate_stable() is False
    assert _u(r, 0.5) == pytest.approx(5.0 * 0.8, rel=1e-9)


def test_field_is_held_fixed_in_body_axes(rig):
    """1 mT along body x: the DUT reads s_B,x B whatever the head angle (the currents follow)."""
    r = rig()
    r.mount("head", np.eye(3))
    coils = r.device("coils")
    coils.excite("field", {"field": 1e-3, "axis": [1.0, 0.0, 0.0]})
    u0 = _u(r)
    g_x = r._pose()[0][0][0]
    assert u0 == pytest.approx(g_x + 100.0 * 1e-3, abs=1e-12)
    head = r.device("head")
    for angle in (math.pi / 2, math.pi, -math.pi / 3):
        head.move_to(angle)
        g_x = r._pose()[0][0][0]
        assert _u(r) == pytest.approx(g_x + 0.1, abs=1e-12)
    coils.off()
    assert _u(r) == pytest.approx(r._pose()[0][0][0], abs=1e-12)


def test_residual_ambient_field_reaches_the_dut(rig):
    r = rig(Bamb=5e-5)
    C = K.triad(np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([0, 0, 1.0]),
                np.array([1.0, 0, 0]))  # body x up, y east: not on a positioner
    r.mount("none", C)
    assert _u(r) == pytest.approx(G + 100.0 * 5e-5, abs=1e-12)


def test_supply_voltage_off_and_safe_level(rig):
    r = rig()
    r.mount("head", np.eye(3))
    base = _u(r)
    sup = r.device("supply")
    sup.excite("voltage", {"voltage": 16.0})
    assert _u(r) == pytest.approx(base + 0.01, abs=1e-12)
    sup.off()
    assert _u(r) == 0.0
    r.safe_state()
    assert _u(r) == pytest.approx(base, abs=1e-12)


def test_unknown_excitation_and_safe_state(rig):
    r = rig()
    with pytest.raises(CapabilityError, match="cannot 'sine'"):
        r.device("coils").excite("sine", {"frequency": 10.0})
    r.mount("arm", INWARD_SPIN)
    r.device("arm").fmu.set(cmd_mode=1, cmd_rate=10.0)
    r.device("coils").excite("field", {"field": 1e-3, "axis": [0.0, 0.0, 1.0]})
    r.advance(1.0, 0.1)
    r.safe_state()
    assert r.device("arm").settled()
    assert np.allclose(r.device("coils").B_lab, 0.0)
    r.safe_state()  # idempotent
