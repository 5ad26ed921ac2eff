"""Closed-loop dry runs of gyro.rate_table (20-gyros Part B) on the FMU rig: rate_gyro truth ->
model on the rate table (Earth rate in the kinematics) -> plan -> estimator.

The CI Monte-Carlo set is small and seeded; ``INERTEST_RATEGYRO_MC=200`` (make verify) runs the
coverage check with the 95 +- 3 % tolerance.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

OMEGA_E = 7.2921150e-5
MC_RUNS = int(os.environ.get("INERTEST_RATEGYRO_MC", "0") or 0)
ROLES = ["table", "rate_gyro"]
FAST = "average: 2 s, zero_dwell: 2 s, settle: 0.1 s, settle_revs: 0"
RATES = "rates: [90 deg/s, 180 deg/s, 270 deg/s, 360 deg/s]"
LINE = ["bias", "scale_factor", "bias_in", "scale_factor_plus", "scale_factor_minus",
        "scale_factor_asymmetry", "poly_c0", "poly_c1", "poly_c2", "poly_c3", "poly_c4"]
PAIRS = [f"pair_scale_factor_{j}" for j in range(1, 5)]


def gyro_truth(rng, *, noise=True, **over):
    """A rate_gyro truth at the reference temperature (no chamber: T_case = T0)."""
    if rng is None:
        t = {"S0": 0.5729578, "u0": 2.5}
    else:
        t = {"S0": 0.5729578 * (1 + rng.uniform(-0.05, 0.05)), "u0": rng.uniform(2.4, 2.6)}
    t.update(sigma_u=3e-4 if noise else 0.0, allan_N=2e-5 if noise else 0.0)
    t.update(over)
    return t


def expected(t, T=298.15):
    from rigs.fmu.truth import rate_gyro_expected

    names = LINE + PAIRS + ["dead_zone", "threshold", "hysteresis", "h_play"]
    out = {n: rate_gyro_expected(t, n, T) for n in names}
    S = out["scale_factor"]
    for p in PAIRS:
        out[p] = S
    return out


@pytest.fixture(scope="module")
def rig(kit, tmp_path_factory):
    return kit.write_rig(tmp_path_factory.mktemp("rate_gyro"), ROLES)


@pytest.fixture(scope="module")
def plan(kit, rig):
    call = f"  cal = gyro.rate_table(table: table, gyro: rate_gyro, {RATES}, {FAST})"
    return kit.compile_plan(kit.method_text(ROLES, call, dut="gyro"), rig)


def _run(kit, plan, rig, t, seed=1):
    return kit.dry_run(plan, rig, {"rg1": t}, seed=seed).estimates["cal"]


def test_whole_revolutions_and_pairs_back_to_back(plan):
    recs = [s for s in plan.commands() if s.op == "record"]
    rates = [s.tags["rate"] for s in recs]
    assert rates[0] == 0 and rates[-1] == 0
    assert rates[1:-1] == pytest.approx([s * math.radians(r) for r in (90, 180, 270, 360)
                                         for s in (1, -1)])
    for s in recs[1:-1]:
        turns = abs(s.tags["rate"]) * s.seconds / (2 * math.pi)
        assert turns == pytest.approx(round(turns)) and s.seconds >= 2.0 - 1e-9


def test_noise_free_line_hits_truth(kit, plan, rig):
    t = gyro_truth(None, noise=False)
    est = _run(kit, plan, rig, t)
    e = expected(t)
    rel = kit.relative_errors(est, e, {"scale_factor_asymmetry": 1.0, "poly_c2": 1.0,
                                        "poly_c3": 1.0, "poly_c4": 1.0}, LINE + PAIRS)
    assert max(rel.values()) < 1e-10, sorted(rel.items(), key=lambda kv: -kv[1])[:3]
    # the raw intercept carries the vertical Earth rate: a0 = bias + a1 U sin(lat)
    lat = math.radians(kit.LAT_DEG)
    a0 = e["bias"] + e["scale_factor"] * OMEGA_E * math.sin(lat)
    assert est["a0"].value == pytest.approx(a0, rel=1e-12, abs=1e-12)
    assert est["nonlinearity_fs"].value < 1e-12


def test_noise_free_asymmetry_and_polynomial(kit, plan, rig):
    t = gyro_truth(None, noise=False, A=2e-3)
    est = _run(kit, plan, rig, t)
    e = expected(t)
    rel = kit.relative_errors(est, e, None, ["scale_factor_plus", "scale_factor_minus",
                                             "scale_factor_asymmetry"])
    assert max(rel.values()) < 1e-9, rel
    t = gyro_truth(None, noise=False, c2=2e-3, c3=-3e-4, c4=4e-5)
    est = _run(kit, plan, rig, t)
    e = expected(t)
    rel = kit.relative_errors(est, e, None, [f"poly_c{k}" for k in range(5)])
    assert max(rel.values()) < 1e-9, rel
    assert est["nonlinearity_fs"].value > 1e-4


def test_saturation_is_dropped_and_sets_the_range(kit, plan, rig):
    t = gyro_truth(None, noise=False, omega_max=math.radians(300))
    est = _run(kit, plan, rig, t)
    assert "saturated_steps" in est.flags
    assert any("saturated (dropped): 360 deg/s, -360 deg/s" in w for w in est.warnings)
    assert est["input_rate_range"].value == pytest.approx(math.radians(270), rel=1e-3)
    assert est["scale_factor"].value == pytest.approx(t["S0"], rel=1e-10)


def test_earth_rate_sign_ia_up_and_down(kit, rig):
    call = (f"  cal = gyro.rate_table(table: table, gyro: rate_gyro, {RATES}, {FAST}, "
            "ia_down: true)")
    plan = kit.compile_plan(kit.method_text(ROLES, call, dut="gyro"), rig)
    t = gyro_truth(None, noise=False)
    est = _run(kit, plan, rig, t)
    U = OMEGA_E * math.sin(math.radians(kit.LAT_DEG))
    # the corrected bias of both mountings is one; the raw intercepts differ by 2 S U sin(lat)
    assert est["bias"].value == pytest.approx(t["u0"], rel=1e-12)
    assert est["earth_rate_ia"].value == pytest.approx(U, rel=1e-8)
    assert est["a0"].value - est["a0_down"].value == pytest.approx(2 * t["S0"] * U, rel=1e-8)


def test_random_truths_within_4u(kit, plan, rig):
    rng = np.random.default_rng(7)
    for i in range(3):
        t = gyro_truth(rng)
        est = _run(kit, plan, rig, t, seed=300 + i)
        z = kit.z_scores(est, expected(t), LINE + PAIRS)
        assert max(z.values()) < 4, z


@pytest.mark.skipif(MC_RUNS == 0, reason="coverage Monte Carlo: INERTEST_RATEGYRO_MC=200 "
                                         "(make verify)")
def test_monte_carlo_coverage(kit, plan, rig):
    def make(rng):
        t = gyro_truth(rng)
        return {"rg1": t}, expected(t)

    cov = kit.monte_carlo("gyro.rate_table", plan, rig, make, runs=MC_RUNS, seed=21,
                          names=LINE + PAIRS)
    cov.check()


def test_small_monte_carlo(kit, plan, rig):
    """20 seeded runs in CI: no |err| >= 4u, k = 2 coverage near its expectation."""
    def make(rng):
        t = gyro_truth(rng)
        return {"rg1": t}, expected(t)

    cov = kit.monte_carlo("gyro.rate_table", plan, rig, make, runs=20, seed=5, names=LINE + PAIRS)
    cov.check(tol=0.1)
