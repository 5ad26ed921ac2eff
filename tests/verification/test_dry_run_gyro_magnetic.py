"""Closed-loop dry runs of emc.gyro_magnetic: floated gyro in torque feedback inside the
Helmholtz coils (positioner + helmholtz + floated_gyro FMUs), the field held in case axes.

Noise-free: the sensitivity vector, the even term and every shift exact, a drift ramp removed
by the bracketing (and reported as a trend); with noise: a seeded Monte-Carlo coverage
(INERTEST_GYROENV_MC=200 in `make verify`); estimator guards on synthetic rows.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import gyroenv_kit as K
from inertest_dsl.errors import ProcedureError
from stdlib_procedures.gyro_magnetic import gyro_magnetic

CALL = ("emc.gyro_magnetic(servo_table: table, coils: coils, fgyro: gyro, dwell: {d}, "
        "baseline: {d}, settle: 1 s, warmup: 1 s)")
MAG = {"mag_sens_bias_x": "mag_s_O", "mag_sens_bias_y": "mag_s_I",
       "mag_sens_bias_z": "mag_s_S", "mag_sens_bias_quad": "mag_quad"}


def sens(rng=None) -> dict:
    s = dict(mag_s_O=2e-3, mag_s_I=-1e-3, mag_s_S=5e-4, mag_quad=0.3)  # rad/s/T, rad/s/T^2
    if rng is not None:
        s = {k: v * rng.uniform(0.5, 1.5) * rng.choice([-1.0, 1.0]) for k, v in s.items()}
    return s


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    return K.write_rig(tmp_path_factory.mktemp("gmag"), "magnetic")


def test_noise_free_exact_with_a_drift_ramp(rig):
    plan = K.plan_for(rig, "magnetic", CALL.format(d="5 s"))
    t = K.truth(None, noise=False, drift_R=1e-11, **sens())
    est = K.dry_run(plan, rig, t)
    for n, k in MAG.items():
        assert est.parameters[n].value == pytest.approx(t[k], rel=1e-10), n
    B = 1e-3  # the largest field of the default list
    want = {"x": t["mag_s_O"], "y": t["mag_s_I"], "z": t["mag_s_S"]}
    for ax, s in want.items():
        assert est.parameters[f"mag_shift_bias_{ax}p"].value == pytest.approx(
            s * B + t["mag_quad"] * B * B, rel=1e-9)
        assert est.parameters[f"mag_shift_bias_{ax}n"].value == pytest.approx(
            -s * B + t["mag_quad"] * B * B, rel=1e-9)
    assert est.parameters["mag_sens_bias_max"].value == pytest.approx(
        float(np.linalg.norm([t["mag_s_O"], t["mag_s_I"], t["mag_s_S"]])), rel=1e-10)
    assert any("drift trend" in w for w in est.warnings)  # the ramp is seen, and removed


def test_no_field_sensitivity_reads_zero(rig):
    plan = K.plan_for(rig, "magnetic", CALL.format(d="5 s"))
    est = K.dry_run(plan, rig, K.truth(None, noise=False))
    for n in MAG:
        assert abs(est.parameters[n].value) < 1e-18, n


def _mc(rig, n: int, seed0: int) -> float:
    plan = K.plan_for(rig, "magnetic", CALL.format(d="20 s"))
    zs = []
    for k in range(n):
        rng = np.random.default_rng(seed0 + k)
        t = K.truth(rng, **sens(rng))
        zs.append(K.normalised_errors(K.dry_run(plan, rig, t, seed=seed0 + k), t, MAG))
    assert max(abs(v) for z in zs for v in z.values()) < 4.5
    return K.coverage(zs)


def test_seeded_monte_carlo(rig):
    assert _mc(rig, 10, 300) >= 0.85


@pytest.mark.skipif(not os.environ.get("INERTEST_GYROENV_MC"),
                    reason="coverage run: INERTEST_GYROENV_MC=200 (make verify)")
def test_coverage_200(tmp_path):
    n = int(os.environ["INERTEST_GYROENV_MC"])
    cov = _mc(K.write_rig(tmp_path, "magnetic"), n, 20_000)
    print(f"emc.gyro_magnetic k=2 coverage over {n} runs x 4 outputs: {cov:.3f}")
    assert 0.92 <= cov <= 0.98


def _rows(states, y=None):
    rows = [dict(phase="off", axis="none", sign=0, field=0.0)]
    for ax, s, B in states:
        rows += [dict(phase="on", axis=ax, sign=s, field=B),
                 dict(phase="off", axis=ax, sign=s, field=B)]
    sv = np.array([2e-3, -1e-3, 5e-4])
    for r in rows:
        b = np.zeros(3)
        if r["phase"] == "on":
            b["xyz".index(r["axis"])] = r["sign"] * r["field"]
        r["i_tm"] = float(sv @ b) / -0.04
        r["i_tm_u"] = 1e-9
    return rows


def test_one_polarity_cannot_give_the_even_term():
    est = gyro_magnetic(_rows([("x", 1, 1e-3), ("y", 1, 1e-3), ("z", 1, 1e-3)]),
                        torquer_scale=-0.04)
    assert any("even |B|^2 term is not determined" in w for w in est.warnings)
    assert est.parameters["mag_sens_bias_x"].value == pytest.approx(2e-3, rel=1e-9)


def test_coplanar_fields_are_refused():
    with pytest.raises(ProcedureError, match="non-coplanar"):
        gyro_magnetic(_rows([("x", 1, 1e-3), ("x", -1, 1e-3), ("y", 1, 1e-3),
                             ("y", -1, 1e-3)]), torquer_scale=-0.04)


# ---------------------------------------------------------------- full test rotation
ROT = ("emc.gyro_magnetic(servo_table: table, coils: coils, fgyro: gyro, dwell: {d}, "
       "baseline: {d}, settle: 0.5 s, warmup: 1 s, rotation: true, fields: [1 mT], "
       "angles: [0 deg, 72 deg, 144 deg, 216 deg, 288 deg]{x})")
DC = [f"mag_dC{j}_{s}" for j in range(1, 5) for s in ("xp", "xn", "yp", "yn", "zp", "zn")]


def test_rotation_noise_free_exact_with_g_harmonics_and_a_ramp(rig):
    """Each series a test rotation (OA polar): the g-dependent drift fills C1..C4 of every
    series and cancels in the harmonic shifts (the field is held in case axes: dC1..dC4 = 0);
    s, the even term and each shift exact; a drift ramp removed by the bracketing."""
    plan = K.plan_for(rig, "magnetic", ROT.format(d="2 s", x=""))
    t = K.truth(None, noise=False, drift_R=1e-11, **sens())
    est = K.dry_run(plan, rig, t)
    assert est.extra["test_rotation"] is True
    for n, k in MAG.items():
        assert est.parameters[n].value == pytest.approx(t[k], rel=1e-10), n
    for ax, s in {"x": t["mag_s_O"], "y": t["mag_s_I"], "z": t["mag_s_S"]}.items():
        assert est.parameters[f"mag_shift_bias_{ax}p"].value == pytest.approx(
            s * 1e-3 + t["mag_quad"] * 1e-6, rel=1e-9)
    shift = abs(t["mag_s_O"]) * 1e-3  # the C0 shifts are ~1e-6 rad/s; the g harmonics cancel
    for n in DC:
        assert abs(est.parameters[n].value) < 1e-8 * shift, n


def test_rotation_field_uniformity_flag_and_type_b(rig):
    """5 cm about the centre of 0.3 m coils: 144/125 (1/6)^4 = 8.9e-4; flagged against a 1e-4
    need, and its rectangular u in s."""
    x = ", coil_radius: 0.3 m, dut_radius: 0.05 m, uniformity: 1e-4"
    plan = K.plan_for(rig, "magnetic", ROT.format(d="2 s", x=x))
    t = K.truth(None, noise=False, **sens())
    est = K.dry_run(plan, rig, t)
    fu = est.extra["field_uniformity"]
    assert fu["nonuniformity"] == pytest.approx(144 / 125 / 6 ** 4, rel=1e-12)
    assert "field_not_uniform" in est.flags
    assert any("varies by" in w for w in est.warnings)
    p = est.parameters["mag_sens_bias_x"]
    assert p.u == pytest.approx(abs(t["mag_s_O"]) * fu["nonuniformity"] / np.sqrt(3), rel=1e-6)
    q = est.parameters["mag_sens_bias_quad"]
    assert q.u == pytest.approx(2 * abs(t["mag_quad"]) * fu["nonuniformity"] / np.sqrt(3),
                                rel=1e-6)
    est = K.dry_run(K.plan_for(rig, "magnetic", ROT.format(d="2 s", x=x.replace("1e-4", "1e-3"))),
                    rig, t)
    assert "field_not_uniform" not in est.flags


def test_harmonic_shifts_on_synthetic_rotations():
    """A field that changes the g-dependent harmonics: dC1..dC4 of each state recovered."""
    a = np.radians(np.arange(0, 360, 45.0))
    base = np.array([1e-6, 2e-6, -1e-6, 5e-7, 3e-7])  # C0..C4 of the g-dependent drift
    sv = np.array([2e-3, -1e-3, 5e-4])
    dC = {"x": [4e-8, -2e-8, 1e-8, 3e-8], "y": [0, 5e-8, 0, -1e-8], "z": [1e-8] * 4}
    A = np.column_stack([np.ones_like(a), np.sin(a), np.cos(a), np.sin(2 * a), np.cos(2 * a)])
    rows = []

    def series(phase, ax, sg, B, extra=np.zeros(5)):
        C = base + extra
        for ang, yv in zip(a, A @ C):
            rows.append(dict(phase=phase, axis=ax, sign=sg, field=B, angle=float(ang),
                             i_tm=float(yv) / -0.04, i_tm_u=1e-9))

    series("off", "none", 0, 0.0)
    for ax in "xyz":
        for sg in (1, -1):
            Bv = np.zeros(3)
            Bv["xyz".index(ax)] = sg * 1e-3
            ext = np.array([float(sv @ Bv)] + [sg * v for v in dC[ax]])
            series("on", ax, sg, 1e-3, ext)
            series("off", ax, sg, 1e-3)
    est = gyro_magnetic(rows, torquer_scale=-0.04)
    for ax in "xyz":
        for sg, tag in ((1, "p"), (-1, "n")):
            for j in range(1, 5):
                p = est.parameters[f"mag_dC{j}_{ax}{tag}"]
                assert p.value == pytest.approx(sg * dC[ax][j - 1], abs=1e-15), (ax, tag, j)
                assert 0 < p.u < 1e-9
    assert est.parameters["mag_sens_bias_y"].value == pytest.approx(-1e-3, rel=1e-9)


def _mc_rotation(rig, n: int, seed0: int) -> float:
    plan = K.plan_for(rig, "magnetic", ROT.format(d="4 s", x=""))
    zs = []
    for k in range(n):
        rng = np.random.default_rng(seed0 + k)
        t = K.truth(rng, **sens(rng))
        est = K.dry_run(plan, rig, t, seed=seed0 + k)
        z = K.normalised_errors(est, t, MAG)
        z.update({n_: est.parameters[n_].value / est.parameters[n_].u for n_ in DC})
        zs.append(z)
    assert max(abs(v) for z in zs for v in z.values()) < 4.5
    return K.coverage(zs)


def test_seeded_monte_carlo_rotation(rig):
    assert _mc_rotation(rig, 4, 500) >= 0.85


@pytest.mark.skipif(not os.environ.get("INERTEST_GYROENV_MC"),
                    reason="coverage run: INERTEST_GYROENV_MC=200 (make verify)")
def test_coverage_200_rotation(tmp_path):
    n = int(os.environ["INERTEST_GYROENV_MC"])
    cov = _mc_rotation(K.write_rig(tmp_path, "magnetic"), n, 40_000)
    print(f"emc.gyro_magnetic test rotation: k=2 coverage over {n} runs x 28 outputs "
          f"(s, q, 24 dC): {cov:.3f}")
    assert 0.92 <= cov <= 0.98
