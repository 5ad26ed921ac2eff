"""Closed-loop dry runs of the g-drift schemes with chaining: imu.gyro_triad_rates on the rate
table gives S, imu.gyro_g_drift_8pos and imu.gyro_g2_drift_11pos on the dividing head take it
(``rates: gyr``, or a previous run's results file) with its covariance; errata 3 and 4 of the
textbook's chapter 4 as regressions; check-time errors of the estimate inputs (E310-E314).

``INERTEST_DTGIMU_MC=200`` runs the coverage Monte Carlo (make verify); the suite runs a small
seeded set.
"""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from inertest_dsl.check import check_source
from inertest_dsl.source import SourceText
from stdlib_procedures.imu_gdrift import closed_form_8pos, closed_form_g2, l21_45deg

AXES = "xyz"
PR = ("xy", "yz", "zx")
FAST = "average: 5 s, settle: 0.1 s, rate: 360 deg/s"
# zero-mean rates per series: the per-series g-drift offsets go to the bias, not into S
RATES = ("  gyr = imu.gyro_triad_rates(table: table, imu: imu, rates: [72 deg/s, -72 deg/s, "
         "216 deg/s, -216 deg/s], average: 5 s, settle: 0.1 s)\n")
SEQ = (RATES + f"  gd = imu.gyro_g_drift_8pos(head: head, imu: imu, rates: gyr, {FAST})\n"
       f"  g2 = imu.gyro_g2_drift_11pos(head: head, imu: imu, rates: gyr, {FAST})\n"
       f"  g2c = imu.gyro_g2_drift_11pos(head: head, imu: imu, rates: gyr, g_drift: gd, {FAST})\n")
ROLES = ["head", "table", "imu"]
N_G = [f"bias_{j}" for j in AXES] + [f"g_sens_matrix_{j}{m}" for j in AXES for m in AXES]
N_2 = [f"g2_matrix_{j}_{p}" for j in AXES for p in PR]


def _truth(kit, rng, noise=True):
    t = kit.imu_truth(rng, noise=noise, gyro=True)
    for i in range(1, 4):
        for j in range(1, 4):
            t[f"Mg_{i}{j}"] = rng.uniform(-1e-4, 1e-4)
            t[f"M2g_{i}{j}"] = rng.uniform(-1e-5, 1e-5)
    e = {f"bias_{a}": t[f"B_w_{i + 1}"] for i, a in enumerate(AXES)}
    e.update({f"g_sens_matrix_{a}{b}": t[f"Mg_{i + 1}{k + 1}"]
              for i, a in enumerate(AXES) for k, b in enumerate(AXES)})
    e.update({f"g2_matrix_{a}_{p}": t[f"M2g_{i + 1}{c + 1}"]
              for i, a in enumerate(AXES) for c, p in enumerate(PR)})
    return {"imu1": t}, e


@pytest.fixture(scope="module")
def setup(kit, tmp_path_factory):
    d = tmp_path_factory.mktemp("gdrift")
    rig = kit.write_rig(d, ROLES)
    return d, rig, kit.compile_plan(kit.method_text(ROLES, SEQ), rig)


def test_chained_inputs_are_in_the_plan(setup):
    _, _, plan = setup
    calls = {s.target: s for s in plan.commands() if s.op == "begin_call"}
    assert calls["gd"].inputs == {"rates": {"result": "gyr"}}
    assert calls["g2c"].inputs == {"rates": {"result": "gyr"}, "g_drift": {"result": "gd"}}
    assert "rates" not in calls["gd"].params


def test_noise_free_recovers_truth(kit, setup):
    _, rig, plan = setup
    truth, exp = _truth(kit, np.random.default_rng(5), noise=False)
    r = kit.dry_run(plan, rig, truth, seed=3)
    for tgt, names in (("gd", N_G), ("g2", N_G + N_2), ("g2c", N_2)):
        # S comes from the noise-free rate runs (exact to ~1e-10), M_2g is ~1e-5 of the readings
        rel = kit.relative_errors(r.estimates[tgt], exp, None, names)
        assert max(rel.values()) < 1e-7, (tgt, sorted(rel.items(), key=lambda kv: -kv[1])[:3])


def test_noisy_within_4u_and_s_uncertainty_propagated(kit, setup):
    _, rig, plan = setup
    rng = np.random.default_rng(21)
    for i in range(2):
        truth, exp = _truth(kit, rng)
        r = kit.dry_run(plan, rig, truth, seed=40 + i)
        for tgt, names in (("gd", N_G), ("g2", N_G + N_2), ("g2c", N_2)):
            z = kit.z_scores(r.estimates[tgt], exp, names)
            assert max(z.values()) < 4, (tgt, i, z)
        assert r.estimates["gd"].extra["inputs"] == {"rates": "imu.gyro_triad_rates"}
    # u(S) enters b_jm as u(s_jm) Omega_E sin(lat) / g (fixed-block propagation)
    from stdlib_procedures._rows import OMEGA_E
    from stdlib_procedures.imu_gdrift import gyro_g_drift_8pos
    rows = [x.row for x in r.readings if x.call == _call(plan, "gd")]
    gyr = r.estimates["gyr"]
    S = {n: p.value for n, p in gyr.parameters.items()
         if n.startswith(("scale_factor", "cross_coupling"))}
    us = 1e-2
    a = gyro_g_drift_8pos(rows, fixed={n: (v, us) for n, v in S.items()})
    b = gyro_g_drift_8pos(rows, fixed={n: (v, 0.0) for n, v in S.items()})
    k = OMEGA_E * np.sin(np.radians(kit.LAT_DEG)) / kit.G_SITE
    for nm in ("g_sens_matrix_zz", "g_sens_matrix_xy"):
        assert a[nm].u**2 - b[nm].u**2 == pytest.approx((us * k) ** 2, rel=1e-3)
        assert a[nm].value == pytest.approx(b[nm].value, rel=1e-12)


def _call(plan, target):
    return next(s.id for s in plan.commands() if s.op == "begin_call" and s.target == target)


def test_s_is_mandatory(kit, setup):
    _, rig, plan = setup
    truth, _ = _truth(kit, np.random.default_rng(2), noise=False)
    r = kit.dry_run(plan, rig, truth, seed=3)
    rows = [x.row for x in r.readings if x.call == _call(plan, "gd")]
    from inertest_dsl.errors import ProcedureError
    from stdlib_procedures.imu_gdrift import gyro_g_drift_8pos
    with pytest.raises(ProcedureError, match="needs S"):
        gyro_g_drift_8pos(rows)
    comb = gyro_g_drift_8pos(rows, report_combination=True)
    assert "combination_only" in comb.flags


def test_previous_run_results_file(kit, setup, tmp_path):
    d, rig, _ = setup
    truth, exp = _truth(kit, np.random.default_rng(8), noise=False)
    t = truth["imu1"]
    params = [{"name": (f"scale_factor_{a}" if a == b else f"cross_coupling_{a}{b}"),
               "value": t[f"S_{i + 1}{k + 1}"], "unit": "V/(rad/s)", "u": 1e-12, "U": 2e-12}
              for i, a in enumerate(AXES) for k, b in enumerate(AXES)]
    res = {"estimates": [{"target": "gyr", "procedure": "imu.gyro_triad_rates",
                          "parameters": params}], "status": "completed", "run_id": "r0"}
    (tmp_path / "prev").mkdir()
    (tmp_path / "prev" / "results.json").write_text(json.dumps(res))
    seq = f'  gd = imu.gyro_g_drift_8pos(head: head, imu: imu, rates: "prev#gyr", {FAST})\n'
    src = SourceText(str(tmp_path / "m.itm"), kit.method_text(["head", "imu"], seq))
    rig2 = kit.write_rig(d, ["head", "imu"], name="head.toml")
    chk = check_source(src, rig2)
    assert chk.sink.ok(), chk.sink.render()
    step = next(s for s in chk.plan.commands() if s.op == "begin_call")
    assert step.inputs["rates"]["run_id"] == "r0"
    r = kit.dry_run(chk.plan, rig2, truth, seed=4)
    rel = kit.relative_errors(r.estimates["gd"], exp, None, N_G)
    assert max(rel.values()) < 1e-9, rel


BAD = [
    ('rates: "nowhere/results.json"', "E314", "does not exist"),
    ('rates: "prev#other"', "E314", "has no result 'other'"),
    ('rates: "prev#part"', "E313", "has no output 'scale_factor_x'"),
    ("rates: acc", "E313", "result 'acc' (imu.accel_triad_8pos): 'scale_factor_x' is in "
     "V/(m/s^2), not V/(rad/s)"),
    ("rates: 3 V", "E310", "must be an estimate"),
    ('rates: ""', "E311", "needs an earlier estimate for 'rates'"),
    ("rates: later", "E", "later"),
]


@pytest.mark.parametrize("arg,code,text", BAD)
def test_bad_estimate_inputs_are_located(kit, setup, tmp_path, arg, code, text):
    d, _, _ = setup
    (tmp_path / "prev").mkdir()
    part = {"target": "part", "procedure": "imu.gyro_triad_rates",
            "parameters": [{"name": "bias_x", "value": 0.0, "unit": "V", "u": 1e-6,
                                     "U": 2e-6}]}
    other = {"target": "gyr0", "procedure": "imu.gyro_triad_rates", "parameters": []}
    (tmp_path / "prev" / "results.json").write_text(json.dumps({"estimates": [part, other]}))
    seq = ("  acc = imu.accel_triad_8pos(head: head, imu: imu)\n"
           f"  gd = imu.gyro_g_drift_8pos(head: head, imu: imu, {arg})\n"
           "  later = imu.gyro_triad_rates(table: table, imu: imu)\n")
    rig = kit.write_rig(d, ROLES, name="bad.toml")
    mtext = kit.method_text(ROLES, seq)
    chk = check_source(SourceText(str(tmp_path / "m.itm"), mtext), rig)
    errs = [x for x in chk.sink.items if x.severity == "error"]
    assert errs and chk.plan is None
    hit = [x for x in errs if x.code.startswith(code) and text in x.message]
    assert hit, [(x.code, x.message) for x in errs]
    line = next(i for i, x in enumerate(mtext.splitlines(), 1) if "gd = " in x)
    assert hit[0].span.line == line


def test_errata_g2_closed_form(kit, setup):
    """Erratum 3 (eq. 4.46 printed without the leading minus returns -l_j3) and erratum 4 (the
    45 deg l_21 with s_32 for s_23); the corrected closed forms equal the LS estimates."""
    _, rig, plan = setup
    truth, exp = _truth(kit, np.random.default_rng(9), noise=False)
    t = truth["imu1"]
    r = kit.dry_run(plan, rig, truth, seed=3)
    rows = [x.row for x in r.readings if x.call == _call(plan, "g2")]
    U = np.array([[row[f"gyro_{j}"] for j in AXES] for row in rows])
    S = np.array([[t[f"S_{i}{k}"] for k in (1, 2, 3)] for i in (1, 2, 3)])
    Mg = np.array([[t[f"Mg_{i}{k}"] for k in (1, 2, 3)] for i in (1, 2, 3)])
    B = np.array([t[f"B_w_{i}"] for i in (1, 2, 3)])
    g, lat = kit.G_SITE, np.radians(kit.LAT_DEG)
    # execution order A: 1 2 3 4 9, B: 5 6 7 8 10, closure, C: 11
    U8 = U[[0, 1, 2, 3, 5, 6, 7, 8]]
    U9, U10, U11 = U[4], U[9], U[11]
    Bc, Mc = closed_form_8pos(U8, S, g, lat)
    assert np.allclose(Bc, B, rtol=0, atol=1e-12) and np.allclose(Mc, Mg, rtol=1e-9, atol=1e-15)
    L = np.array([[t[f"M2g_{i}{c}"] for c in (1, 2, 3)] for i in (1, 2, 3)])
    good = closed_form_g2(U9, U10, U11, Bc, S, Mc, g, lat, np.radians(45))
    assert np.allclose(good, L, rtol=1e-8, atol=1e-16)
    printed = closed_form_g2(U9, U10, U11, Bc, S, Mc, g, lat, np.radians(45), printed=True)
    assert np.allclose(printed[:, 2], -L[:, 2], rtol=1e-8, atol=1e-16)
    assert not np.allclose(printed[:, 2], L[:, 2], rtol=1e-3, atol=0)
    est = r.estimates["g2"]
    for i, a in enumerate(AXES):
        for c, p in enumerate(PR):
            assert est[f"g2_matrix_{a}_{p}"].value == pytest.approx(good[i, c], rel=1e-8, abs=1e-16)
    right = l21_45deg(U11[1], Bc[1], S, Mc, g, lat)
    wrong = l21_45deg(U11[1], Bc[1], S, Mc, g, lat, printed=True)
    assert right == pytest.approx(L[1, 0], rel=1e-8)
    from stdlib_procedures._rows import OMEGA_E
    shift = -(S[2, 1] - S[1, 2]) * OMEGA_E * np.cos(lat) * 2 / g**2
    assert abs(S[1, 2] - S[2, 1]) > 1e-5
    assert wrong - right == pytest.approx(shift, rel=1e-6)
    assert abs(wrong - L[1, 0]) > 1e3 * abs(right - L[1, 0])


def test_monte_carlo_coverage(kit, setup):
    """k=2 coverage of gd, g2 (solution closed_form, the default) and, on the same readings,
    g2 with solution 'lsq'."""
    _, rig, plan = setup
    runs = int(os.environ.get("INERTEST_DTGIMU_MC", "0"))
    from stdlib_procedures.imu_gdrift import gyro_g2_drift_11pos
    g2_id = _call(plan, "g2")
    covs = {k: kit.Coverage(f"imu chained {k}") for k in ("gd", "g2", "g2 solution=lsq")}
    rng = np.random.default_rng(31)
    for i in range(runs or 10):
        truth, exp = _truth(kit, rng)
        r = kit.dry_run(plan, rig, truth, seed=31 * 10000 + i + 1)
        rows = [x.row for x in r.readings if x.call == g2_id]
        lsq = gyro_g2_drift_11pos(rows, rates=r.estimates["gyr"], gravity=kit.G_SITE,
                                  latitude=np.radians(kit.LAT_DEG), solution="lsq")
        for key, est, names in (("gd", r.estimates["gd"], N_G), ("g2", r.estimates["g2"], N_2),
                                ("g2 solution=lsq", lsq, N_2)):
            covs[key].add(kit.z_scores(est, exp, names), {n: est[n].dof for n in names})
    for cov in covs.values():
        print(cov.summary())
        if runs:
            cov.check()
        else:
            assert cov.coverage > 0.85 and cov.zmax < 5, cov.summary()
