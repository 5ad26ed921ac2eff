"""Closed-loop dry runs of gyro.rate_repeatability and gyro.rate_sf_temperature on the FMU rig.

Repeatability: the rate_gyro model draws a scale factor and bias per mounting (FMU input
``run_index``, set by the FMU rig at every ``mount``); the SD estimates must follow the chi-square
law of the injected SDs. Temperature: known kappa_S, kappa_0 behind a (fast) chamber, and the soak
guard. ``INERTEST_RATEGYRO_MC=200`` (make verify) runs the Monte-Carlo checks with 200 trials.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from scipy import stats as sps

MC_RUNS = int(os.environ.get("INERTEST_RATEGYRO_MC", "0") or 0)
FAST = ("rates: [90 deg/s, 180 deg/s], average: 2 s, zero_dwell: 2 s, settle: 0.1 s, "
        "settle_revs: 0")
REP = f"runs: 5, off_time: 10 s, {FAST}"
TEMP = (f"temperatures: [20 degC, 0 degC, 40 degC, 60 degC, 20 degC], {FAST}, ramp: 60 K/min, "
        "tolerance: 1e-6 K, window: 60 s, timeout: 1 h")


def gyro(rng=None, noise=True, **over):
    t = {"S0": 0.5729578, "u0": 2.5, "T0": 293.15, "sigma_u": 3e-4 if noise else 0.0}
    if rng is not None:
        t["S0"] *= 1 + rng.uniform(-0.05, 0.05)
        t["u0"] = rng.uniform(2.4, 2.6)
    t.update(over)
    return t


@pytest.fixture(scope="module")
def table_rig(kit, tmp_path_factory):
    return kit.write_rig(tmp_path_factory.mktemp("rg_rep"), ["table", "rate_gyro"])


@pytest.fixture(scope="module")
def chamber_rig(kit, tmp_path_factory):
    return kit.write_rig(tmp_path_factory.mktemp("rg_temp"), ["table", "chamber", "rate_gyro"])


@pytest.fixture(scope="module")
def rep_plan(kit, table_rig):
    call = f"  rep = gyro.rate_repeatability(table: table, gyro: rate_gyro, {REP})"
    return kit.compile_plan(kit.method_text(["table", "rate_gyro"], call, dut="gyro"), table_rig)


def _temp_plan(kit, rig, extra=""):
    call = f"  tc = gyro.rate_sf_temperature(chamber: chamber, table: table, gyro: rate_gyro, {TEMP}{extra})"
    return kit.compile_plan(kit.method_text(["table", "chamber", "rate_gyro"], call, dut="gyro"), rig)


def test_power_cycle_is_a_prompt_and_a_wait(rep_plan):
    steps = list(rep_plan.commands())
    prompts = [s.text for s in steps if s.op == "prompt"]
    assert sum("Power the gyro off" in p for p in prompts) == 4
    assert sum(s.op == "mount" for s in steps) == 5
    assert sum(s.op == "begin_call" and s.procedure == "gyro.rate_table" for s in steps) == 5


def test_per_run_draws_are_recovered_exactly(kit, rep_plan, table_rig):
    """Noise-free within each run: the per-run scale factors and biases are the model's draws,
    so the reported SDs are the sample SDs of the draws."""
    t = gyro(noise=False, sigma_S_run=1e-3, sigma_u0_run=2e-3)
    r = kit.dry_run(rep_plan, table_rig, {"rg1": t})
    est = r.estimates["rep"]
    runs = est.extra["runs"]
    S = np.array([x["scale_factor"] for x in runs])
    B = np.array([x["bias"] for x in runs])
    assert np.unique(np.round(S, 12)).size == 5          # one draw per mounting
    assert est["scale_factor_sd"].value == pytest.approx(np.std(S, ddof=1), rel=1e-12)
    assert est["bias_sd"].value == pytest.approx(np.std(B, ddof=1), rel=1e-12)
    assert est["scale_factor_sd_ppm"].value == pytest.approx(np.std(S, ddof=1) / S.mean(),
                                                             rel=1e-12)
    assert "scale_factor_scatter_exceeds_within_run" in est.flags
    # without draws the runs agree to rounding and the scatter is within the run uncertainty
    est0 = kit.dry_run(rep_plan, table_rig, {"rg1": gyro()}).estimates["rep"]
    assert not any("scatter_exceeds" in f for f in est0.flags)


def _sd_trials(kit, plan, rig, n, seed):
    """Per trial q = (N - 1) s² / σ² of scale factor and bias (chi-square, 4 dof): the fraction
    inside the central 90 % interval and the pooled sum of q."""
    rng = np.random.default_rng(seed)
    qs = []
    for i in range(n):
        sS, sb = rng.uniform(5e-4, 2e-3), rng.uniform(1e-3, 5e-3)
        t = gyro(rng, noise=False, sigma_S_run=sS, sigma_u0_run=sb)
        est = kit.dry_run(plan, rig, {"rg1": t}, seed=seed * 1000 + i).estimates["rep"]
        assert len(est.extra["runs"]) == 5
        qs += [4 * est["scale_factor_sd"].value ** 2 / (sS * t["S0"]) ** 2,
               4 * est["bias_sd"].value ** 2 / sb ** 2]
    q = np.array(qs)
    lo, hi = sps.chi2.ppf([0.05, 0.95], 4)
    return float(np.mean((q >= lo) & (q <= hi))), float(q.sum()), q.size


def test_sd_follows_chi_square_small(kit, rep_plan, table_rig):
    _, total, m = _sd_trials(kit, rep_plan, table_rig, 8, 7)
    lo, hi = sps.chi2.ppf([0.001, 0.999], 4 * m)
    assert lo <= total <= hi, (total, lo, hi)


@pytest.mark.skipif(MC_RUNS == 0, reason="Monte Carlo: INERTEST_RATEGYRO_MC=200")
def test_sd_follows_chi_square(kit, rep_plan, table_rig):
    frac, total, m = _sd_trials(kit, rep_plan, table_rig, MC_RUNS, 8)
    print(f"gyro.rate_repeatability: {MC_RUNS} trials, {m} SDs: 90 % chi-square interval holds "
          f"{frac:.4f}; pooled q {total:.1f} (expected {4 * m})")
    assert abs(frac - 0.90) <= 0.03, frac
    lo, hi = sps.chi2.ppf([0.001, 0.999], 4 * m)
    assert lo <= total <= hi, (total, lo, hi)


def test_too_few_runs_are_refused_and_few_warned():
    from inertest_dsl.errors import ProcedureError
    from stdlib_procedures._result import param
    from inertest_dsl.estimates import Estimate
    from stdlib_procedures.gyro_rate_runs import rate_repeatability

    def est(S, b):
        return Estimate("gyro.rate_table", {"scale_factor": param("scale_factor", S, 1e-5, "V/(rad/s)"),
                                             "bias": param("bias", b, 1e-5, "V")})

    with pytest.raises(ProcedureError, match="at least 3 runs"):
        rate_repeatability({1: est(0.5, 2.5), 2: est(0.5001, 2.5)})
    r = rate_repeatability({1: est(0.5, 2.5), 2: est(0.5001, 2.5), 3: est(0.4999, 2.5002)})
    assert any("at least 5 recommended" in w for w in r.warnings)
    assert r["scale_factor_sd"].value == pytest.approx(1e-4)


def test_sf_temperature_noise_free_recovers_the_tempcos(kit, chamber_rig):
    plan = _temp_plan(kit, chamber_rig)
    t = gyro(noise=False, kappa_S=-2e-4, kappa_0=1e-4)
    est = kit.dry_run(plan, chamber_rig, {"rg1": t}).estimates["tc"]
    for n, v in {"scale_factor": t["S0"], "bias": t["u0"], "scale_factor_tempco_rel": -2e-4,
                 "bias_tempco": 1e-4, "scale_factor_tempco": -2e-4 * t["S0"],
                 "bias_tempco_in": 1e-4 / t["S0"]}.items():
        assert est[n].value == pytest.approx(v, rel=1e-8), n
    assert abs(est["thermal_hysteresis_sf"].value) < 1e-10 * t["S0"]
    assert "soak_not_met" not in est.flags


def test_sf_temperature_noisy_within_4u(kit, chamber_rig):
    plan = _temp_plan(kit, chamber_rig)
    rng = np.random.default_rng(2)
    t = gyro(rng, kappa_S=rng.uniform(-3e-4, 3e-4), kappa_0=rng.uniform(-2e-4, 2e-4))
    est = kit.dry_run(plan, chamber_rig, {"rg1": t}, seed=5).estimates["tc"]
    z = kit.z_scores(est, {"scale_factor": t["S0"], "bias": t["u0"],
                           "scale_factor_tempco_rel": t["kappa_S"], "bias_tempco": t["kappa_0"]})
    assert max(z.values()) < 4, z


def test_sf_temperature_short_soak_is_flagged(kit, chamber_rig):
    """The DUT lags its case by 5 min; a soak on a 0.5 K band over 20 s ends while it still
    drifts: the guard (0.05 K) names the runs whose mean DUT temperature is off the setpoint."""
    plan = kit.compile_plan(kit.method_text(
        ["table", "chamber", "rate_gyro"],
        "  tc = gyro.rate_sf_temperature(chamber: chamber, table: table, gyro: rate_gyro, "
        f"temperatures: [20 degC, 0 degC, 40 degC, 20 degC], {FAST}, ramp: 60 K/min, "
        "tolerance: 0.5 K, window: 20 s, timeout: 1 h, soak_guard: 0.05 K)", dut="gyro"),
        chamber_rig)
    est = kit.dry_run(plan, chamber_rig, {"rg1": gyro(tau_th=300.0)}).estimates["tc"]
    assert "soak_not_met" in est.flags
    assert any("soak criterion not met" in w for w in est.warnings)
