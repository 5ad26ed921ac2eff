"""Monte Carlo coverage of the noise fits' k = 2 intervals (``make verify``).

INERTEST_NOISE_LONG=1: ``INERTEST_NOISE_TRIALS`` (default 200) trials of the five-term process
(the generators of noise_terms.h, the noise of every FMU model). Each trial has two records of
18000 samples, each term scored where the record length allows it: a 3-min record at 100 Hz
(short tau: Q and N) and a 30-min record at 10 Hz (long tau: N, B, K, R). Each record goes
through stats.allan_fit with its Monte Carlo u (the computation of noise.allan and
noise.gyro_allan, which differ only in units) and through stats.psd_fit with its Monte Carlo u
(that of noise.psd). A term is scored where its record identifies it (status ``dominant``);
pooled over the scored terms the truth lies within 2u in 95 +- 3 % of the cases, and the terms
fitted at zero are upper bounds that hold as often. Coverage per term and record and the number
of scored terms are printed. A trial costs about 1 s of CPU (84 simulated records of 18000
samples).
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


class _Score:
    """k = 2 hits of the identified terms, per term, and the upper bounds of the others."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.hits: dict[str, list[bool]] = {}
        self.bound_ok = self.bounds = 0

    def add(self, est, prefix: str, terms, label: str) -> None:
        for t in terms:
            p = est[f"{prefix}{t}"]
            if "dominant" in p.flags:
                self.hits.setdefault(f"{t}@{label}", []).append(abs(p.value - TRUE[t]) <= 2 * p.u)
            elif p.value == 0.0:
                self.bounds += 1
                self.bound_ok += TRUE[t] <= p.value + 2 * p.u

    @property
    def coverage(self) -> float:
        h = [x for v in self.hits.values() for x in v]
        return float(np.mean(h)) if h else float("nan")

    def report(self, trials: int) -> str:
        per = ", ".join(f"{t} {np.mean(v):.3f} ({len(v)})" for t, v in self.hits.items())
        n = sum(len(v) for v in self.hits.values())
        return (f"{self.name}: {trials} records, k=2 coverage {self.coverage:.3f} over {n} "
                f"identified terms [{per}]; upper bounds held {self.bound_ok}/{self.bounds}")


@pytest.mark.skipif(not LONG, reason="long Monte Carlo coverage: make verify")
def test_noise_fits_k2_coverage():
    rng = np.random.default_rng(2024)
    allan, psd = _Score("stats.allan_fit (noise.allan, noise.gyro_allan)"), \
        _Score("stats.psd_fit (noise.psd)")
    for i in range(TRIALS):
        for label, fs in (("100Hz-3min", 100.0), ("10Hz-30min", 10.0)):
            y = simulate(18000, 1.0 / fs, rng, **TRUE)
            allan.add(estimate("stats.allan_fit", y, sample_rate=fs, monte_carlo=20, seed=i),
                      "allan_", TRUE, label)
            psd.add(estimate("stats.psd_fit", y, sample_rate=fs, monte_carlo=20, seed=i),
                    "psd_allan_", ("Q", "N", "B", "K"), label)
    print()
    for s in (allan, psd):
        print(s.report(TRIALS))
    for s in (allan, psd):
        assert 0.92 <= s.coverage <= 0.98, s.report(TRIALS)
        assert s.bounds == 0 or s.bound_ok / s.bounds >= 0.92, s.report(TRIALS)
