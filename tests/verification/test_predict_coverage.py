"""inertest predict's figures are right: over seeded trials with truths drawn from the virtual
rig's priors, the k = 2 intervals of the quick tumble cover the injected values as often as
they claim, the predicted u matches the spread of the errors, and the false-accept rate equals
a direct count. CI runs 40 trials; ``make verify`` runs INERTEST_PREDICT_TRIALS (>= 200)."""

from __future__ import annotations

import math
import os
from pathlib import Path

from inertest_dsl import api
from inertest_dsl import predict as PR
from inertest_dsl.rigfile import load_rig

ROOT = Path(__file__).resolve().parents[2]
TRIALS = int(os.environ.get("INERTEST_PREDICT_TRIALS", "40"))


def test_coverage_and_spread_of_the_quick_tumble():
    rf = load_rig(ROOT / "examples" / "rigs" / "virtual.toml")
    plan = api.check_file(ROOT / "examples" / "methods" / "ak10_quick_tumble.itm", rf).plan
    pred = PR.predict(plan, rf, TRIALS, seed=11, scheduler="serial")
    assert not pred.failed
    s = {p.name: p for p in pred.parameters}
    # 3 binomial standard errors of a 95 % coverage over n trials (+- 4.6 % at 200)
    tol = 3 * math.sqrt(0.95 * 0.05 / TRIALS)
    for name in ("bias_x", "scale_factor_x"):
        p = s[name]
        print(f"{name}: coverage {p.coverage_k2:.3f} over {p.n}, u {p.u_predicted:.3g}, "
              f"spread {p.spread:.3g}")
        assert abs(p.coverage_k2 - 0.95) <= tol, (name, p)
        # chi-square: spread / u within its sampling range (ddof n-1, 3 sigma)
        assert abs(p.spread / p.u_predicted - 1) < 3 / math.sqrt(2 * (p.n - 1)) + 0.1, (name, p)
    for c in pred.criteria:
        direct = sum(1 for t in pred.trials for x in t.criteria
                     if x.text == c.text and x.outcome == "PASS" and x.conforming is False)
        assert c.false_accept == direct / len(pred.trials)
