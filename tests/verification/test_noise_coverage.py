"""Monte Carlo coverage of the Allan-fit k = 2 intervals (``make verify``).

INERTEST_NOISE_LONG=1: ``INERTEST_NOISE_TRIALS`` (default 200) records of the five-term
process (the generators of noise_terms.h) at 100 Hz, 30 min each; stats.allan_fit with its
Monte Carlo u. Pooled over the terms the record identifies (status dominant), the truth lies
within 2u in 95 +- 3 % of the cases; the others are upper bounds that hold as often.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from inertest_dsl.api import estimate
from stdlib_procedures.noise_sim import simulate

LONG = os.environ.get("INERTEST_NOISE_LONG") == "1"
TRIALS = int(os.environ.get("INERTEST_NOISE_TRIALS", "200"))
TRUE = dict(Q=1e-4, N=4.9e-4, B=2e-4, K=1.6e-5, R=3e-7)


@pytest.mark.skipif(not LONG, reason="long Monte Carlo coverage: make verify")
def test_allan_fit_k2_coverage():
    rng = np.random.default_rng(2024)
    hit = miss = bound_ok = bounds = 0
    for i in range(TRIALS):
        y = simulate(180000, 0.01, rng, **TRUE)
        e = estimate("stats.allan_fit", y, sample_rate=100.0, monte_carlo=20, seed=i)
        for t, v in TRUE.items():
            p = e[f"allan_{t}"]
            if "dominant" in p.flags:
                if abs(p.value - v) <= 2 * p.u:
                    hit += 1
                else:
                    miss += 1
            else:
                bounds += 1
                bound_ok += v <= p.value + 2 * p.u
    cov = hit / (hit + miss)
    print(f"\nallan_fit k=2 coverage: {cov:.3f} over {hit + miss} identified terms; "
          f"upper bounds held {bound_ok}/{bounds}")
    assert 0.92 <= cov <= 0.98
    assert bounds == 0 or bound_ok / bounds >= 0.92
