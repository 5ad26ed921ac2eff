"""Closed-loop dry runs of the IMU triad procedures (30-imu Part 4) on the FMU rig.

imu.accel_triad_8pos and imu.pendulous_triad_11pos on the dividing head, imu.gyro_triad_rates on
the rate table, and imu.general_lsq through a method-local procedure on the 8-position plan.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

# coverage Monte Carlo: a small seeded set in CI (Coverage.check_small); INERTEST_DRYRUN_MC=200
# (make verify) runs the +-3 % coverage check
MC_RUNS = int(os.environ.get("INERTEST_DRYRUN_MC", "0") or 0)

AXES = "xyz"
_K = [f"bias_{j}" for j in AXES] + [f"scale_factor_{j}" if j == m else f"cross_coupling_{j}{m}"
                                    for j in AXES for m in AXES]
_MIS = [f"misalignment_{a}" for a in ("xz", "xy", "yz", "yx", "zy", "zx")]
_PROD = [f"cross_product_{j}_{p}" for j in AXES for p in ("xy", "yz", "zx")]

GENERAL = """
procedure dry.general_8pos(head: rotary_axis, imu: channel, average: time = 5 s,
                           settle: time = 0.1 s, rate: angular_rate = 360 deg/s)
  estimator imu.general_lsq
  outputs {
    bias_x: "V", bias_y: "V", bias_z: "V",
    scale_factor_x: "V/(m/s^2)", scale_factor_y: "V/(m/s^2)", scale_factor_z: "V/(m/s^2)",
    cross_coupling_xy: "V/(m/s^2)", cross_coupling_xz: "V/(m/s^2)",
    cross_coupling_yx: "V/(m/s^2)", cross_coupling_yz: "V/(m/s^2)",
    cross_coupling_zx: "V/(m/s^2)", cross_coupling_zy: "V/(m/s^2)"
  }
{
  mount dut on head: x along spindle, z along zero_mark
  for theta in [0 deg, 90 deg, 180 deg, 270 deg] {
    head.move theta at rate
    wait settle
    record imu.accel for average as position(mounting: "A", angle: theta)
  }
  mount dut on head: y along spindle, z along zero_mark
  for theta in [0 deg, 90 deg, 180 deg, 270 deg] {
    head.move theta at rate
    wait settle
    record imu.accel for average as position(mounting: "B", angle: theta)
  }
}
"""
# whole revolutions in every 5 s window (360, 720, 1080 deg): see the report on bias_series
GYRO_RATES = "rates: [72 deg/s, -144 deg/s, 216 deg/s]"
CASES = {
    "imu.accel_triad_8pos": (["head", "imu"], "  cal = imu.accel_triad_8pos(head: head, imu: imu, "
                             "average: 5 s, settle: 0.1 s, rate: 360 deg/s)", ""),
    "imu.pendulous_triad_11pos": (["head", "imu"], "  cal = imu.pendulous_triad_11pos(head: head, "
                                  "imu: imu, average: 5 s, settle: 0.1 s, rate: 360 deg/s)", ""),
    "imu.gyro_triad_rates": (["table", "imu"], "  cal = imu.gyro_triad_rates(table: table, imu: imu, "
                             f"{GYRO_RATES}, average: 5 s, settle: 0.1 s)", ""),
    "imu.general_lsq": (["head", "imu"], "  cal = dry.general_8pos(head: head, imu: imu)", GENERAL),
}
NAMES = {
    "imu.accel_triad_8pos": _K + _MIS,
    "imu.pendulous_triad_11pos": _K + _MIS + _PROD,
    "imu.gyro_triad_rates": _K + _MIS + [f"bias_series_{m}_{j}" for m in AXES for j in AXES],
    "imu.general_lsq": _K + _MIS,
}


def _truth(kit, pid, rng, noise=True):
    gyro, prod = pid == "imu.gyro_triad_rates", pid == "imu.pendulous_triad_11pos"
    t = kit.imu_truth(rng, noise=noise, products=prod, gyro=gyro)
    e = kit.imu_expected(t, gyro=gyro, products=prod)
    if gyro:
        e.update({f"bias_series_{m}_{j}": e[f"bias_{j}"] for m in AXES for j in AXES})
    return {"imu1": t}, e


@pytest.fixture(scope="module")
def plans(kit, tmp_path_factory):
    d = tmp_path_factory.mktemp("imu_rig")
    out = {}
    for pid, (roles, call, procs) in CASES.items():
        rig = kit.write_rig(d, roles, name=f"{'-'.join(roles)}.toml")
        out[pid] = rig, kit.compile_plan(kit.method_text(roles, call, procedures=procs), rig)
    return out


def test_general_lsq_is_called_through_a_local_procedure(plans):
    plan = plans["imu.general_lsq"][1]
    calls = [s for s in plan.commands() if s.op == "begin_call"]
    assert [c.estimator for c in calls] == ["imu.general_lsq"]
    assert sum(s.op == "record" for s in plan.commands()) == 8


@pytest.mark.parametrize("pid", sorted(CASES))
def test_random_truths_within_4u(kit, plans, pid):
    rig, plan = plans[pid]
    rng = np.random.default_rng(11)
    for i in range(3):
        truth, expected = _truth(kit, pid, rng)
        est = kit.dry_run(plan, rig, truth, seed=200 + i).estimates["cal"]
        assert est.procedure == pid
        assert "bias_depends_on_mounting" not in est.flags
        z = kit.z_scores(est, expected, NAMES[pid])
        assert max(z.values()) < 4, (pid, i, z)


# runs of the CI set: enough that a u off by sqrt(2) either way, or a 1u bias, fails check_small
CI_RUNS = {pid: 20 for pid in CASES}


@pytest.mark.parametrize("pid", sorted(CASES))
def test_monte_carlo_coverage(kit, plans, pid):
    rig, plan = plans[pid]
    cov = kit.monte_carlo(pid, plan, rig, lambda rng: _truth(kit, pid, rng),
                          runs=MC_RUNS or CI_RUNS[pid], seed=sorted(CASES).index(pid) + 11,
                          names=NAMES[pid])
    cov.verify(full=bool(MC_RUNS))


@pytest.mark.parametrize("pid", sorted(CASES))
def test_noise_free_recovers_truth(kit, plans, pid):
    rig, plan = plans[pid]
    truth, expected = _truth(kit, pid, np.random.default_rng(5), noise=False)
    est = kit.dry_run(plan, rig, truth, seed=9).estimates["cal"]
    rel = kit.relative_errors(est, expected, None, NAMES[pid])
    assert max(rel.values()) < 1e-9, sorted(rel.items(), key=lambda kv: -kv[1])[:3]
