"""The floated SDF gyro FMU (rigs/fmu/floated_gyro) against the drift model and its modes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rigs.fmu import build
from rigs.fmu.slave import FmuInstance

G = 9.80665
TRUTH = dict(w0=2.4e-6, kO=5e-8, kI=1.5e-7, kS=-1e-7, kOS=1.5e-9, kSS=2e-9, kIO=-1e-9,
             kII=-2e-9, kIS=1.3e-9)


def drift(f):
    fO, fI, fS = f
    t = TRUTH
    return (t["w0"] + t["kO"] * fO + t["kI"] * fI + t["kS"] * fS + t["kOS"] * fO * fS
            + t["kSS"] * fS ** 2 + t["kIO"] * fI * fO + t["kII"] * fI ** 2 + t["kIS"] * fI * fS)


def test_fmu_validates():
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(build.build_fmu("floated_gyro"))) == []


@pytest.mark.parametrize("f", [(0.0, 0.0, G), (3.0, -4.0, 8.1), (-G, 0.0, 0.0)])
def test_drift_model_every_term(f):
    fmu = FmuInstance("floated_gyro", dict(TRUTH), "fg")
    fmu.set(f_x=f[0], f_y=f[1], f_z=f[2], w_y=3e-5, w_x=1.0, w_z=-2.0)  # only w_I is sensed
    fmu.do_step(0.0, 0.0)
    rate, = fmu.getter("omega_float")()
    assert rate == pytest.approx(3e-5 + drift(f), rel=1e-14)


def test_no_fO_squared_term():
    base = FmuInstance("floated_gyro", dict(TRUTH), "a")
    base.set(f_x=5.0)
    base.do_step(0.0, 0.0)
    other = FmuInstance("floated_gyro", dict(TRUTH), "b")
    other.set(f_x=-5.0)
    other.do_step(0.0, 0.0)
    # drift(fO) - drift(-fO) = 2 kO fO exactly, and their mean has no fO^2 part
    a, b = base.getter("omega_float")()[0], other.getter("omega_float")()[0]
    assert (a + b) / 2 == pytest.approx(TRUTH["w0"], rel=1e-14)


def test_torque_feedback_steady_state_and_indicated_rate():
    fmu = FmuInstance("floated_gyro", {**TRUTH, "H": 0.05, "k_TM": 2e-3}, "tf")
    f = (1.0, -G, 2.0)
    fmu.set(f_x=f[0], f_y=f[1], f_z=f[2], w_y=1e-5, mode=1)
    read = fmu.getter("i_tm", "omega_ind")
    t = 0.0
    for _ in range(200):
        fmu.do_step(t, 0.01)
        t += 0.01
    i, w_ind = read()
    assert w_ind == pytest.approx(1e-5 + drift(f), rel=1e-12)
    assert i == pytest.approx(-0.05 * (1e-5 + drift(f)) / 2e-3, rel=1e-12)  # M_TM = -H(w + w*)


def test_open_loop_float_integrates_the_rate():
    """Rate-integrating (c = 0): beta -> (H / f_d) * integral(w_I + w*) after I / f_d."""
    p = {**TRUTH, "H": 0.05, "f_d": 0.02, "I_float": 2e-5, "k_PO": 20.0}
    fmu = FmuInstance("floated_gyro", p, "ol")
    fmu.set(mode=0, w_y=-TRUTH["w0"] + 1e-6)  # net rate 1e-6 rad/s
    read = fmu.getter("beta", "u_po")
    fmu.do_step(0.0, 10.0)
    beta, u = read()
    tau = 2e-5 / 0.02
    expect = 0.05 / 0.02 * 1e-6 * (10.0 - tau * (1 - math.exp(-10.0 / tau)))
    assert beta == pytest.approx(expect, rel=1e-12)
    assert u == pytest.approx(20.0 * beta, rel=1e-14)


def test_zero_step_advances_nothing_and_noise_is_white():
    p = {**TRUTH, "drift_N": 1e-6, "rng_seed": 5}
    fmu = FmuInstance("floated_gyro", p, "n")
    read = fmu.getter("omega_float")
    fmu.do_step(0.0, 0.0)
    r0 = read()[0]
    fmu.do_step(0.0, 0.0)
    assert read()[0] == r0 == pytest.approx(TRUTH["w0"], rel=1e-14)
    x = []
    for k in range(4000):
        fmu.do_step(k * 1.0, 1.0)
        x.append(read()[0] - TRUTH["w0"])
    assert np.std(x) == pytest.approx(1e-6, rel=0.06)  # N / sqrt(h), h = 1 s
    assert abs(np.corrcoef(x[:-1], x[1:])[0, 1]) < 0.06


def test_bad_parameters_are_a_one_line_error():
    from inertest_dsl.errors import RigError

    with pytest.raises(RigError, match="H > 0"):
        FmuInstance("floated_gyro", {"H": 0.0}, "bad")
