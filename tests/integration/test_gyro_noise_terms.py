"""The rate_gyro and optical_gyro FMUs on noise_terms.h (the five Allan terms as truth-file
parameters): outputs bit for bit those of the older noise.h models where the coefficients that
changed meaning (B, K, R) are zero, and each term's Allan law where they are not."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rigs.fmu.build import build_fmu
from rigs.fmu.slave import FmuInstance
from rigs.fmu.truth import expected_value

from tests.integration.gyro_noise_golden import all_digests
from tests.integration.test_noise_terms import law, oavar

# recorded with the noise.h models (commit e45a604) by python -m tests.integration.gyro_noise_golden
GOLDEN = {
    "rate_gyro:voltage_quiet": "a67da93b853c969270a70aed1ceed429b5dd780e4dadd95650ac7d59fa9fb901",
    "rate_gyro:voltage_N_Q": "299bda7c36530137f9fa432ecc9942a09b4cedc774f22683960ab342a9606284",
    "rate_gyro:frequency_N": "2cc237354c6bd4383d34d65cea910d4ec93b72d30175fc90dd1e237e133d6a60",
    "optical_gyro:fog_quiet": "1bc56cdaf2a08958808737ac8537203320a76700aa8f1f235e53069120b73c1b",
    "optical_gyro:fog_N_Q": "2a772dc34e2dd92aa3fb7c438330244fbfcee93165a82687f58cef4ada800058",
    "optical_gyro:rlg_lockin_N": "dde713711f9f765838a77bc7c7c74eb5c5164b4a7e6fac6bb830914686065fe8",
    "optical_gyro:rlg_dither": "70f035780eee155da0417f98cb4994db30ee05608ac7003bd07a47486e23f9d8",
}


@pytest.fixture(scope="module", autouse=True)
def _built():
    build_fmu("rate_gyro")
    build_fmu("optical_gyro")


def test_outputs_bitwise_unchanged_at_zero_coefficients():
    got = all_digests()
    assert got == GOLDEN, {k: v for k, v in got.items() if GOLDEN.get(k) != v}


def _record(model: str, out: str, n: int, h: float, seed: int, **terms: float) -> np.ndarray:
    start = ({"S0": 1.0, "tau_th": 0.0} if model == "rate_gyro" else {"gyro_type": 0})
    f = FmuInstance(model, {**start, "rng_seed": seed, **terms})
    try:
        g = f.getter(out)
        y = np.empty(n)
        for i in range(n):
            f.do_step(i * h, h)
            y[i] = g()[0]
        return y
    finally:
        f.terminate()


@pytest.mark.parametrize("model, out", [("rate_gyro", "u"), ("optical_gyro", "omega_out")])
@pytest.mark.parametrize("terms, law_terms", [
    ({"allan_B": 1e-4, "allan_B_tau_min": 0.2, "allan_B_tau_max": 300.0}, {"B": 1e-4}),
    ({"allan_K": 1e-5}, {"K": 1e-5}),
    ({"allan_R": 1e-6}, {"R": 1e-6})])
def test_each_term_gives_its_allan_law(model, out, terms, law_terms):
    h, n, Ms = 0.1, 12000, np.array([2, 6, 20, 60, 200])
    y = _record(model, out, n, h, 5, **terms)
    ratio = oavar(y, h, Ms) / law(Ms * h, **law_terms)
    if "R" in law_terms:  # deterministic: the step mean of R t is exact
        np.testing.assert_allclose(ratio, 1.0, rtol=1e-9)
        return
    tol = 4 * np.sqrt(2.0 / (n // Ms - 1)) + 0.03
    assert np.all(np.abs(ratio - 1) < tol), (model, ratio, tol)


def test_truth_reports_the_gyro_allan_terms():
    fog = {"fog1": {"gyro_type": 0, "allan_N": 1.45e-6, "allan_B": 4.8e-8, "allan_K": 2e-9}}
    assert expected_value(fog, "noise.allan", "allan_B") == 4.8e-8
    assert expected_value(fog, "noise.allan", "allan_K") == 2e-9
    assert expected_value(fog, "noise.allan", "allan_R") == 0.0
