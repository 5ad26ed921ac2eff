"""Spec errata at the dry-run level: the estimators implement the corrected forms, and the printed
(textbook) formulas, applied to the very readings of the same dry run, give the wrong result.

* 30-imu Part 5 #1, eq. 4.10: printed k_jm formulas return -K.
* 30-imu Part 5 #2, eq. 4.15: printed l_j1 (general and 45 deg forms) differ from the truth.
* 10-accel §2.4.2, eqs. 2.76-2.77: unsigned root for k_xy when C3 < 0 (negative K_ip).
* 10-accel §2.4.3, eq. 2.83: lower-segment scale-factor slope with dT1 = T_H - T1.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

AXES = "xyz"
HEAD = "average: 5 s, settle: 0.1 s, rate: 360 deg/s"


def _channels(reading):
    return np.array([reading.row[f"accel_{j}"] for j in AXES])


@pytest.fixture(scope="module")
def head_imu(kit, tmp_path_factory):
    return kit.write_rig(tmp_path_factory.mktemp("errata_imu"), ["head", "imu"])


@pytest.mark.parametrize("noise", [False, True])
def test_eq_4_10_sign(kit, head_imu, noise):
    rig = head_imu
    plan = kit.compile_plan(kit.method_text(["head", "imu"], f"  cal = imu.accel_triad_8pos(head: head, imu: imu, {HEAD})"), rig)
    t = kit.imu_truth(np.random.default_rng(41), noise=noise)
    # cross couplings of both signs and well above the noise
    t.update(K_12=3e-4, K_13=-2e-4, K_21=-2.5e-4, K_23=1.5e-4, K_31=2e-4, K_32=-3e-4)
    r = kit.dry_run(plan, rig, {"imu1": t}, seed=3)
    est = r.estimates["cal"]
    K = np.array([[t[f"K_{i}{j}"] for j in (1, 2, 3)] for i in (1, 2, 3)])
    Khat = np.array([[est.parameters[f"scale_factor_{a}" if a == b else f"cross_coupling_{a}{b}"].value
                      for b in AXES] for a in AXES])
    assert np.array_equal(np.sign(Khat), np.sign(K))
    U = np.array([_channels(rd) for rd in r.readings[:8]])  # positions 1..8 (row p-1)
    g = rig.site.gravity
    U1, U2, U3, U4, U5, U6, U7, U8 = U
    printed = np.column_stack([(U6 - U8) / (2 * g), (U4 - U2) / (2 * g), (U3 + U7 - U1 - U5) / (4 * g)])
    corrected = np.column_stack([(U8 - U6) / (2 * g), (U2 - U4) / (2 * g), (U1 + U5 - U3 - U7) / (4 * g)])
    if noise:
        u = np.array([[est.parameters[f"scale_factor_{a}" if a == b else f"cross_coupling_{a}{b}"].u
                       for b in AXES] for a in AXES])
        assert np.all(np.abs(printed + K) < 4 * u)
        # the LS (weighted, with the closure reading) and the corrected closed form agree within u
        assert np.all(np.abs(corrected - Khat) < 2 * u)
    else:
        np.testing.assert_allclose(printed, -K, rtol=1e-9, atol=1e-13)
        np.testing.assert_allclose(corrected, K, rtol=1e-9, atol=1e-13)
        np.testing.assert_allclose(Khat, K, rtol=1e-9, atol=1e-13)


def test_eq_4_15_lj1(kit, head_imu):
    rig = head_imu
    plan = kit.compile_plan(kit.method_text(["head", "imu"], f"  cal = imu.pendulous_triad_11pos(head: head, imu: imu, {HEAD})"), rig)
    t = kit.imu_truth(np.random.default_rng(43), noise=False, products=True)
    r = kit.dry_run(plan, rig, {"imu1": t}, seed=4)
    est = r.estimates["cal"]
    assert r.readings[-1].row["mounting"] == "C"  # position 11 is the last reading
    U11 = _channels(r.readings[-1])
    g, d = rig.site.gravity, math.radians(45.0)
    s, c = math.sin(d), math.cos(d)
    for i, j in enumerate(AXES):
        B = est.parameters[f"bias_{j}"].value
        k1, k2, k3 = (est.parameters[f"scale_factor_{j}" if j == m else f"cross_coupling_{j}{m}"].value
                      for m in AXES)
        truth = t[f"M_{i + 1}1"]
        corrected = 2 / (g**2 * math.sin(2 * d)) * (U11[i] - B - k1 * g * s - k2 * g * c)
        printed = -2 / (g**2 * math.sin(2 * d)) * (U11[i] - B + k1 * g * s - k3 * g * c)
        printed45 = -2 / g**2 * (U11[i] - B - math.sqrt(2) / 2 * g * (k1 + k3))
        lhat = est.parameters[f"cross_product_{j}_xy"].value
        assert lhat == pytest.approx(truth, rel=1e-9)
        assert corrected == pytest.approx(truth, rel=1e-9)
        assert abs(printed - truth) > 10 * abs(truth) * 1e-3 + 1e-9
        assert abs(printed45 - truth) > 10 * abs(truth) * 1e-3 + 1e-9
        assert abs(printed - printed45) > 1e-9  # the two printed forms disagree as well


@pytest.mark.parametrize("noise", [False, True])
def test_sequential_rotations_signed_branch(kit, tmp_path, noise):
    rig = kit.write_rig(tmp_path, ["head", "meter"])
    plan = kit.compile_plan(kit.method_text(
        ["head", "meter"], "  cal = accel.sequential_rotations(head: head, meter: meter, delta: 30 deg, "
        "dwell: 5 s, settle: 0.1 s, rate: 360 deg/s)", dut="accelerometer"), rig)
    t = kit.accel_truth(np.random.default_rng(45), noise=noise, K_ip=-3e-4)
    est = kit.dry_run(plan, rig, {"ak10": t}, seed=6).estimates["cal"]
    truth = kit.accel_expected(t)["vibropendulous_x"]
    assert truth < 0
    C3, C4 = est.parameters["fourier_C3"].value, est.parameters["fourier_C4"].value
    assert C3 < 0
    g = rig.site.gravity
    textbook = 2 / g**2 * math.hypot(C3, C4)  # unsigned root (eqs. 2.76-2.77)
    signed = est.parameters["vibropendulous_x"]
    assert textbook > 0 and signed.value < 0
    if noise:
        assert abs(signed.value - truth) < 4 * signed.u
        assert abs(textbook - truth) > 10 * signed.u
    else:
        assert signed.value == pytest.approx(truth, rel=1e-9)
        assert textbook == pytest.approx(-truth, rel=1e-9)


def test_piecewise_lower_segment_sign(kit, tmp_path):
    rig = kit.write_rig(tmp_path, ["chamber", "head", "meter"])
    plan = kit.compile_plan(kit.method_text(
        ["chamber", "head", "meter"], "  tc = thermal.accel_piecewise(chamber: chamber, head: head, "
        "meter: meter, T_1: -15 degC, T_2: 65 degC, ramp: 600 K/min, tolerance: 1e-9 K, window: 10 s, "
        "timeout: 4 h, dwell: 5 s, settle: 0.1 s)", dut="accelerometer"), rig)
    b1, b2 = -4e-5, 6e-5
    t = kit.accel_truth(None, noise=False, tau_th=2.0, T_sensor_noise=0.0, bias_tempco_below=3e-5,
                        bias_tempco_above=7e-5, scale_factor_tempco_rel_below=b1,
                        scale_factor_tempco_rel_above=b2)
    r = kit.dry_run(plan, rig, {"ak10": t}, seed=7)
    est = r.estimates["tc"]
    TH, T1 = 298.15, 258.15
    inner = [(e.extra["T_dut"], e) for _, _, e in r.estimate_log if e.procedure == "accel.tumble_2pos"]
    kH = inner[0][1].parameters["scale_factor_x"].value
    TT1, e1 = next((T, e) for T, e in inner if T < TH - 1)
    k1 = e1.parameters["scale_factor_x"].value
    assert TT1 == pytest.approx(T1, abs=1e-6)
    two_point = (k1 - kH) / ((TT1 - TH) * kH)  # slope with respect to (T - T_H): the spec's form
    printed = (k1 - kH) / ((TH - TT1) * kH)  # the textbook's dT1 = T_H - T1
    got = est.parameters["scale_factor_tempco_rel_below_x"].value
    assert got == pytest.approx(b1, rel=1e-9)
    assert two_point == pytest.approx(b1, rel=1e-9)
    assert printed == pytest.approx(-b1, rel=1e-9)
    assert est.parameters["scale_factor_tempco_rel_above_x"].value == pytest.approx(b2, rel=1e-9)
