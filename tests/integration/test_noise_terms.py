"""The five-term noise process of rigs/fmu/common/noise_terms.h in the instrument FMUs.

Each term alone must give its Allan law at every cluster size, for two step lengths (the
statistics do not depend on the step); zero coefficients draw nothing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rigs.fmu.slave import FmuInstance
from rigs.fmu.truth import expected_value, load_truth
from tests.integration.lab_support import REPO

LN2 = 2 * math.log(2) / math.pi


def oavar(y: np.ndarray, tau0: float, Ms: np.ndarray) -> np.ndarray:
    th = np.concatenate([[0.0], np.cumsum(y)]) * tau0
    return np.array([np.mean((th[2 * M:] - 2 * th[M:-M] + th[:-2 * M]) ** 2) / (2 * (M * tau0) ** 2)
                     for M in Ms])


def law(tau, Q=0.0, N=0.0, B=0.0, K=0.0, R=0.0):
    return R**2 * tau**2 / 2 + K**2 * tau / 3 + LN2 * B**2 + N**2 / tau + 3 * Q**2 / tau**2


def accel_record(n: int, h: float, seed: int, **terms: float) -> np.ndarray:
    a = FmuInstance("accel_single_axis", {"k1": 1.0, "dyn_model": 0, "tau_th": 0.0,
                                          "rng_seed": seed, **terms})
    g = a.getter("u")
    out = np.empty(n)
    for i in range(n):
        a.step(h)
        out[i] = g()[0]
    return out


TERMS = [("allan_Q", 1e-3, "Q"), ("allan_N", 1e-3, "N"), ("allan_B", 1e-3, "B"),
         ("allan_K", 1e-4, "K"), ("allan_R", 1e-5, "R")]


@pytest.mark.parametrize("h", [0.01, 0.04])
@pytest.mark.parametrize("param, value, term", TERMS)
def test_each_term_gives_its_allan_law(param, value, term, h):
    n, Ms = 20000, np.array([1, 3, 10, 30, 100, 300])
    vals = [oavar(accel_record(n, h, seed, **{param: value}), h, Ms) for seed in (1, 2, 3)]
    ratio = np.mean(vals, axis=0) / law(Ms * h, **{term: value})
    if term == "R":  # deterministic: exact
        np.testing.assert_allclose(ratio, 1.0, rtol=1e-9)
        return
    # relative sd of the mean of 3 overlapping estimates with n/M clusters, generously
    tol = 3 * np.sqrt(2.0 / (3 * (n // Ms - 1))) + 0.02
    assert np.all(np.abs(ratio - 1) < tol), (term, h, ratio, tol)


def test_flicker_bank_floor_is_flat_over_its_range():
    # a long record of B alone at a coarse step: the floor holds from 1 s to 300 s
    h, n = 0.5, 40000
    Ms = np.array([2, 6, 20, 60, 200, 600])
    y = accel_record(n, h, 9, allan_B=1e-3, allan_B_tau_min=1.0, allan_B_tau_max=1e4)
    ratio = oavar(y, h, Ms) / law(Ms * h, B=1e-3)
    assert np.all(np.abs(ratio - 1) < 3 * np.sqrt(2.0 / (n // Ms - 1)) + 0.02), ratio


def test_zero_terms_draw_nothing():
    # ranges of an absent flicker term and a zero Q/K/R leave the white-noise stream unchanged
    base = accel_record(500, 0.01, 4, allan_N=1e-3)
    same = accel_record(500, 0.01, 4, allan_N=1e-3, allan_B_tau_min=3.0, allan_B_tau_max=30.0,
                        allan_Q=0.0, allan_K=0.0, allan_R=0.0)
    np.testing.assert_array_equal(base, same)
    assert not np.array_equal(base, accel_record(500, 0.01, 4, allan_N=1e-3, allan_K=1e-6))


def test_pulse_output_keeps_its_own_quantisation():
    # output_kind 3 (delta-v pulses) quantises the pulses; allan_Q must not act twice
    a = FmuInstance("accel_single_axis", {"k1": 1.0, "dyn_model": 0, "tau_th": 0.0,
                                          "output_kind": 3, "allan_Q": 1e-3, "f_ref_b_x": 5.0})
    g = a.getter("u")
    v = []
    for _ in range(2000):
        a.step(0.01)
        v.append(g()[0])
    counts = np.asarray(v)
    np.testing.assert_allclose(counts.mean() * math.sqrt(12) * 1e-3 / 0.01, 5.0, rtol=1e-3)


def test_imu_gyro_terms_in_output_units():
    h, n, Ms = 0.01, 20000, np.array([1, 10, 100])
    f = FmuInstance("imu_triads", {"gyro_allan_Q": 2e-5, "rng_seed": 3, "fs": 100.0})
    g = f.getter("gyro_z", "accel_z")
    ys = np.empty((n, 2))
    for i in range(n):
        f.step(h)
        ys[i] = g()
    ratio = oavar(ys[:, 0], h, Ms) / law(Ms * h, Q=2e-5)
    assert np.all(np.abs(ratio - 1) < 0.1), ratio
    assert np.ptp(ys[:, 1]) == 0.0, "the accel triad stays noise-free"


def test_truth_reports_the_allan_terms():
    ak = {"ak10": load_truth(REPO / "rigs/truth/ak10_noise.toml")}
    assert expected_value(ak, "noise.allan", "allan_B") == 2.0e-4
    assert expected_value(ak, "noise.allan", "allan_N") == 4.9e-4
    assert expected_value(ak, "noise.allan", "allan_N_z") is None
    nom = {"ak10": load_truth(REPO / "rigs/truth/ak10_nominal.toml")}
    assert expected_value(nom, "noise.psd", "allan_K") == 0.0
    imu = {"imu1": load_truth(REPO / "rigs/truth/imu_noise.toml")}
    t = imu["imu1"]
    n = math.hypot(t["gyro_allan_N"], t["gyro_sigma"] / 10.0) / t["S_33"]
    assert expected_value(imu, "noise.gyro_allan", "allan_N_z") == pytest.approx(n, rel=1e-12)
    assert expected_value(imu, "noise.gyro_allan", "allan_Q_x") == t["gyro_allan_Q"] / t["S_11"]
    assert expected_value(imu, "noise.allan", "allan_B_y") == t["accel_allan_B"] / t["K_22"]
    assert expected_value(imu, "noise.allan", "allan_B") is None
