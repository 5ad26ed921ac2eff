"""The block (triad) of mechanical gyros, 20-gyros A.4: the gyro_block FMU (three gyros, each
in its own case axes with its own drift coefficients), the rows rule that turns them into the
block matrices of eq. 3.120 (rigs/fmu/block_truth.py), and the imu g-drift schemes closed-loop
on it: S from imu.gyro_triad_rates, then imu.gyro_g_drift_8pos and imu.gyro_g2_drift_11pos
recover M_w, M_g, and B_w, M_2g up to the squares' stated aliasing, within their u.

Errata regressions: the cross-product order [xy, yz, xz] of eq. 3.120 and the reconstructed
K (Gamma) matrix of eq. 3.4 that the textbook does not print.

``INERTEST_GYROBLOCK_MC=200`` runs the coverage Monte Carlo (make verify); the suite runs a
small seeded set.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from inertest_dsl.errors import ConfigError
from inertest_dsl.rigfile import load_rig
from rigs.fmu.block_truth import (COEFS, NOMINAL, as_triad, axes, block_expected,
                                  block_matrices, check_block_truth, gamma)
from rigs.fmu.slave import FmuInstance
from rigs.fmu.truth import expected_value
from tests import rig_sections as RS

AXES = "xyz"
PR = ("xy", "yz", "zx")
G = 9.8107
LAT = 50.45
FAST = "average: 5 s, settle: 0.1 s, rate: 360 deg/s"
SEQ = ("  gyr = imu.gyro_triad_rates(table: table, imu: imu, rates: [72 deg/s, -72 deg/s, "
       "216 deg/s, -216 deg/s], average: 5 s, settle: 0.1 s)\n"
       f"  gd = imu.gyro_g_drift_8pos(head: head, imu: imu, rates: gyr, {FAST})\n"
       f"  g2 = imu.gyro_g2_drift_11pos(head: head, imu: imu, rates: gyr, mechanical: true, "
       f"{FAST})\n")
N_S = [f"scale_factor_{a}" if a == b else f"cross_coupling_{a}{b}" for a in AXES for b in AXES]
N_G = [f"bias_{j}" for j in AXES] + [f"g_sens_matrix_{j}{m}" for j in AXES for m in AXES]
N_2 = [f"g2_matrix_{j}_{p}" for j in AXES for p in PR]


def _rot(v: np.ndarray) -> np.ndarray:
    """Rotation matrix of the rotation vector v (Rodrigues)."""
    th = np.linalg.norm(v)
    if th == 0:
        return np.eye(3)
    k = v / th
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def block_truth(rng, noise: bool = True, mis: float = 2e-3) -> dict[str, float]:
    """Three gyros misaligned by ~mis rad, drifts of a few deg/h per g and g^2."""
    t: dict[str, float] = {}
    for i in (1, 2, 3):
        R = _rot(rng.uniform(-mis, mis, 3))
        unit = {a: np.eye(3)[AXES.index(a)] for a in AXES}
        for name, nom in zip(("eO", "eI", "eS"), NOMINAL[i]):
            e = R @ unit[nom]
            for c in (1, 2, 3):
                t[f"{name}_{i}_{c}"] = float(e[c - 1])
        t[f"S_{i}"] = 0.573 * (1 + rng.uniform(-0.01, 0.01))
        t[f"u0_{i}"] = rng.uniform(-2e-3, 2e-3)
        t[f"w0_{i}"] = rng.uniform(-5e-6, 5e-6)
        for k in ("kO", "kI", "kS"):
            t[f"{k}_{i}"] = rng.uniform(-2e-5, 2e-5)        # rad/s per m/s^2 (~0.4 deg/h/g...)
        for k in ("kOS", "kIO", "kIS"):
            t[f"{k}_{i}"] = rng.uniform(-2e-6, 2e-6)
        t[f"kSS_{i}"] = kss = rng.uniform(-2e-6, 2e-6)
        t[f"kII_{i}"] = -kss                                 # symmetric bearing (20-gyros §0.3)
    t["gyro_sigma"] = 2.0e-4 if noise else 0.0
    return t


def scheme_expected(t: dict[str, float], g: float = G) -> dict[str, float]:
    """What the schemes estimate of a block: M_w, M_g as such; B_w and M_2g plus the squares'
    stated aliasing (the schemes cannot separate M_g2 in 1 g)."""
    m = block_matrices(t)
    n = m["M_g2"]
    out = {nm: block_expected(t, nm) for nm in N_S + N_G + N_2}
    for i, a in enumerate(AXES):
        out[f"bias_{a}"] += g**2 / 4 * (n[i, 0] + n[i, 1] + 2 * n[i, 2])
        out[f"g2_matrix_{a}_xy"] += (n[i, 0] + n[i, 1] - 2 * n[i, 2]) / 2
        out[f"g2_matrix_{a}_yz"] += (n[i, 1] - n[i, 0]) / 2
        out[f"g2_matrix_{a}_zx"] += (n[i, 1] - n[i, 0]) / 2
    return out


def _per_gyro_outputs(t, f, w):
    """Independent computation: each gyro in its own case axes (20-gyros §0.3, eq. 3.17)."""
    U = np.zeros(3)
    for i in (1, 2, 3):
        eO, eI, eS = axes(t, i)
        C = np.column_stack([eO, eI, eS])         # case axes as columns: f_case = C^T f
        fO, fI, fS = C.T @ f
        k = {c: t[f"{c}_{i}"] for c in COEFS}
        drift = (k["w0"] + k["kO"] * fO + k["kI"] * fI + k["kS"] * fS + k["kOS"] * fO * fS
                 + k["kSS"] * fS**2 + k["kIO"] * fI * fO + k["kII"] * fI**2 + k["kIS"] * fI * fS)
        U[i - 1] = t[f"u0_{i}"] + t[f"S_{i}"] * ((C.T @ w)[1] + drift)
    return U


def _block_model(t, f, w):
    m = block_matrices(t)
    q = np.array([f[0] * f[1], f[1] * f[2], f[0] * f[2]])     # eq. 3.120 order [xy, yz, xz]
    return m["B_w"] + m["M_w"] @ w + m["M_g"] @ f + m["M_2g"] @ q + m["M_g2"] @ f**2


def _fmu_outputs(model, start, inputs):
    fm = FmuInstance(model, start, model)
    try:
        set_ = fm.setter("f_x", "f_y", "f_z", "w_x", "w_y", "w_z")
        get = fm.getter("gyro_x", "gyro_y", "gyro_z")
        out = []
        for k, (f, w) in enumerate(inputs):
            set_(*f, *w)
            fm.do_step(k * 0.01, 0.01)
            out.append(get())
        return np.array(out)
    finally:
        fm.terminate()


def test_rows_rule_matches_the_per_gyro_physics(kit):
    rng = np.random.default_rng(4)
    t = block_truth(rng, noise=False, mis=0.05)    # large misalignment: every term couples
    check_block_truth(t)
    inputs = [(rng.normal(0, 20, 3), rng.normal(0, 1, 3)) for _ in range(30)]
    ref = np.array([_per_gyro_outputs(t, f, w) for f, w in inputs])
    blk = np.array([_block_model(t, f, w) for f, w in inputs])
    np.testing.assert_allclose(blk, ref, rtol=1e-12, atol=1e-15)
    # the C model evaluates each gyro in its case axes; imu_triads, given the derived matrices,
    # evaluates the block model: both FMUs agree with the numpy computations
    fmu_blk = _fmu_outputs("gyro_block", {**t, "rng_seed": 1}, inputs)
    fmu_tri = _fmu_outputs("imu_triads", {**as_triad(t), "gyro_sigma": 0.0}, inputs)
    np.testing.assert_allclose(fmu_blk, ref, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(fmu_tri, ref, rtol=1e-12, atol=1e-15)
    assert np.abs(block_matrices(t)["M_g2"]).max() > 1e-8   # the squares are really there


def test_erratum_cross_product_order_xy_yz_xz():
    """Gyro 2 (O = x, I = y, S = z): kIS multiplies f_y f_z, kOS f_x f_z, kIO f_x f_y. Eq. 3.120
    orders the products [xy, yz, xz]; the rows rule fills its columns in that order."""
    t = {"S_2": 0.5, "kIS_2": 3e-6, "kOS_2": 5e-6, "kIO_2": 7e-6}
    row = block_matrices(t)["M_2g"][1]
    np.testing.assert_allclose(row, 0.5 * np.array([7e-6, 3e-6, 5e-6]), rtol=1e-15)
    f = np.array([1.3, -2.1, 0.7])
    truth = _per_gyro_outputs({**{f"{k}_{i}": 0.0 for k in COEFS for i in (1, 2, 3)},
                               **{f"u0_{i}": 0.0 for i in (1, 2, 3)},
                               **{f"S_{i}": 1.0 for i in (1, 3)}, **t}, f, np.zeros(3))[1]
    right = row @ np.array([f[0] * f[1], f[1] * f[2], f[0] * f[2]])
    as_printed_elsewhere = row @ np.array([f[0] * f[1], f[0] * f[2], f[1] * f[2]])  # [xy,xz,yz]
    assert right == pytest.approx(truth, rel=1e-14)
    assert abs(as_printed_elsewhere - truth) > 0.1 * abs(truth)
    # the triad FMU's column 3 is f_z f_x: the same product as xz, so as_triad copies it as is
    assert as_triad(t)["M2g_23"] == pytest.approx(0.5 * 5e-6)
    assert block_expected(t, "g2_matrix_y_zx") == pytest.approx(0.5 * 5e-6)


@pytest.mark.parametrize("d", [1e-3, 5e-4])
def test_erratum_reconstructed_K_matrix(d):
    """M_w = diag(S) Gamma with the reconstructed Gamma (the textbook prints no K for eq. 3.4):
    input axes rotated by Delta_ij (axis i about axis j) give Gamma's rows to first order; the
    transposed matrix (an equally short guess) is wrong at first order."""
    rng = np.random.default_rng(7)
    delta = dict(zip(("xy", "xz", "yx", "yz", "zx", "zy"), rng.uniform(-d, d, 6)))
    about = {"x": 0, "y": 1, "z": 2}
    t = {}
    for i, a in enumerate(AXES, 1):
        others = [b for b in AXES if b != a]
        R = _rot(delta[a + others[0]] * np.eye(3)[about[others[0]]]) @ \
            _rot(delta[a + others[1]] * np.eye(3)[about[others[1]]])
        eO, eI, eS = axes({}, i)
        for name, e in (("eO", R @ eO), ("eI", R @ eI), ("eS", R @ eS)):
            for c in (1, 2, 3):
                t[f"{name}_{i}_{c}"] = float(e[c - 1])
        t[f"S_{i}"] = 0.5 + 0.1 * i
    check_block_truth(t)
    S = np.diag([t[f"S_{i}"] for i in (1, 2, 3)])
    Mw = block_matrices(t)["M_w"]
    err = np.abs(Mw - S @ gamma(delta)).max()
    assert err < 2 * d**2                          # second order only
    assert np.abs(Mw - S @ gamma(delta).T).max() > 0.5 * d   # first-order wrong
    assert np.abs(Mw - S).max() > 0.5 * d                    # the misalignment is there


def test_truth_axes_are_checked(tmp_path):
    t = block_truth(np.random.default_rng(1), noise=False)
    bad = {**t, "eI_2_2": 0.9}
    with pytest.raises(ConfigError, match="gyro 2: eI_2_\\* .* is not a unit vector"):
        check_block_truth(bad, "gb.toml")
    left = {**t, **{f"eS_1_{c}": -t[f"eS_1_{c}"] for c in (1, 2, 3)}}
    with pytest.raises(ConfigError, match="gyro 1: the axes are left-handed"):
        check_block_truth(left, "gb.toml")
    skew = {**t, "eO_3_1": t["eO_3_1"] + 0.01}
    skew["eO_3_2"] = float(np.sqrt(1 - skew["eO_3_1"] ** 2 - t["eO_3_3"] ** 2))
    with pytest.raises(ConfigError, match="not perpendicular"):
        check_block_truth(skew, "gb.toml")
    # through the rig: a one-line reason, nothing opened
    from rigs.fmu.rig import FmuRig

    (tmp_path / "gb.toml").write_text("".join(f"{k} = {v!r}\n" for k, v in bad.items()))
    rig = load_rig(_write_rig(tmp_path, truth="gb.toml"))
    with pytest.raises(ConfigError, match="gb.toml: gyro 2"):
        FmuRig(rig)


def _write_rig(d: Path, truth: str | None = None) -> Path:
    gb = RS.device("gb1", "gyro_block", fmu="gyro_block", truth=truth,
                   channels=["gyro_x", "gyro_y", "gyro_z"],
                   envelope={"input_range": "10 g", "rate_range": "400 deg/s",
                             "sample_rate": "100 Hz"})
    table = RS.device("rt1", "rate_table", spindle="vertical", fmu="positioner", settle="0.1 s",
                      envelope={"angle": ["-1e6 deg", "1e6 deg"], "rate": "500 deg/s",
                                "accel": "2000 deg/s^2"})
    text = RS.rig_text("gyro block rig", [RS.site(G, latitude=f"{LAT} deg"), RS.dividing_head(),
                                          table, gb],
                       {"head": "odg5", "table": "rt1", "imu": "gb1"})
    p = d / "gb_rig.toml"
    p.write_text(text, encoding="utf-8")
    return p


@pytest.fixture(scope="module")
def setup(kit, tmp_path_factory):
    d = tmp_path_factory.mktemp("gblock")
    rig = load_rig(_write_rig(d))
    return rig, kit.compile_plan(kit.method_text(["head", "table", "imu"], SEQ), rig)


def test_noise_free_recovers_the_block_matrices(kit, setup):
    rig, plan = setup
    t = block_truth(np.random.default_rng(5), noise=False)
    r = kit.dry_run(plan, rig, {"gb1": t}, seed=3)
    exp = scheme_expected(t)
    # M_w: the stacked rate fit has one bias per channel, and each series (x, y, z up) has its
    # own g-drift offset; with zero-mean commanded rates only the vertical Earth rate
    # correlates the rate column with that offset, a leak of ~1e-8 of s_jj into s_jm
    sjj = {n: abs(exp[f"scale_factor_{n.split('_')[-1][0]}"]) for n in N_S}
    rel = kit.relative_errors(r.estimates["gyr"], exp, sjj, N_S)
    assert max(rel.values()) < 3e-8, sorted(rel.items(), key=lambda kv: -kv[1])[:3]
    for tgt, names in (("gd", N_G), ("g2", N_2)):   # chained: S carries that leak along
        scale = {n: max(abs(exp[m]) for m in names if m[:6] == n[:6]) for n in names}
        rel = kit.relative_errors(r.estimates[tgt], exp, scale, names)
        assert max(rel.values()) < 1e-8, (tgt, sorted(rel.items(), key=lambda kv: -kv[1])[:3])
    # with the true M_w the schemes are exact on the block's readings
    from stdlib_procedures.imu_gdrift import gyro_g2_drift_11pos, gyro_g_drift_8pos

    S = {n: (exp[n], 0.0) for n in N_S}
    calls = {s.target: s.id for s in plan.commands() if s.op == "begin_call"}
    kw = dict(fixed=S, gravity=G, latitude=np.radians(LAT))
    for tgt, fn, names in (("gd", gyro_g_drift_8pos, N_G), ("g2", gyro_g2_drift_11pos, N_G + N_2)):
        rows = [x.row for x in r.readings if x.call == calls[tgt]]
        rel = kit.relative_errors(fn(rows, **kw), exp, None, names)
        assert max(rel.values()) < 1e-10, (tgt, sorted(rel.items(), key=lambda kv: -kv[1])[:3])
    g2 = r.estimates["g2"]
    assert "squares_aliased" in g2.flags
    # the truth reader gives the raw block matrices (no aliasing) for every imu.gyro_* output
    assert expected_value({"gb1": t}, "imu.gyro_g_drift_8pos", "g_sens_matrix_xy") == \
        pytest.approx(block_matrices(t)["M_g"][0, 1], rel=1e-15)
    assert expected_value({"gb1": t}, "imu.gyro_triad_rates", "cross_coupling_zx") == \
        pytest.approx(block_matrices(t)["M_w"][2, 0], rel=1e-15)
    assert expected_value({"gb1": t}, "imu.gyro_g2_drift_11pos", "g2_matrix_z_zx") == \
        pytest.approx(block_matrices(t)["M_2g"][2, 2], rel=1e-15)
    assert expected_value({"gb1": t}, "gyro.dtg_polar", "bias_x") is None


def test_monte_carlo_coverage(kit, setup):
    rig, plan = setup
    runs = int(os.environ.get("INERTEST_GYROBLOCK_MC", "0"))
    covs = {k: kit.Coverage(f"gyro block {k}") for k in ("gyr", "gd", "g2")}
    rng = np.random.default_rng(77)
    for i in range(runs or 6):
        t = block_truth(rng)
        exp = scheme_expected(t)
        r = kit.dry_run(plan, rig, {"gb1": t}, seed=770000 + i)
        for key, names in (("gyr", N_S), ("gd", N_G), ("g2", N_2)):
            est = r.estimates[key]
            covs[key].add(kit.z_scores(est, exp, names), {n: est[n].dof for n in names})
    for cov in covs.values():
        print(cov.summary())
        if runs:
            cov.check()
        else:
            assert cov.coverage > 0.85 and cov.zmax < 5, cov.summary()
