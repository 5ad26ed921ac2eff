"""The squares M_g2 and the two solutions of imu.gyro_g2_drift_11pos (and of the 8-position
step): the default ``closed_form`` (the scheme's two-step form over the balanced positions)
reproduces the scheme's aliasing statements exactly (erratum 6 of the textbook's chapter 4:
M_g2 not calibrated, aliasing stated); ``lsq`` (one least squares over every reading, closure
included) equals it without squares and spreads them otherwise; a wrong ``solution`` is a
located check error.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from inertest_dsl.check import check_source
from inertest_dsl.errors import ProcedureError
from inertest_dsl.source import SourceText
from stdlib_procedures.imu_gdrift import gyro_g2_drift_11pos, gyro_g_drift_8pos

AXES = "xyz"
PR = ("xy", "yz", "zx")
FAST = "average: 5 s, settle: 0.1 s, rate: 360 deg/s"
ROLES = ["head", "imu"]


def _truth(rng, squares=True):
    t = {f"B_w_{i}": rng.uniform(-3e-3, 3e-3) for i in (1, 2, 3)}
    for i in (1, 2, 3):
        for j in (1, 2, 3):
            t[f"S_{i}{j}"] = 0.573 * (1 + rng.uniform(-0.01, 0.01)) if i == j else \
                rng.uniform(-6e-4, 6e-4)
            t[f"Mg_{i}{j}"] = rng.uniform(-1e-4, 1e-4)
            t[f"M2g_{i}{j}"] = rng.uniform(-1e-5, 1e-5)
            t[f"Mg2_{i}{j}"] = rng.uniform(-1e-5, 1e-5) if squares else 0.0
    t["gyro_sigma"] = 0.0
    return t


def _S(t):
    return {(f"scale_factor_{a}" if a == b else f"cross_coupling_{a}{b}"): (t[f"S_{i}{k}"], 0.0)
            for i, a in zip((1, 2, 3), AXES) for k, b in zip((1, 2, 3), AXES)}


@pytest.fixture(scope="module")
def rows(kit, tmp_path_factory):
    """Noise-free readings of the 11-position plan (closure included) with squares injected."""
    d = tmp_path_factory.mktemp("g2sq")
    rig = kit.write_rig(d, ROLES)
    t = _truth(np.random.default_rng(17))
    params = [{"name": n, "value": v, "unit": "V/(rad/s)", "u": 1e-12, "U": 2e-12}
              for n, (v, _) in _S(t).items()]
    (d / "prev").mkdir()
    (d / "prev" / "results.json").write_text(json.dumps(
        {"estimates": [{"target": "gyr", "procedure": "imu.gyro_triad_rates",
                        "parameters": params}], "status": "completed", "run_id": "r0"}))
    seq = (f'  g2 = imu.gyro_g2_drift_11pos(head: head, imu: imu, rates: "{d}/prev#gyr", '
           f'{FAST})\n')
    plan = kit.compile_plan(kit.method_text(ROLES, seq), rig)
    r = kit.dry_run(plan, rig, {"imu1": t}, seed=3)
    return [x.row for x in r.readings], t, r.estimates["g2"]


def _mat(t, key):
    return np.array([[t[f"{key}_{i}{k}"] for k in (1, 2, 3)] for i in (1, 2, 3)])


def test_closed_form_reproduces_the_stated_squares_aliasing(kit, rows):
    rws, t, est = rows
    g = kit.G_SITE
    n = _mat(t, "Mg2")                                  # columns xx, yy, zz
    B = np.array([t[f"B_w_{i}"] for i in (1, 2, 3)]) + g**2 / 4 * (n[:, 0] + n[:, 1] + 2 * n[:, 2])
    L = _mat(t, "M2g")
    L_alias = L + np.column_stack([(n[:, 0] + n[:, 1] - 2 * n[:, 2]) / 2,
                                   (n[:, 1] - n[:, 0]) / 2, (n[:, 1] - n[:, 0]) / 2])
    Mg = _mat(t, "Mg")
    assert est.extra["solution"] == "closed_form"     # the plan's default
    for e in (est, gyro_g2_drift_11pos(rws, fixed=_S(t), gravity=g,
                                       latitude=np.radians(kit.LAT_DEG))):
        for i, a in enumerate(AXES):
            assert e[f"bias_{a}"].value == pytest.approx(B[i], rel=1e-10, abs=1e-14)
            for k, b in enumerate(AXES):   # M_g does not see the squares (balanced pairs)
                assert e[f"g_sens_matrix_{a}{b}"].value == pytest.approx(Mg[i, k], rel=1e-9,
                                                                          abs=1e-14)
            for c, p in enumerate(PR):
                assert e[f"g2_matrix_{a}_{p}"].value == pytest.approx(L_alias[i, c], rel=1e-9,
                                                                       abs=1e-15)
    # the 8-position step alone: the same B (the closure reading is only a drift check)
    e8 = gyro_g_drift_8pos([r for r in rws if r["angle"] in (0.0, np.pi / 2, np.pi,
                                                              1.5 * np.pi)],
                           fixed=_S(t), gravity=g, latitude=np.radians(kit.LAT_DEG))
    assert e8["bias_z"].value == pytest.approx(B[2], rel=1e-10)
    assert "closure" in e8.extra and e8.extra["solution"] == "closed_form"


def test_lsq_spreads_the_squares_and_equals_closed_form_without_them(kit, rows):
    rws, t, _ = rows
    g, lat = kit.G_SITE, np.radians(kit.LAT_DEG)
    lsq = gyro_g2_drift_11pos(rws, fixed=_S(t), gravity=g, latitude=lat, solution="lsq")
    Mg = _mat(t, "Mg")
    n = _mat(t, "Mg2")
    # the closure reading (z up) unbalances the z column: g_sens_jz picks up a squares share
    dz = [abs(lsq[f"g_sens_matrix_{a}z"].value - Mg[i, 2]) for i, a in enumerate(AXES)]
    assert max(dz) > 1e-3 * np.abs(n).max() * g, dz
    # without squares both solutions are the same estimator on these readings (to rounding):
    # remove the squares' contribution from the readings and compare
    clean = []
    for r in rws:
        f = np.array([r["f_x"], r["f_y"], r["f_z"]]) if "f_x" in r else None
        assert f is not None
        r = dict(r)
        for i, a in enumerate(AXES):
            r[f"gyro_{a}"] -= float(n[i] @ f**2)
        clean.append(r)
    cf = gyro_g2_drift_11pos(clean, fixed=_S(t), gravity=g, latitude=lat)
    ls = gyro_g2_drift_11pos(clean, fixed=_S(t), gravity=g, latitude=lat, solution="lsq")
    for nm in cf.parameters:
        assert ls[nm].value == pytest.approx(cf[nm].value, rel=1e-8, abs=1e-15), nm
    for i, a in enumerate(AXES):
        assert cf[f"bias_{a}"].value == pytest.approx(t[f"B_w_{i + 1}"], rel=1e-10)


def test_solution_word_is_checked(kit, tmp_path):
    rig = kit.write_rig(tmp_path, ROLES)
    seq = f"  g2 = imu.gyro_g2_drift_11pos(head: head, imu: imu, rates: gyr, {FAST}, " \
          'solution: "exact")\n'
    text = kit.method_text(ROLES, "  gyr = imu.gyro_triad_rates(table: head, imu: imu)\n" + seq)
    chk = check_source(SourceText(str(tmp_path / "m.itm"), text), rig)
    errs = [x for x in chk.sink.items if x.severity == "error" and "solution" in x.message]
    assert errs and chk.plan is None, chk.sink.render()
    line = next(i for i, x in enumerate(text.splitlines(), 1) if "g2 = " in x)
    assert errs[0].span.line == line and "'closed_form' or 'lsq'" in errs[0].message
    with pytest.raises(ProcedureError, match="'closed_form' or 'lsq'"):
        gyro_g2_drift_11pos([{"gyro_x": 0.0}], solution="exact")
