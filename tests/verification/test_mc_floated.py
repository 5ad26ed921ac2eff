"""Closed-loop Monte Carlo of the floated-gyro procedures: k = 2 coverage of the reported U.

CI runs a small seeded set of gyro.tf_polar; ``make verify`` sets FLOATED_MC_TRIALS (>= 200)
and FLOATED_MC_PROCS (comma list, default all six), where coverage must be 95 +- 3 %.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import floated_kit as FK

TRIALS = int(os.environ.get("FLOATED_MC_TRIALS", "0"))
PROCS = {"gyro.servo_polar": "", "gyro.servo_vertical": "", "gyro.servo_horizontal": "",
         "gyro.tf_polar": FK.TF_FAST, "gyro.tf_oa_vertical": FK.TF_FAST,
         "gyro.tf_oa_horizontal": FK.TF_FAST + ", bias: {w0!r} rad/s, bias_u: 0 rad/s"}


def coverage(rig, proc: str, trials: int, seed0: int) -> tuple[float, int, dict]:
    hits, n, per = 0, 0, {}
    plan = None
    for k in range(trials):
        rng = np.random.default_rng(seed0 + k)
        t = FK.truth(rng, noise=True)
        extra = PROCS[proc].format(w0=float(t["w0"]))  # a numpy scalar reprs as np.float64(..)
        if plan is None or "{w0" in PROCS[proc]:
            plan = FK.plan_for(rig, proc, extra)
        est = FK.dry_run(plan, rig, t, seed=seed0 + k).estimates["r"]
        for name, p in est.parameters.items():
            if "statistic" in p.flags:
                continue
            ok = abs(p.value - FK.expected(t, name)) <= 2 * p.u
            hits += ok
            n += 1
            per.setdefault(name, []).append(ok)
    return hits / n, n, {k: float(np.mean(v)) for k, v in per.items()}


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    return FK.write_rig(tmp_path_factory.mktemp("fg_mc"))


def test_ci_tf_polar_coverage(rig):
    cov, n, per = coverage(rig, "gyro.tf_polar", 8, 1000)
    assert cov >= 0.85, (cov, per)  # 64 estimates: a loose bound; make verify has the real one


def test_ci_tf_polar_short_dwells_pooled_u(rig):
    """5 s dwells (the random-life calibrations): each dwell's batch-means u rests on 9 dof;
    weighting by them alone left mean (err/u)^2 at 1.26 (400 trials); the pooled u gives 1."""
    plan = FK.plan_for(rig, "gyro.tf_polar", ", dwell: 5 s, settle: 0.5 s, sample: 0.1 s")
    z2 = []
    for k in range(40):
        t = FK.truth(np.random.default_rng(1000 + k), noise=True)
        est = FK.dry_run(plan, rig, t, seed=1000 + k).estimates["r"]
        z2 += [((p.value - FK.expected(t, n)) / p.u) ** 2 for n, p in est.parameters.items()
               if "statistic" not in p.flags]
        assert all(p.dof == 144 for p in est.parameters.values() if "statistic" not in p.flags)
    assert 0.8 <= float(np.mean(z2)) <= 1.2, np.mean(z2)  # the unpooled u: 1.26 on these seeds


@pytest.mark.skipif(TRIALS < 200, reason="make verify sets FLOATED_MC_TRIALS >= 200")
@pytest.mark.parametrize("proc", [p for p in PROCS
                                  if p in os.environ.get("FLOATED_MC_PROCS", ",".join(PROCS))])
def test_verify_coverage(rig, proc):
    cov, n, per = coverage(rig, proc, TRIALS, 5000)
    print(f"\n{proc}: k=2 coverage {cov:.4f} over {n} parameter estimates "
          f"({TRIALS} trials); per parameter {per}")
    assert abs(cov - 0.95) <= 0.03, (cov, per)
