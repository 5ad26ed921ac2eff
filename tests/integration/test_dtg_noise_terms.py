"""The dtg FMU on noise_terms.h (the five Allan terms as truth-file parameters): outputs bit for
bit those of the older noise.h model where the coefficients that changed meaning (B, K) are zero,
and each term's Allan law on both channels where they are not."""

from __future__ import annotations

import numpy as np
import pytest

from rigs.fmu.build import build_fmu
from rigs.fmu.slave import FmuInstance

from tests.integration.dtg_noise_golden import all_digests
from tests.integration.test_noise_terms import law, oavar

# recorded with the noise.h model (commit f5077d8) by python -m tests.integration.dtg_noise_golden
GOLDEN = {
    "dtg:quiet_lag": "fd8a992984d38ece462b124950f14c39f95483b2b456a12cae187a4b6fe4592c",
    "dtg:N_lag": "172a1e7c1e2b78fb85d79b0de1149eb7def40bc361b4d11ee3cac925c8ab23bc",
    "dtg:N_instant_coarse": "91c45146c735fd0acb79401420d944c3495ec7b92e1dfa22f86b4d662117ef2c",
    "dtg:N_zero_torquer": "373dd6b2d38653e346dd3abdc29d50d963a60048b21f65a4a12653c9e4a3f581",
}


@pytest.fixture(scope="module", autouse=True)
def _built():
    build_fmu("dtg")


def test_outputs_bitwise_unchanged_at_zero_coefficients():
    got = all_digests()
    assert got == GOLDEN, {k: v for k, v in got.items() if GOLDEN.get(k) != v}


def _record(n: int, h: float, seed: int, **terms: float) -> np.ndarray:
    f = FmuInstance("dtg", {"tau_loop": 0.0, "rng_seed": seed, **terms})
    try:
        g = f.getter("rate_x", "rate_z")
        y = np.empty((n, 2))
        for i in range(n):
            f.do_step(i * h, h)
            y[i] = g()
        return y
    finally:
        f.terminate()


@pytest.mark.parametrize("terms, law_terms", [
    ({"allan_B": 1e-6, "allan_B_tau_min": 0.2, "allan_B_tau_max": 300.0}, {"B": 1e-6}),
    ({"allan_K": 1e-7}, {"K": 1e-7}),
    ({"allan_Q": 1e-6}, {"Q": 1e-6}),
    ({"allan_R": 1e-8}, {"R": 1e-8})])
def test_each_term_gives_its_allan_law(terms, law_terms):
    h, n, Ms = 0.1, 12000, np.array([2, 6, 20, 60, 200])
    y = _record(n, h, 5, **terms)
    for ch in range(2):
        ratio = oavar(y[:, ch], h, Ms) / law(Ms * h, **law_terms)
        if "R" in law_terms:  # deterministic: the step mean of R t is exact
            np.testing.assert_allclose(ratio, 1.0, rtol=1e-9)
            continue
        tol = 4 * np.sqrt(2.0 / (n // Ms - 1)) + 0.03
        assert np.all(np.abs(ratio - 1) < tol), (ch, ratio, tol)
    if "R" not in law_terms:  # each channel has its own process
        assert abs(np.corrcoef(np.diff(y[:, 0]), np.diff(y[:, 1]))[0, 1]) < 0.05
