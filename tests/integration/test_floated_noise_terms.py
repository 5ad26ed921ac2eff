"""The floated_gyro FMU on noise_terms.h: outputs bit for bit those of the older noise.h model
where the drift coefficients that changed meaning (drift_B, drift_K, drift_R) are zero, and each
term's Allan law in the rate the float integrates where they are not."""

from __future__ import annotations

import numpy as np
import pytest

from rigs.fmu.build import build_fmu
from rigs.fmu.slave import FmuInstance

from tests.integration.floated_noise_golden import all_digests
from tests.integration.test_noise_terms import law, oavar

# recorded with the noise.h model (commit f5077d8) by python -m tests.integration.floated_noise_golden
GOLDEN = {
    "open_loop_quiet": "97248f4f4cc73e9c106072a7912fc486727835882561bdb36498e83d95960365",
    "torque_feedback_quiet": "7fc144d9ae4987136cca513ef3aca80aceec87fec67a11c562ab9e755130f8ff",
    "servo_quiet": "e83f2112898c57324c3792a9409cfe9461d3adbf46ca083d243254e83f243583",
    "open_loop_N": "70741ff46aeec8eb4a32783e2b8143160e17fb74973c9bb923aa1a4a294c567d",
    "torque_feedback_N_i": "0000210963a031f3213c9c2eaa6a5debae2e04ea37a7d506777c83a32dffed4b",
    "servo_N": "f7875a4650ad3e0e63a455d0d3a86385bc6147f6cc1d03657063702bc2bf1162",
    "tf_field_acoustic": "1e2de55c4cf00052149d82e46060668c3e4fec5a8071bf8d43e23a61bb24c300",
    "tf_dwell_dose": "d0162f647c9e0a8fd44c875a9c2e96366288994da0ea7ea8331ce9ce06b6f9fb",
    "tf_log_sweep_modes": "56ddb1c5179ae27435a42260381e9b162f81730f6ae242049bd34962640ae1c2",
    "open_loop_random_vib": "d7dd4c57a2147e5f7e5f9898bca5455c131413256bd8482f5e4b9d5d54a5719a",
}


@pytest.fixture(scope="module", autouse=True)
def _built():
    build_fmu("floated_gyro")


def test_outputs_bitwise_unchanged_at_zero_coefficients():
    got = all_digests()
    assert got == GOLDEN, {k: v for k, v in got.items() if GOLDEN.get(k) != v}


def _drift_record(n: int, h: float, seed: int, **terms: float) -> np.ndarray:
    f = FmuInstance("floated_gyro", {"H": 0.05, "k_TM": 2e-3, "mode": 1, "rng_seed": seed,
                                     **terms})
    try:
        g = f.getter("omega_float")
        y = np.empty(n)
        for i in range(n):
            f.do_step(i * h, h)
            y[i] = g()[0]
        return y
    finally:
        f.terminate()


@pytest.mark.parametrize("terms, law_terms", [
    ({"drift_N": 1e-6}, {"N": 1e-6}),
    ({"drift_B": 1e-7, "drift_B_tau_min": 0.2, "drift_B_tau_max": 300.0}, {"B": 1e-7}),
    ({"drift_K": 1e-8}, {"K": 1e-8}),
    ({"drift_R": 1e-9}, {"R": 1e-9})])
def test_each_drift_term_gives_its_allan_law(terms, law_terms):
    h, n, Ms = 0.1, 12000, np.array([2, 6, 20, 60, 200])
    y = _drift_record(n, h, 5, **terms)
    ratio = oavar(y, h, Ms) / law(Ms * h, **law_terms)
    if "R" in law_terms:  # deterministic: the step mean of R t is exact
        np.testing.assert_allclose(ratio, 1.0, rtol=1e-9)
        return
    tol = 4 * np.sqrt(2.0 / (n // Ms - 1)) + 0.03
    assert np.all(np.abs(ratio - 1) < tol), (terms, ratio, tol)


def test_single_gauss_markov_peaks_at_drift_tau_B():
    # drift_B_tau_max not above 0: one process whose Allan deviation peaks at 0.6643 B at tau_B
    h, tau_B, B = 0.5, 20.0, 1e-7
    y = np.concatenate([_drift_record(20000, h, s, drift_B=B, drift_tau_B=tau_B) for s in (1, 2)])
    Ms = np.array([10, 20, 40, 80, 160])
    adev = np.sqrt(oavar(y, h, Ms))
    assert Ms[np.argmax(adev)] * h in (10.0, 20.0, 40.0)
    assert adev.max() == pytest.approx(0.6643 * B, rel=0.12)
