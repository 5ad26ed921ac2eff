"""Closed-loop dry runs of the scalar methods: imu.accel_scalar on the dividing head (24
attitudes), imu.gyro_scalar on a two-axis rate table (18 runs), the scalar mode of
imu.general_lsq; the observability check of the scalar design (rank 5 / 8 / 9 / faces 6, named
null-space directions).

``INERTEST_DTGIMU_MC=200`` runs the coverage Monte Carlo (make verify).
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from stdlib_procedures import _scalar as SC

AXES = "xyz"
TABLE2 = """
[devices.rt2]
kind = "rate_table"
axes = 2
fmu = "positioner"
settle = "0.1 s"
[devices.rt2.envelope]
angle = ["-1e9 deg", "1e9 deg"]
rate = "500 deg/s"
accel = "2000 deg/s^2"
"""
LOCAL = """
procedure dry.scalar_lsq(head: rotary_axis, imu: channel, mode: string = "scalar")
  estimator imu.general_lsq
  outputs { bias_norm_x: "1", misalignment_diff_1: "rad" }
{
  for m in ["A", "B", "C"] {
    if m == "A" { mount dut on head: x along spindle, z along zero_mark }
    if m == "B" { mount dut on head: y along spindle, z along zero_mark }
    if m == "C" { mount dut on head: z along spindle, y along zero_mark }
    for theta in 0 deg to 315 deg step 45 deg {
      head.move theta at 360 deg/s
      wait 0.1 s
      record imu.accel for 5 s as position(mounting: m, angle: theta)
    }
  }
}
"""
SEQ = ("  acc = imu.accel_scalar(head: head, imu: imu, average: 5 s, settle: 0.1 s, "
       "rate: 360 deg/s)\n"
       '  gs = imu.gyro_scalar(table: table, imu: imu, rate_0: 72 deg/s, settle: 0.5 s, '
       'g_sensitivity: "negligible")\n'
       "  gl = dry.scalar_lsq(head: head, imu: imu)\n")
BIAS = [f"bias_{j}" for j in AXES]
NAMES = SC.NAMES + BIAS


def _method(kit, seq, procedures=""):
    return kit.method_text(["head", "imu"], seq, procedures=procedures).replace(
        "rig {\n", "rig {\n  table : rate_table(axes: 2)\n")


@pytest.fixture(scope="module")
def setup(kit, tmp_path_factory):
    d = tmp_path_factory.mktemp("scalar")
    txt = kit.rig_text(["head", "imu"]).replace("[roles]", TABLE2 + '[roles]\ntable = "rt2"')
    (d / "rig.toml").write_text(txt)
    rig = load_rig(d / "rig.toml")
    return rig, kit.compile_plan(_method(kit, SEQ, LOCAL), rig)


def expected(t, est, B, Kn, attitude_free=False):
    """b, e, delta of the exact forms for the estimator's own nominal S_j; bias_j in ou."""
    K = np.array([[t[f"{Kn}_{i}{j}"] for j in (1, 2, 3)] for i in (1, 2, 3)])
    Kt = K / np.array(est.extra["scale_factor_nominal"])[:, None]
    C = Kt @ Kt.T if attitude_free else Kt.T @ Kt
    w, V = np.linalg.eigh(C)
    P = (V * np.sqrt(w)) @ V.T
    bias = np.array([t[f"{B}_{i}"] for i in (1, 2, 3)])
    ref = est.extra["reference"]
    S0 = np.array(est.extra["scale_factor_nominal"])
    e = {f"bias_{a}": bias[i] for i, a in enumerate(AXES)}
    e.update({f"bias_norm_{a}": bias[i] / (S0[i] * ref) for i, a in enumerate(AXES)})
    e.update({f"scale_factor_error_{a}": P[i, i] - 1 for i, a in enumerate(AXES)})
    e.update(misalignment_diff_1=2 * P[0, 1], misalignment_diff_2=2 * P[0, 2],
             misalignment_diff_3=2 * P[1, 2])
    return e


def _truth(kit, rng, noise=True):
    t = kit.imu_truth(rng, noise=noise)
    t.update(kit.imu_truth(rng, noise=noise, gyro=True))
    return {"imu1": t}


def test_noise_free_exact_variants(kit, setup):
    rig, plan = setup
    truth = _truth(kit, np.random.default_rng(4), noise=False)
    r = kit.dry_run(plan, rig, truth, seed=2)
    t = truth["imu1"]
    for tgt, B, Kn in (("acc", "B_a", "K"), ("gs", "B_w", "S")):
        est = r.estimates[tgt]
        assert est.extra["converged"] and est.extra["iterations"] <= 5
        exp = expected(t, est, B, Kn)
        # normalised parameters to 1e-10 absolute, biases (ou) to 1e-9 relative
        err = {n: abs(est[n].value - exp[n]) / (1e1 * abs(exp[n]) if n in BIAS else 1.0)
                 for n in NAMES}
        assert max(err.values()) < 1e-10, (tgt, sorted(err.items(), key=lambda kv: -kv[1])[:3])
        # the linear form differs from the truth by the O(parameter^2) linearisation error
        lin = est.extra["linear"]
        d = max(abs(lin[n] - exp[n]) for n in SC.NAMES)
        assert 1e-9 < d < 1e-3, (tgt, d)
        assert "linear_estimate_inaccurate" in est.flags
    # the scalar mode of general_lsq is the linear form: eq. 4.58 by the normal equations
    gl, acc = r.estimates["gl"], r.estimates["acc"]
    rows = [x.row for x in r.readings if x.call == next(
        s.id for s in plan.commands() if s.op == "begin_call" and s.target == "gl")]
    U = np.array([[row[f"accel_{j}"] for j in AXES] for row in rows])
    f = np.array([[row[f"f_{j}"] for j in AXES] for row in rows])
    g = np.linalg.norm(f, axis=1)
    a = U / (np.array(gl.extra["scale_factor_nominal"])[None, :] * g[:, None])
    G = SC.gamma(f / g[:, None])
    y = 0.5 * (np.sum(a**2, axis=1) - 1)
    ref = np.linalg.solve(G.T @ G, G.T @ y)
    for k, n in enumerate(SC.NAMES):
        assert gl[n].value == pytest.approx(ref[k], rel=1e-10, abs=1e-14)
        assert gl[n].value == pytest.approx(acc.extra["linear"][n], rel=1e-9, abs=1e-13)


def test_attitude_free_variant(kit, setup):
    rig, plan = setup
    truth = _truth(kit, np.random.default_rng(6), noise=False)
    r = kit.dry_run(plan, rig, truth, seed=2)
    from stdlib_procedures.imu_scalar import accel_scalar
    call = next(s.id for s in plan.commands() if s.op == "begin_call" and s.target == "acc")
    rows = [x.row for x in r.readings if x.call == call]
    est = accel_scalar(rows, variant="attitude_free", gravity=kit.G_SITE)
    exp = expected(truth["imu1"], est, "B_a", "K", attitude_free=True)
    for n in NAMES:
        assert est[n].value == pytest.approx(exp[n], rel=1e-8, abs=1e-12), n
    known = expected(truth["imu1"], est, "B_a", "K")
    assert any(abs(known[n] - exp[n]) > 1e-8 for n in SC.NAMES)  # second-order difference


def test_noisy_within_4u(kit, setup):
    rig, plan = setup
    rng = np.random.default_rng(17)
    for i in range(2):
        truth = _truth(kit, rng)
        r = kit.dry_run(plan, rig, truth, seed=70 + i)
        for tgt, B, Kn in (("acc", "B_a", "K"), ("gs", "B_w", "S")):
            est = r.estimates[tgt]
            z = kit.z_scores(est, expected(truth["imu1"], est, B, Kn), NAMES)
            assert max(z.values()) < 4, (tgt, i, z)


def test_g_sensitivity_guard_and_correction(kit, setup):
    rig, plan = setup
    truth = _truth(kit, np.random.default_rng(3), noise=False)
    r = kit.dry_run(plan, rig, truth, seed=2)
    from stdlib_procedures.imu_scalar import gyro_scalar
    call = next(s.id for s in plan.commands() if s.op == "begin_call" and s.target == "gs")
    rows = [x.row for x in r.readings if x.call == call]
    lat = np.radians(kit.LAT_DEG)
    assert "g_sensitivity_uncorrected" in gyro_scalar(rows, latitude=lat).flags
    # a constant M_g f per run (vertical spin axis along d: f = g d) is not in the span of the
    # regressors: subtracting the known M_g recovers the estimates
    Mg = np.random.default_rng(1).uniform(-2e-4, 2e-4, (3, 3))
    rows2 = []
    for row in rows:
        w = np.array([row[f"omega_{j}"] for j in AXES])
        d = w / np.linalg.norm(w)
        f = kit.G_SITE * d * np.sign(d[np.argmax(np.abs(d) > 1e-3)])  # same for +-rate
        extra = Mg @ f
        rows2.append({**row, **{f"f_{j}": f[k] for k, j in enumerate(AXES)},
                      **{f"gyro_{j}": row[f"gyro_{j}"] + extra[k] for k, j in enumerate(AXES)}})
    from inertest_dsl.estimates import Estimate, ParameterEstimate
    names = [f"g_sens_matrix_{a}{b}" for a in AXES for b in AXES]
    gd = Estimate("imu.gyro_g_drift_8pos", {n: ParameterEstimate(n, float(v), 1e-9, "V/(m/s^2)")
                                            for n, v in zip(names, Mg.ravel())})
    base = gyro_scalar(rows, latitude=lat, g_sensitivity="negligible")
    bad = gyro_scalar(rows2, latitude=lat, g_sensitivity="negligible")
    good = gyro_scalar(rows2, latitude=lat, g_drift=gd)
    assert bad.residual_rms > 1e3 * max(base.residual_rms, 1e-15)
    for n in NAMES:
        assert good[n].value == pytest.approx(base[n].value, rel=1e-9, abs=1e-12), n
    assert "g_sensitivity_uncorrected" not in good.flags


PLANS = {  # mountings x head angles -> expected rank of the scalar design
    "one axis": ('["A"]', "0 deg to 315 deg step 45 deg", 5),
    "two axes": ('["A", "B"]', "0 deg to 315 deg step 45 deg", 8),
    "faces only": ('["A", "B"]', "0 deg to 270 deg step 90 deg", 6),
}


@pytest.mark.parametrize("case", sorted(PLANS))
def test_check_reports_scalar_rank_and_null_space(kit, setup, case):
    rig, _ = setup
    mounts, angles, rank = PLANS[case]
    proc = LOCAL.replace('["A", "B", "C"]', mounts).replace("0 deg to 315 deg step 45 deg", angles)
    proc = proc.replace("estimator imu.general_lsq", "estimator imu.accel_scalar").replace(
        'mode: string = "scalar"', "unused: bool = true")
    text = _method(kit, "  gl = dry.scalar_lsq(head: head, imu: imu)\n", proc)
    chk = check_source(SourceText("scalar_plan.itm", text), rig)
    errs = [d for d in chk.sink.items if d.code == "E280"]
    assert errs and chk.plan is None, chk.sink.render()
    assert f"rank {rank} of 9" in errs[0].message
    assert "null space" in errs[0].message
    if case == "faces only":
        assert "unobservable: misalignment_diff_1, misalignment_diff_2, misalignment_diff_3" \
            in errs[0].message


def test_default_plans_rank_9(setup):
    _, plan = setup
    from inertest_dsl.check.observability import rows_by_call
    from stdlib_procedures.imu_scalar import scalar_design
    steps = list(plan.commands())
    rows = rows_by_call(steps)
    for tgt, triad, n in (("acc", "accel", 24), ("gs", "gyro", 18)):
        cid = next(s.id for s in steps if s.op == "begin_call" and s.target == tgt)
        G, _ = scalar_design(rows[cid], triad=triad, latitude=0.88)
        rep = SC.observability(_dirs(rows[cid], triad))
        assert G.shape == (n, 9) and rep["rank"] == 9 and rep["condition"] < 3


def _dirs(rows, triad):
    k = "f_" if triad == "accel" else "omega_"
    v = np.array([[r[k + j] for j in AXES] for r in rows])
    return v / np.linalg.norm(v, axis=1)[:, None]


def test_monte_carlo_coverage(kit, setup):
    rig, plan = setup
    runs = int(os.environ.get("INERTEST_DTGIMU_MC", "0"))
    for tgt, B, Kn in (("acc", "B_a", "K"), ("gs", "B_w", "S")):
        cov = kit.Coverage(f"imu scalar {tgt}")
        rng = np.random.default_rng(51)
        for i in range(runs or 6):
            truth = _truth(kit, rng)
            est = kit.dry_run(plan, rig, truth, seed=5000 + i).estimates[tgt]
            cov.add(kit.z_scores(est, expected(truth["imu1"], est, B, Kn), NAMES),
                    {n: est[n].dof for n in NAMES})
        if runs:
            cov.check()
        else:
            assert cov.coverage > 0.85 and cov.zmax < 5, cov.summary()
