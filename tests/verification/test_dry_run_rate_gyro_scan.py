"""Closed-loop dry runs of gyro.rate_threshold and gyro.rate_hysteresis on the FMU rig.

Truths are the A.1 chain with the feature under test (dead zone and threshold, or play) and a
linear characteristic. ``INERTEST_RATEGYRO_MC=200`` (make verify) runs the coverage checks.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from stdlib_procedures.gyro_threshold import rate_threshold

MC_RUNS = int(os.environ.get("INERTEST_RATEGYRO_MC", "0") or 0)
ROLES = ["table", "rate_gyro"]
DEG = math.pi / 180
THRESH = ("zoom: 0.06 deg/s, steps: 12, settle: 0.5 s, average: 2 s, min_angle: 0.01 deg, "
          "zero_dwell: 2 s")
HYST = "span: 90 deg/s, levels: 7, average: 2 s, settle: 0.1 s, settle_revs: 0, precondition: 0.5 s"
TH_NAMES = ["dead_zone_plus", "dead_zone_minus", "threshold_plus", "threshold_minus",
            "dead_zone", "threshold"]


def truth(rng, noise=True, **over):
    t = {"S0": 0.5729578, "u0": 2.5, "sigma_u": 2e-4 if noise else 0.0}
    if rng is not None:
        t["S0"] *= 1 + rng.uniform(-0.05, 0.05)
        t["u0"] = rng.uniform(2.4, 2.6)
    t.update(over)
    return t


def th_truth(rng, noise=True):
    d = 0.012 * DEG if rng is None else rng.uniform(0.008, 0.016) * DEG
    t_th = 0.03 * DEG if rng is None else rng.uniform(0.025, 0.035) * DEG
    return truth(rng, noise, d=d, t_th=t_th)


def th_expected(t):
    return {"dead_zone_plus": t["d"], "dead_zone_minus": t["d"], "dead_zone": t["d"],
            "threshold_plus": t["t_th"], "threshold_minus": t["t_th"], "threshold": t["t_th"]}


@pytest.fixture(scope="module")
def rig(kit, tmp_path_factory):
    return kit.write_rig(tmp_path_factory.mktemp("rate_gyro_scan"), ROLES)


@pytest.fixture(scope="module")
def th_plan(kit, rig):
    call = f"  th = gyro.rate_threshold(table: table, gyro: rate_gyro, {THRESH})"
    return kit.compile_plan(kit.method_text(ROLES, call, dut="gyro"), rig)


@pytest.fixture(scope="module")
def hy_plan(kit, rig):
    call = f"  hy = gyro.rate_hysteresis(table: table, gyro: rate_gyro, {HYST})"
    return kit.compile_plan(kit.method_text(ROLES, call, dut="gyro"), rig)


def test_threshold_scan_is_outward_per_sign(th_plan):
    recs = [s for s in th_plan.commands() if s.op == "record"]
    rates = [s.tags["rate"] for s in recs]
    assert rates[0] == 0 and rates[13] == 0 and rates[-1] == 0
    plus, minus = rates[1:13], rates[14:26]
    assert np.all(np.diff(plus) > 0) and np.all(np.diff(minus) < 0)
    assert plus[0] == pytest.approx(0.005 * DEG) and minus[-1] == pytest.approx(-0.06 * DEG)
    # max(average, time for min_angle): 2 s from 0.005 deg/s on
    assert [s.seconds for s in recs[1:3]] == pytest.approx([2.0, 2.0])


def test_threshold_noise_free_hits_truth(kit, th_plan, rig):
    t = th_truth(None, noise=False)
    est = kit.dry_run(th_plan, rig, {"rg1": t}).estimates["th"]
    rel = kit.relative_errors(est, th_expected(t), None, TH_NAMES)
    assert max(rel.values()) < 1e-8, rel
    assert est["scale_factor"].value == pytest.approx(t["S0"], rel=1e-10)


def test_threshold_with_known_play(kit, th_plan, rig):
    """A play lags each outward branch by h: with h_play given the breakpoints are the truth."""
    t = th_truth(None, noise=False)
    t["h"] = 0.002 * DEG
    r = kit.dry_run(th_plan, rig, {"rg1": t})
    ignored = kit.relative_errors(r.estimates["th"], th_expected(t), None, TH_NAMES)
    assert min(ignored.values()) > 0.05   # the play reads as a wider dead zone
    rows = [rd.row for rd in r.readings]
    est = rate_threshold(rows, h_play=t["h"])
    rel = kit.relative_errors(est, th_expected(t), None, TH_NAMES)
    assert max(rel.values()) < 1e-8, rel


def test_threshold_unresolvable_is_flagged(kit, th_plan, rig):
    t = th_truth(None)
    t["sigma_u"] = 0.5
    est = kit.dry_run(th_plan, rig, {"rg1": t}).estimates["th"]
    assert "not_resolvable" in est.flags


def test_threshold_random_truths_within_4u(kit, th_plan, rig):
    rng = np.random.default_rng(3)
    for i in range(3):
        t = th_truth(rng)
        est = kit.dry_run(th_plan, rig, {"rg1": t}, seed=40 + i).estimates["th"]
        z = kit.z_scores(est, th_expected(t), TH_NAMES)
        assert max(z.values()) < 4, z


def test_hysteresis_noise_free_is_2h(kit, hy_plan, rig):
    t = truth(None, noise=False, h=0.004 * DEG)
    est = kit.dry_run(hy_plan, rig, {"rg1": t}).estimates["hy"]
    for n, v in {"hysteresis": 2 * t["h"], "h_play": t["h"], "hysteresis_mean": 2 * t["h"],
                 "hysteresis_fs": 2 * t["h"] / (90 * DEG), "scale_factor": t["S0"]}.items():
        assert est[n].value == pytest.approx(v, rel=1e-10), n
    assert "not_significant" not in est.flags
    # the turn levels are not in the per-level table
    assert len(est.extra["level_dU"]) == 5


def test_hysteresis_zero_play_not_significant(kit, hy_plan, rig):
    est = kit.dry_run(hy_plan, rig, {"rg1": truth(None)}).estimates["hy"]
    assert "not_significant" in est.flags and "not_significant" in est["hysteresis"].flags


def test_hysteresis_random_truths_within_4u(kit, hy_plan, rig):
    rng = np.random.default_rng(4)
    for i in range(3):
        t = truth(rng, h=rng.uniform(0.002, 0.01) * DEG)
        est = kit.dry_run(hy_plan, rig, {"rg1": t}, seed=60 + i).estimates["hy"]
        z = kit.z_scores(est, {"hysteresis_mean": 2 * t["h"], "scale_factor": t["S0"]})
        assert max(z.values()) < 4, z


def _mc(kit, pid, plan, rig, target, make, names, runs, seed, tol):
    cov = kit.Coverage(pid)
    rng = np.random.default_rng(seed)
    for i in range(runs):
        t, e = make(rng)
        est = kit.dry_run(plan, rig, {"rg1": t}, seed=seed * 1000 + i).estimates[target]
        cov.add(kit.z_scores(est, e, names), {n: est.parameters[n].dof for n in names})
    cov.check(tol=tol)


def _th_case(rng):
    t = th_truth(rng)
    return t, th_expected(t)


def _hy_case(rng):
    t = truth(rng, h=rng.uniform(0.002, 0.01) * DEG)
    return t, {"hysteresis_mean": 2 * t["h"], "scale_factor": t["S0"]}


@pytest.mark.skipif(MC_RUNS == 0, reason="coverage Monte Carlo: INERTEST_RATEGYRO_MC=200")
def test_threshold_monte_carlo_coverage(kit, th_plan, rig):
    _mc(kit, "gyro.rate_threshold", th_plan, rig, "th", _th_case, TH_NAMES[:4], MC_RUNS, 31, 0.03)


@pytest.mark.skipif(MC_RUNS == 0, reason="coverage Monte Carlo: INERTEST_RATEGYRO_MC=200")
def test_hysteresis_monte_carlo_coverage(kit, hy_plan, rig):
    _mc(kit, "gyro.rate_hysteresis", hy_plan, rig, "hy", _hy_case,
        ["hysteresis_mean", "scale_factor"], MC_RUNS, 32, 0.03)


def test_small_monte_carlo_threshold_and_hysteresis(kit, th_plan, hy_plan, rig):
    """20 seeded runs each in CI: the pooled reading u give every output many dof (27 dwells
    of 9 dof; 14 of 9 or 49) and the k = 2 coverage is near its expectation."""
    _mc(kit, "gyro.rate_threshold", th_plan, rig, "th", _th_case, TH_NAMES[:4], 20, 7, 0.1)
    _mc(kit, "gyro.rate_hysteresis", hy_plan, rig, "hy", _hy_case,
        ["hysteresis_mean", "scale_factor"], 20, 8, 0.1)
    est = kit.dry_run(th_plan, rig, {"rg1": th_truth(np.random.default_rng(1))},
                      seed=9).estimates["th"]
    assert est.extra["reading_u"]["pooled"]
    assert est["threshold_plus"].dof == est["dead_zone"].dof == 27 * 9
