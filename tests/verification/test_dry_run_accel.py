"""Closed-loop dry runs of the single-accelerometer static procedures (10-accelerometers 3A).

method text -> check_source -> Executor on FmuRig (accel_single_axis FMU with an injected truth)
-> estimates vs. the truth: random truths within 4u, a small seeded coverage set in CI (200 runs
with pooled k = 2 coverage 95 +- 3 % under INERTEST_DRYRUN_MC=200), noise-free runs to 1e-9
relative.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

# coverage Monte Carlo: a small seeded set in CI (Coverage.check_small); INERTEST_DRYRUN_MC=200
# (make verify) runs the +-3 % coverage check
MC_RUNS = int(os.environ.get("INERTEST_DRYRUN_MC", "0") or 0)

ROLES = ["head", "meter"]
FAST = "dwell: 5 s, settle: 0.1 s, rate: 360 deg/s"
CALLS = {
    "accel.tumble_2pos": f"  cal = accel.tumble_2pos(head: head, meter: meter, {FAST})",
    "accel.cross_coupling_6pos": f"  cal = accel.cross_coupling_6pos(head: head, meter: meter, {FAST})",
    "accel.sequential_rotations":
        f"  cal = accel.sequential_rotations(head: head, meter: meter, {FAST})",
}
# parameters compared with the truth (statistics such as sigma_hat have no truth)
NAMES = {
    "accel.tumble_2pos": ["bias_x", "scale_factor_x", "bias_in_x"],
    "accel.cross_coupling_6pos": ["bias_x", "bias_pair_mean_x", "bias_pair_mean_y",
                                  "bias_pair_mean_z", "scale_factor_x", "cross_coupling_xy",
                                  "cross_coupling_xz", "misalignment_xz", "misalignment_xy"],
    "accel.sequential_rotations": ["bias_x", "scale_factor_x", "cross_coupling_xy",
                                   "vibropendulous_x", "head_zero_error", "scale_factor_rot",
                                   "fourier_C0", "fourier_C1", "fourier_C2", "fourier_C3",
                                   "fourier_C4"],
}
# scale for |error| / max(|truth|, scale) where the truth is 0 or tiny
SCALE = {"head_zero_error": 1e-3, "fourier_C4": 1e-3, "misalignment_xz": 1e-4,
         "misalignment_xy": 1e-4, "cross_coupling_xy": 1e-5, "cross_coupling_xz": 1e-5}


def _truth(kit, pid, rng, noise=True):
    over = {}
    if pid == "accel.sequential_rotations":  # vibropendulous term, either sign
        over["K_ip"] = (1 if rng is None or rng.random() < 0.5 else -1) * (
            3e-4 if rng is None else rng.uniform(5e-5, 5e-4))
    t = kit.accel_truth(rng, noise=noise, **over)
    return {"ak10": t}, kit.accel_expected(t)


@pytest.fixture(scope="module")
def plans(kit, tmp_path_factory):
    d = tmp_path_factory.mktemp("accel_rig")
    rig = kit.write_rig(d, ROLES)
    return rig, {pid: kit.compile_plan(kit.method_text(ROLES, call, dut="accelerometer"), rig)
                 for pid, call in CALLS.items()}


@pytest.mark.parametrize("pid", sorted(CALLS))
def test_random_truths_within_4u(kit, plans, pid):
    rig, p = plans
    rng = np.random.default_rng(7)
    for i in range(4):
        truth, expected = _truth(kit, pid, rng)
        est = kit.dry_run(p[pid], rig, truth, seed=100 + i).estimates["cal"]
        assert est.procedure == pid
        z = kit.z_scores(est, expected, NAMES[pid])
        assert max(z.values()) < 4, (pid, i, z)


# runs of the CI set: enough that a u off by sqrt(2) either way, or a 1u bias, fails check_small
CI_RUNS = {"accel.tumble_2pos": 80, "accel.cross_coupling_6pos": 40,
           "accel.sequential_rotations": 30}


@pytest.mark.parametrize("pid", sorted(CALLS))
def test_monte_carlo_coverage(kit, plans, pid):
    rig, p = plans
    cov = kit.monte_carlo(pid, p[pid], rig, lambda rng: _truth(kit, pid, rng),
                          runs=MC_RUNS or CI_RUNS[pid], seed=sorted(CALLS).index(pid) + 1,
                          names=NAMES[pid])
    cov.verify(full=bool(MC_RUNS))


@pytest.mark.parametrize("pid", sorted(CALLS))
def test_noise_free_recovers_truth(kit, plans, pid):
    rig, p = plans
    truth, expected = _truth(kit, pid, np.random.default_rng(3), noise=False)
    est = kit.dry_run(p[pid], rig, truth, seed=5).estimates["cal"]
    rel = kit.relative_errors(est, expected, SCALE, NAMES[pid])
    assert max(rel.values()) < 1e-9, rel
