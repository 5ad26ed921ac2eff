"""Closed-loop dry runs of gyro.centrifuge: floated gyro on the fixture stage of the centrifuge
arm (centrifuge + floated_gyro FMUs) -> all nine drift coefficients.

Noise-free at the pole (no Earth rate through the turning input axis) to ~1e-10 with unequal kII
and kSS from three levels; the Earth-rate residue at a mid latitude inside the reported u; a
seeded Monte-Carlo coverage (INERTEST_GYROENV_MC=200 in `make verify`); errata of the spec: the
spin rate is computed from w = omega^2 R, the kI/kS pairing, the centrifuge signs agree with
specific force, one level cannot separate kII from kSS.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

import gyroenv_kit as K

FAST = "dwell: 5 s, settle: 1 s"


def call(extra: str = "") -> str:
    return f"gyro.centrifuge(arm: arm, fgyro: gyro, radius: 1 m, {FAST}{extra})"


@pytest.fixture(scope="module")
def rigs(tmp_path_factory):
    d = tmp_path_factory.mktemp("gcf")
    return {"pole": K.write_rig(d, "centrifuge", lat=90.0),
            "mid": K.write_rig(d, "centrifuge", lat=50.45, rate_noise=1e-5)}


def test_noise_free_recovers_all_nine_with_unequal_kII_kSS(rigs):
    rig = rigs["pole"]
    plan = K.plan_for(rig, "centrifuge", call(", levels: [10 g, 20 g, 30 g]"))
    t = K.truth(None, noise=False)  # kII = -0.06, kSS = 0.04 (deg/h)/g^2: asymmetric
    est = K.dry_run(plan, rig, t)
    for n, k in K.FLOATED.items():
        assert est.parameters[n].value == pytest.approx(t[k], rel=1e-10, abs=1e-22), n
    # the closed forms of the spec (symmetric bearing) per level: kII - kSS and the rest exact
    for cf in est.extra["closed_form"].values():
        assert cf["g2_II_minus_SS"] == pytest.approx(t["kII"] - t["kSS"], rel=1e-9)
        for n in ("g_sens_O", "g_sens_I", "g_sens_S", "g2_OS", "g2_IO", "g2_IS"):
            assert cf[n] == pytest.approx(t[K.FLOATED[n]], rel=1e-8), n


#: the rebalance loop's lag on the first sample after a settle leaves ~1e-7 of the Earth rate at
#: the default 20 Hz: a fast loop isolates the estimator's own error
FAST_LOOP = {"tf_bandwidth": 200.0}


def test_noise_free_mid_latitude_with_the_monte_carlo_truth(tmp_path):
    """The Monte-Carlo setup noise-free (mid latitude, random coefficients of seed 10 000): the
    Earth rate turning through the IA must average out of every dwell. Regression: 51 samples of
    0.1 s over the 8-revolution window (5.076 s) left a residue of the same phase pattern in
    every trial (mean z of g2_OS -1.1, g2_SS -0.9 over 40 trials); the checker now samples the
    whole-revolution window at window / n."""
    rig = K.write_rig(tmp_path, "centrifuge", lat=50.45)
    plan = K.plan_for(rig, "centrifuge", call(""))
    for s in (s for s in plan.commands() if type(s).__name__ == "Record"):
        n = round(s.seconds / s.interval)
        assert n * s.interval == pytest.approx(s.seconds, rel=1e-12) and s.interval >= 0.1
    for seed in (10_000, 10_001):
        t = K.truth(np.random.default_rng(seed), noise=False, **FAST_LOOP)
        est = K.dry_run(plan, rig, t, seed=seed)
        for n, k in K.FLOATED.items():
            assert est.parameters[n].value == pytest.approx(t[k], rel=1e-10), (seed, n)
        # the Type B of the Earth-rate residue follows: nothing left at the commanded rate
        assert max(est.extra["earth_residue_u"]) < 1e-12 * 7.3e-5


def test_errata_spin_rate_from_w_and_textbook_signs(rigs):
    """C.9: the rate is sqrt(w/R), never a printed table; C.2: centrifuge signs agree with
    specific force (kI > 0 gives C2 > 0 in both orientations); C.1: kI multiplies f_I."""
    rig = rigs["pole"]
    plan = K.plan_for(rig, "centrifuge", call(", levels: [10 g, 20 g]"))
    spins = sorted({round(s.rate, 12) for s in plan.commands() if type(s).__name__ == "Spin"})
    assert spins == [pytest.approx(math.sqrt(10 * K.GN / 1.0), rel=1e-15),
                     pytest.approx(math.sqrt(20 * K.GN / 1.0), rel=1e-15)]
    zero = {k: 0.0 for k in K.FLOATED.values()}
    est = K.dry_run(plan, rig, K.truth(None, noise=False, **{**zero, "kI": 1e-7}))
    for key, C in est.extra["fourier"].items():
        assert C[2] == pytest.approx(1e-7 * float(key.split("@")[1]), rel=1e-9), key
    assert est.parameters["g_sens_I"].value == pytest.approx(1e-7, rel=1e-10)
    assert abs(est.parameters["g_sens_S"].value) < 1e-17
    est = K.dry_run(plan, rig, K.truth(None, noise=False, **{**zero, "kS": 1e-7}))
    assert est.parameters["g_sens_S"].value == pytest.approx(1e-7, rel=1e-10)
    assert abs(est.parameters["g_sens_I"].value) < 1e-17


def test_one_level_needs_the_symmetric_bearing(rigs):
    rig = rigs["pole"]
    res = K.check(rig, "centrifuge", call(", levels: [10 g]"))
    assert res.plan is None
    text = res.sink.render()
    assert "E280" in text and "two or more nonzero levels" in text
    plan = K.plan_for(rig, "centrifuge", call(", levels: [10 g], symmetric_bearing: true"))
    t = K.truth(None, noise=False, kII=-K.truth(None)["kSS"])
    est = K.dry_run(plan, rig, t)
    for n, k in K.FLOATED.items():
        assert est.parameters[n].value == pytest.approx(t[k], rel=1e-10, abs=1e-22), n


def test_stage_indexes_while_the_arm_spins(rigs):
    """The stage moves do not stop the arm: every dwell of a level sees the same w."""
    rig = rigs["pole"]
    plan = K.plan_for(rig, "centrifuge", call(", levels: [10 g, 20 g]"))
    from inertest_dsl.api import run_method
    from rigs.fmu.rig import FmuRig

    fr = FmuRig(rig, truth={"fg1": K.truth(None, noise=False)}, seed=2)
    try:
        r = run_method(plan, fr, dut={"serial": "x"}, keep_raw=False, seed=2)
        assert not fr.centrifuges["cf1"].moving() and fr.centrifuges["cf1"].stage_index == 0.0
    finally:
        fr.close()
    rows = [x.row for x in r.readings]
    for row in rows:
        assert row["spin_rate_sq"] == pytest.approx(row["level"], rel=1e-12)
    assert sorted({round(x["angle"], 9) for x in rows}) == [round(math.radians(a), 9)
                                                             for a in range(0, 360, 45)]


def _coverage(rig, n: int, seed0: int) -> tuple[float, list[dict]]:
    plan = K.plan_for(rig, "centrifuge", call(""))
    zs = []
    for k in range(n):
        rng = np.random.default_rng(seed0 + k)
        t = K.truth(rng)
        zs.append(K.normalised_errors(K.dry_run(plan, rig, t, seed=seed0 + k), t, K.FLOATED))
    return K.coverage(zs), zs


def test_seeded_monte_carlo_mid_latitude(rigs):
    """With noise and the Earth rate turning through the IA: every coefficient within 4u,
    k = 2 coverage of the 12 x 9 values plausible."""
    cov, zs = _coverage(rigs["mid"], 12, 700)
    assert max(abs(v) for z in zs for v in z.values()) < 4.0
    assert cov >= 0.85


@pytest.mark.skipif(not os.environ.get("INERTEST_GYROENV_MC"),
                    reason="coverage run: INERTEST_GYROENV_MC=200 (make verify)")
def test_coverage_200():
    import pathlib
    import tempfile

    n = int(os.environ["INERTEST_GYROENV_MC"])
    rig = K.write_rig(pathlib.Path(tempfile.mkdtemp()), "centrifuge", lat=50.45,
                      rate_noise=1e-5)
    cov, _ = _coverage(rig, n, 10_000)
    print(f"gyro.centrifuge k=2 coverage over {n} runs x 9 coefficients: {cov:.3f}")
    assert 0.92 <= cov <= 0.98


def test_rate_range_limits_the_input_axis_only(tmp_path):
    """The arm turns the gyro about its OA at hundreds of deg/s by design; the rate range of
    the floated gyro limits the rate about its IA (E235 when the IA is along the spin axis)."""
    rig = K.write_rig(tmp_path, "centrifuge", gyro_envelope='rate_range = "10 deg/s"')
    assert K.check(rig, "centrifuge", call("")).plan is not None
    src = K.method("centrifuge", "x").replace(
        "  r = x\n", "  mount dut on arm: y along spin, x along inward\n"
        "  arm.spin 10 g\n  record gyro.i_tm for 1 s as r()\n  arm.stop\n")
    from inertest_dsl.check import check_source
    from inertest_dsl.source import SourceText

    text = check_source(SourceText("ia.itm", src), rig).sink.render()
    assert "E235" in text and "rate about its input axis" in text, text


# ---------------------------------------------------------------- direction reversal, IA tilt
EPS = 2e-3  # rad: the IA tilted toward the spin axis (mount misalignment C6 of the centrifuge)
EPS_MEAS = 1.8e-3  # rad: that tilt as measured
QUICK = ("gyro.centrifuge(arm: arm, fgyro: gyro, radius: 1 m, dwell: 2 s, settle: 0.5 s, "
         "angles: [0 deg, 72 deg, 144 deg, 216 deg, 288 deg]{})")


def tilted_rig(dir_, eps: float = EPS, lat: float = 90.0, rate_noise: float = 0.0):
    from inertest_dsl.rigfile import load_rig

    base = K.write_rig(dir_, "centrifuge", lat=lat, rate_noise=rate_noise)
    text = base.path.read_text(encoding="utf-8") if hasattr(base.path, "read_text") else \
        open(base.path, encoding="utf-8").read()
    text = text.replace("par_rate_noise =", f"par_mount_tilt = {eps!r}\npar_rate_noise =")
    p = dir_ / f"tilted_{eps:g}_{lat:g}_{rate_noise:g}.toml"
    p.write_text(text, encoding="utf-8")
    return load_rig(p)


@pytest.fixture(scope="module")
def tilted(tmp_path_factory):
    d = tmp_path_factory.mktemp("gcf_tilt")
    return {"pole": tilted_rig(d), "mid": tilted_rig(d, lat=50.45, rate_noise=1e-5)}


def test_reversal_measures_the_leak_and_removes_it(tilted):
    """Self-check of the spec: an IA tilt leaks omega_c sin(eps) (~ 0.02 rad/s at 10 g, 10^5
    times the drift); run one way the bias absorbs it, reversed the leak is measured and the
    drift coefficients are back near truth (what is left is the tilt's O(eps) change of the
    specific-force projections, not leakage)."""
    rig = tilted["pole"]
    t = K.truth(None, noise=False)
    one_way = K.dry_run(K.plan_for(rig, "centrifuge", QUICK.format("")), rig, t)
    assert abs(one_way.parameters["bias"].value - t["w0"]) > 1e3 * abs(t["w0"])
    est = K.dry_run(K.plan_for(rig, "centrifuge", QUICK.format(", reverse: true")), rig, t)
    for o in ("up", "down"):
        assert est.parameters[f"leak_tilt_{o}"].value == pytest.approx(math.sin(EPS), rel=1e-9)
    for key, v in est.extra["leak_rate"].items():
        w = float(key.split("@")[1])
        assert v == pytest.approx(math.sqrt(w) * math.sin(EPS), rel=1e-9), key
    # the vertical Earth rate through the tilt does not reverse: it stays in the bias
    assert est.parameters["bias"].value == pytest.approx(t["w0"] + 7.2921150e-5 * math.sin(EPS),
                                                         rel=1e-2)
    for n in ("g_sens_O", "g_sens_I", "g_sens_S", "g2_II", "g2_SS"):
        assert est.parameters[n].value == pytest.approx(t[K.FLOATED[n]], rel=0.05), n


def test_measured_tilt_gives_truth_to_1e_10(tilted):
    """The measured tilt enters the geometry: noise-free exact one way, and reversed with a
    leak of zero."""
    rig = tilted["pole"]
    t = K.truth(None, noise=False)
    for extra in (f", ia_tilt: {EPS!r} rad", f", ia_tilt: {EPS!r} rad, reverse: true"):
        est = K.dry_run(K.plan_for(rig, "centrifuge", QUICK.format(extra)), rig, t)
        for n, k in K.FLOATED.items():
            assert est.parameters[n].value == pytest.approx(t[k], rel=1e-10, abs=1e-22), (n, extra)
        assert "tilt_exceeds_budget" not in est.flags
    for o in ("up", "down"):
        assert abs(est.parameters[f"leak_tilt_{o}"].value) < 1e-12


def test_reversed_mid_latitude_measured_tilt_to_1e_10(tmp_path):
    """The reversed Monte-Carlo scheme noise-free with the tilt measured exactly, at mid latitude
    with a random truth: the turning Earth rate averages out, the vertical one through the tilt
    is subtracted (regression of the mean z of g2_OS -1.2, g2_II +1.0)."""
    rig = tilted_rig(tmp_path, lat=50.45)
    plan = K.plan_for(rig, "centrifuge", call(f", levels: [10 g, 20 g], reverse: true, "
                                              f"ia_tilt: {EPS!r} rad, "
                                              "angles: [0 deg, 60 deg, 120 deg, 180 deg, "
                                              "240 deg, 300 deg]"))
    t = K.truth(np.random.default_rng(30_000), noise=False, **FAST_LOOP)
    est = K.dry_run(plan, rig, t, seed=30_000)
    for n, k in K.FLOATED.items():
        assert est.parameters[n].value == pytest.approx(t[k], rel=1e-10), n
    for o in ("up", "down"):
        assert abs(est.parameters[f"leak_tilt_{o}"].value) < 1e-12


def test_tilt_guard_flags_a_one_way_run(tilted):
    """ia_tilt 2 mrad at up to 20 g leaks 0.028 rad/s of arm rate: beyond 10 x a 0.01 deg/h
    resolution; flagged one way, not when reversed; the leaked rates are reported."""
    rig = tilted["pole"]
    t = K.truth(None, noise=False)
    res = f", ia_tilt: {EPS!r} rad, resolution: 0.01 deg/h"
    est = K.dry_run(K.plan_for(rig, "centrifuge", QUICK.format(res)), rig, t)
    assert "tilt_exceeds_budget" in est.flags
    leak = est.extra["tilt_leakage"]
    assert leak["arm_rate"] == pytest.approx(math.sqrt(20 * K.GN) * math.sin(EPS), rel=1e-12)
    assert leak["earth_rate"] == pytest.approx(7.2921150e-5 * math.sin(EPS), rel=1e-9)
    assert any("leaks" in w and "reverse the direction" in w for w in est.warnings)
    est = K.dry_run(K.plan_for(rig, "centrifuge", QUICK.format(res + ", reverse: true")), rig, t)
    assert "tilt_exceeds_budget" not in est.flags
    est = K.dry_run(K.plan_for(rig, "centrifuge", QUICK.format(", ia_tilt: 1e-9 rad, "
                                                               "resolution: 0.01 deg/h")), rig, t)
    assert "tilt_exceeds_budget" not in est.flags


def test_reversal_turns_the_arm_both_ways(tilted):
    """The plan spins -w for the reversed dwells (same omega^2 R); the records say so."""
    rig = tilted["pole"]
    plan = K.plan_for(rig, "centrifuge", QUICK.format(", reverse: true"))
    spins = [s.rate for s in plan.commands() if type(s).__name__ == "Spin"]
    assert sorted({round(r, 9) for r in spins}) == sorted(
        {round(s * math.sqrt(w * K.GN), 9) for w in (10, 20) for s in (1, -1)})


def _coverage_reversed(rig, n: int, seed0: int) -> tuple[float, list[dict]]:
    # the tilt measured to 0.2 mrad: the reversal measures the rest, sin(eps) - sin(eps_meas)
    plan = K.plan_for(rig, "centrifuge", call(f", levels: [10 g, 20 g], reverse: true, "
                                              f"ia_tilt: {EPS_MEAS!r} rad, "
                                              "angles: [0 deg, 60 deg, 120 deg, 180 deg, "
                                              "240 deg, 300 deg]"))
    names = {**K.FLOATED}
    zs = []
    for k in range(n):
        rng = np.random.default_rng(seed0 + k)
        t = K.truth(rng)
        est = K.dry_run(plan, rig, t, seed=seed0 + k)
        z = K.normalised_errors(est, t, names)
        for o in ("up", "down"):
            p = est.parameters[f"leak_tilt_{o}"]
            z[f"leak_{o}"] = (p.value - (math.sin(EPS) - math.sin(EPS_MEAS))) / p.u
        zs.append(z)
    return K.coverage(zs), zs


def test_seeded_monte_carlo_reversed_with_tilt(tmp_path):
    """Noise, Earth rate turning through the IA and a 2 mrad tilt, measured as 1.8 mrad: the
    reversal measures the 0.2 mrad rest (and each coefficient stays within its u)."""
    rig = tilted_rig(tmp_path, lat=50.45, rate_noise=1e-5)
    cov, zs = _coverage_reversed(rig, 6, 900)
    assert max(abs(v) for z in zs for v in z.values()) < 4.0
    assert cov >= 0.8


@pytest.mark.skipif(not os.environ.get("INERTEST_GYROENV_MC"),
                    reason="coverage run: INERTEST_GYROENV_MC=200 (make verify)")
def test_coverage_200_reversed_with_tilt():
    import pathlib
    import tempfile

    n = int(os.environ["INERTEST_GYROENV_MC"])
    rig = tilted_rig(pathlib.Path(tempfile.mkdtemp()), lat=50.45, rate_noise=1e-5)
    cov, zs = _coverage_reversed(rig, n, 30_000)
    leak = float(np.mean([abs(z[f"leak_{o}"]) <= 2 for z in zs for o in ("up", "down")]))
    print(f"gyro.centrifuge reversed, 2 mrad IA tilt measured as 1.8: k=2 coverage over {n} runs x 11 outputs: "
          f"{cov:.3f} (leak_tilt alone {leak:.3f})")
    assert 0.92 <= cov <= 0.98
