"""The rate_gyro FMU (20-gyros A.1) against the closed form of its static characteristic."""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl.errors import RigError
from rigs.fmu import build
from rigs.fmu.slave import FmuInstance

BASE = {"S0": 0.5, "u0": 2.5}


@pytest.fixture(scope="module", autouse=True)
def _built():
    return build.build_fmu("rate_gyro")


def gyro(**par) -> FmuInstance:
    return FmuInstance("rate_gyro", {**BASE, **par}, "g")


def static(g: FmuInstance, w: float, h: float = 0.01, **inputs) -> list:
    g.set(omega_b_x=w, **inputs)
    g.step(h)
    return g.getter("u", "saturated", "omega_in", "T_sensor")()


def chain(w, *, S0=0.5, A=0.0, c2=0.0, c3=0.0, c4=0.0, u0=2.5, d=0.0, t_th=0.0, dT=0.0,
          kS=0.0, k0=0.0):
    """A.1 steps 3-5 for a play output w (no hysteresis, no noise)."""
    a = abs(w)
    phi = 0.0 if a <= d else (math.copysign((a - d) * t_th / (t_th - d), w)
                              if t_th > d and a < t_th else w)
    sg = (phi > 0) - (phi < 0)
    return (u0 + k0 * dT + S0 * (1 + A / 2 * sg) * phi * (1 + kS * dT)
            + c2 * phi**2 + c3 * phi**3 + c4 * phi**4)


def test_validates(_built):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(_built)) == []


def test_static_characteristic_exact():
    par = dict(A=3e-3, c2=1e-3, c3=-2e-4, c4=5e-5, d=1e-3, t_th=4e-3, kappa_S=-2e-4,
               kappa_0=1e-4, T0=298.15)
    g = gyro(**par)
    try:
        for w in [0.0, 5e-4, 2e-3, -3e-3, 4e-3, 0.7, -1.3, 5.0, -5.0]:
            for T in (298.15, 333.15):
                u = static(g, w, T_case=T)[0]
                ref = chain(w, A=3e-3, c2=1e-3, c3=-2e-4, c4=5e-5, d=1e-3, t_th=4e-3,
                            dT=T - 298.15, kS=-2e-4, k0=1e-4)
                assert u == pytest.approx(ref, rel=1e-14, abs=1e-14), (w, T)
    finally:
        g.terminate()


def test_play_operator_offsets_branches_by_2h():
    h = 0.01
    g = gyro(h=h)
    try:
        up = [static(g, w)[0] for w in np.linspace(-0.5, 0.5, 11)]
        down = [static(g, w)[0] for w in np.linspace(0.5, -0.5, 11)][::-1]
        # ascending lags by h below, descending by h above (interior levels)
        assert np.allclose(np.array(down[1:-1]) - np.array(up[1:-1]), 2 * h * 0.5, atol=1e-14)
    finally:
        g.terminate()


def test_misalignment_g_sensitivity_and_saturation():
    g = gyro(delta_y=0.01, m_g_x=1e-5, omega_max=2.0)
    try:
        u, sat, w_in, _ = static(g, 1.0, omega_b_y=0.3, f_b_x=9.8)
        e = np.array([1.0, 0.01, 0.0]) / math.hypot(1.0, 0.01)
        assert w_in == pytest.approx(e @ [1.0, 0.3, 0.0] + 1e-5 * 9.8, rel=1e-14)
        assert u == pytest.approx(2.5 + 0.5 * w_in, rel=1e-14) and not sat
        u, sat, *_ = static(g, 3.0, omega_b_y=0.0, f_b_x=0.0)
        assert sat and u == pytest.approx(2.5 + 0.5 * 2.0, rel=1e-14)
        u, sat, *_ = static(g, -3.0)
        assert sat and u == pytest.approx(2.5 - 0.5 * 2.0, rel=1e-14)
    finally:
        g.terminate()


def test_frequency_output_counts_whole_pulses():
    g = gyro(S0=1000.0, u0=0.0, output_kind=2)  # Hz per rad/s
    try:
        g.set(omega_b_x=0.1234)
        us = []
        for _ in range(1000):
            g.step(0.01)
            us.append(g.getter("u")()[0])
        us = np.array(us)
        assert np.allclose(us * 0.01, np.round(us * 0.01))   # whole pulses per sample
        assert abs(us.mean() - 123.4) <= 1.0 / 10.0 + 1e-9   # one pulse over the 10 s window
    finally:
        g.terminate()


def test_noise_levels_and_seed():
    def record(seed, **par):
        g = gyro(rng_seed=seed, **par)
        try:
            out = []
            for _ in range(4000):
                g.step(0.01)
                out.append(g.getter("u")()[0])
            return np.array(out)
        finally:
            g.terminate()

    a = record(3, sigma_u=1e-3)
    assert np.std(a) == pytest.approx(1e-3, rel=0.05)
    assert np.array_equal(a, record(3, sigma_u=1e-3)) and not np.array_equal(a, record(4, sigma_u=1e-3))
    n = record(3, allan_N=1e-4)          # white rate: sigma N / sqrt(h) through S0
    assert np.std(n) == pytest.approx(0.5 * 1e-4 / math.sqrt(0.01), rel=0.05)


def test_per_run_draws_depend_on_run_index_only():
    def zero(run, seed=1):
        g = gyro(rng_seed=seed, sigma_u0_run=0.01, sigma_S_run=1e-3)
        try:
            g.set(run_index=run)
            return static(g, 0.0)[0], static(g, 1.0)[0]
        finally:
            g.terminate()

    assert zero(1) == zero(1) and zero(1) != zero(2)
    draws = np.array([zero(k)[0] for k in range(200)]) - 2.5
    assert np.std(draws) == pytest.approx(0.01, rel=0.15)


def test_power_off_reads_zero_and_bad_parameters_refused():
    g = gyro()
    try:
        assert static(g, 1.0, power_on=False)[0] == 0.0
        assert static(g, 1.0, power_on=True)[0] == pytest.approx(3.0)
    finally:
        g.terminate()
    with pytest.raises(RigError, match="output_kind"):
        gyro(output_kind=7)
