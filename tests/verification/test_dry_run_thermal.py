"""Closed-loop dry runs of the temperature procedures (10-accelerometers 3B) on the FMU rig.

Chamber, dividing head and accelerometer FMUs on one virtual clock: the soak waits for the DUT's
own sensor (tau_th), each grid point runs accel.tumble_2pos, the derived estimator fits the inner
results against the measured DUT temperature.

Two kinds of plans:

* the stdlib procedures as they are (random truths within 4u, noise-free recovery);
* for the Monte-Carlo coverage, method-local copies of the stdlib bodies that also declare the
  estimator parameter ``T_u`` and pass ``rate`` to the inner tumble. The stdlib procedures cannot
  pass ``T_u``, so the derived fits always use T_u = 0.5 K; the soaked DUT temperature is known
  far better than that here (T_sensor_noise = 0, soak to 0.01 K), so the stdlib plans over-cover
  (the 0.5 K term dominates u of the slopes). The copies set T_u = 1 mK.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

# coverage Monte Carlo: a small seeded set in CI (Coverage.check_small); INERTEST_DRYRUN_MC=200
# (make verify) runs the +-3 % coverage check
MC_RUNS = int(os.environ.get("INERTEST_DRYRUN_MC", "0") or 0)

ROLES = ["chamber", "head", "meter"]
SOAK = "ramp: 600 K/min, tolerance: 0.01 K, window: 10 s, timeout: 2 h, dwell: 5 s, settle: 0.1 s"
SOAK_EXACT = "ramp: 600 K/min, tolerance: 1e-9 K, window: 10 s, timeout: 4 h, dwell: 5 s, settle: 0.1 s"
ARGS = {"thermal.accel_linear": "T_test: 65 degC", "thermal.accel_piecewise": "T_1: -15 degC, T_2: 65 degC",
        "thermal.accel_cubic": ""}
NAMES = {
    "thermal.accel_linear": ["bias_x", "scale_factor_x", "bias_tempco_x", "scale_factor_tempco_x",
                             "scale_factor_tempco_rel_x"],
    "thermal.accel_piecewise": ["bias_x", "scale_factor_x", "bias_tempco_below_x", "bias_tempco_above_x",
                                "scale_factor_tempco_rel_below_x", "scale_factor_tempco_rel_above_x"],
    "thermal.accel_cubic": ["bias_x", "scale_factor_x"]
                           + [f"tempco_poly_{p}_x_{k}" for p in ("bias", "scale_factor") for k in range(4)],
}

_COMMON = """chamber: chamber, head: rotary_axis, meter: channel, T_H: temperature = 25 degC,
                    ramp: temperature_rate = 600 K/min, tolerance: temperature = 0.01 K,
                    window: time = 10 s, timeout: time = 2 h, dwell: time = 5 s,
                    settle: time = 0.1 s, rate: angular_rate = 360 deg/s,
                    nominal: temperature = 25 degC, T_u: temperature = 0.001 K"""
_BODY = """{{
  mount dut on head: z along spindle, y along zero_mark
  for T in {grid} {{
    chamber.temperature T ramp ramp
    chamber.soak until stable within tolerance over window timeout timeout
    cal[T] = accel.tumble_2pos(head: head, meter: meter, dwell: dwell, settle: settle,
                               rate: rate, remount: false)
  }}
}}
"""
LOCAL = {
    "thermal.accel_linear": ("dry.linear", f"""
procedure dry.linear({_COMMON}, T_test: temperature = 65 degC)
  estimator thermal.accel_linear
  outputs {{ bias_x: "V", scale_factor_x: "V/(m/s^2)", bias_tempco_x: "V/K",
            scale_factor_tempco_x: "V/(m/s^2)/K", scale_factor_tempco_rel_x: "1/K" }}
""" + _BODY.format(grid="[T_H, T_test, T_H]")),
    "thermal.accel_piecewise": ("dry.piecewise", f"""
procedure dry.piecewise({_COMMON}, T_1: temperature = -15 degC, T_2: temperature = 65 degC)
  estimator thermal.accel_piecewise
  outputs {{ bias_x: "V", scale_factor_x: "V/(m/s^2)", bias_tempco_below_x: "V/K",
            bias_tempco_above_x: "V/K", scale_factor_tempco_rel_below_x: "1/K",
            scale_factor_tempco_rel_above_x: "1/K" }}
""" + _BODY.format(grid="[T_H, T_1, T_H, T_2, T_H]")),
    # 6 temperatures: n - p = 2 < 3 keeps absolute weights (the default 8-point grid has
    # relative weights, dof 4, and a k = 2 coverage of P(|t_4| < 2) = 88 %)
    "thermal.accel_cubic": ("dry.cubic", f"""
procedure dry.cubic({_COMMON})
  estimator thermal.accel_cubic
  outputs {{ bias_x: "V", scale_factor_x: "V/(m/s^2)",
            tempco_poly_bias_x_0: "V", tempco_poly_bias_x_1: "V/K", tempco_poly_bias_x_2: "V/K^2",
            tempco_poly_bias_x_3: "V/K^3", tempco_poly_scale_factor_x_0: "V/(m/s^2)",
            tempco_poly_scale_factor_x_1: "V/(m/s^2)/K", tempco_poly_scale_factor_x_2: "V/(m/s^2)/K^2",
            tempco_poly_scale_factor_x_3: "V/(m/s^2)/K^3" }}
""" + _BODY.format(grid="[25 degC, -30 degC, -5 degC, 15 degC, 45 degC, 70 degC]")),
}


def _sgn(rng):
    return 1.0 if rng.random() < 0.5 else -1.0


def _truth(kit, pid, rng, noise=True):
    r = rng if rng is not None else np.random.default_rng(99)
    th: dict[str, float] = {"tau_th": 2.0, "T_sensor_noise": 0.0}
    if pid == "thermal.accel_linear":
        th.update(bias_tempco=_sgn(r) * r.uniform(2e-5, 8e-5),
                  scale_factor_tempco_rel=_sgn(r) * r.uniform(2e-5, 8e-5))
    elif pid == "thermal.accel_piecewise":
        th.update(bias_tempco_below=_sgn(r) * r.uniform(2e-5, 8e-5),
                  bias_tempco_above=_sgn(r) * r.uniform(2e-5, 8e-5),
                  scale_factor_tempco_rel_below=_sgn(r) * r.uniform(2e-5, 8e-5),
                  scale_factor_tempco_rel_above=_sgn(r) * r.uniform(2e-5, 8e-5))
    else:
        th.update(bias_tempco=_sgn(r) * r.uniform(2e-5, 8e-5), bias_tempco_2=_sgn(r) * r.uniform(1e-7, 5e-7),
                  bias_tempco_3=_sgn(r) * r.uniform(1e-9, 4e-9),
                  scale_factor_tempco_rel=_sgn(r) * r.uniform(2e-5, 8e-5),
                  scale_factor_tempco_rel_2=_sgn(r) * r.uniform(1e-7, 3e-7),
                  scale_factor_tempco_rel_3=_sgn(r) * r.uniform(1e-9, 3e-9))
    t = kit.accel_truth(rng, noise=noise, **th)
    return {"ak10": t}, kit.thermal_expected(t)


@pytest.fixture(scope="module")
def rig(kit, tmp_path_factory):
    return kit.write_rig(tmp_path_factory.mktemp("thermal_rig"), ROLES)


def _stdlib_plan(kit, rig, pid, soak):
    call = f"  tc = {pid}(chamber: chamber, head: head, meter: meter, {ARGS[pid]}{', ' if ARGS[pid] else ''}{soak})"
    return kit.compile_plan(kit.method_text(ROLES, call, dut="accelerometer"), rig)


@pytest.mark.parametrize("pid", sorted(NAMES))
def test_stdlib_random_truths_within_4u(kit, rig, pid):
    plan = _stdlib_plan(kit, rig, pid, SOAK)
    rng = np.random.default_rng(21)
    for i in range(2):
        truth, expected = _truth(kit, pid, rng)
        r = kit.dry_run(plan, rig, truth, seed=300 + i)
        est = r.estimates["tc"]
        assert est.procedure == pid
        z = kit.z_scores(est, expected, NAMES[pid])
        assert max(z.values()) < 4, (pid, i, z)
        # the soak waited for the DUT's own sensor: every inner estimate at its grid point
        for _, idx, e in r.estimate_log:
            if e.procedure == "accel.tumble_2pos":
                assert abs(e.extra["T_dut"] - idx) < 0.011


# runs of the CI set: enough that a u off by sqrt(2) either way, or a 1u bias, fails check_small
CI_RUNS = {"thermal.accel_linear": 60, "thermal.accel_piecewise": 60,
           "thermal.accel_cubic": 55}


@pytest.mark.parametrize("pid", sorted(NAMES))
def test_monte_carlo_coverage(kit, rig, pid):
    name, proc = LOCAL[pid]
    plan = kit.compile_plan(kit.method_text(ROLES, f"  tc = {name}(chamber: chamber, head: head, meter: meter)",
                                            dut="accelerometer", procedures=proc), rig)
    begin = next(s for s in plan.commands() if s.op == "begin_call")
    assert begin.estimator == pid and begin.params["T_u"] == pytest.approx(1e-3)
    cov = kit.monte_carlo(pid, plan, rig, lambda rng: _truth(kit, pid, rng),
                          runs=MC_RUNS or CI_RUNS[pid], seed=sorted(NAMES).index(pid) + 31,
                          target="tc", names=NAMES[pid])
    cov.verify(full=bool(MC_RUNS))


@pytest.mark.parametrize("pid", sorted(NAMES))
def test_noise_free_recovers_truth(kit, rig, pid):
    """Soaked to 1e-9 K on the DUT sensor, the stdlib procedures return the truth to 1e-9.

    The soak residual is the only error source left. With the 0.01 K soak of the other tests the
    DUT is still settling (PI chamber, tau_out, tau_th) while the tumble runs: T differs between
    the IA-down and IA-up readings and the block-sampled T_dut lags the mean, which moves the
    slopes by 4e-7 (linear, piecewise) to 3e-6 (cubic, third-order term) relative. At 1e-9 K the
    largest relative error is ~7e-12 (linear), ~4e-12 (piecewise), ~5e-11 (cubic c3)."""
    plan = _stdlib_plan(kit, rig, pid, SOAK_EXACT)
    truth, expected = _truth(kit, pid, np.random.default_rng(4), noise=False)
    est = kit.dry_run(plan, rig, truth, seed=8).estimates["tc"]
    rel = kit.relative_errors(est, expected, None, NAMES[pid])
    assert max(rel.values()) < 1e-9, sorted(rel.items(), key=lambda kv: -kv[1])[:3]
