"""floated_gyro FMU: the environmental inputs (field, acoustic, vibration, dose) against closed
forms, and bitwise-unchanged outputs when they are all off (the defaults)."""

from __future__ import annotations

import hashlib
import math
import struct

import numpy as np
import pytest

from rigs.fmu.slave import FmuInstance

COEF = dict(w0=2.4e-6, kO=4.9e-8, kI=1.5e-7, kS=-9.9e-8, kOS=1.5e-9, kSS=2e-9, kIO=-1e-9,
            kII=-2.5e-9, kIS=1.3e-9, H=0.05, k_TM=2e-3)
# sha256 of the trace below. Recorded first with the model before the environmental inputs
# existed (9c646a89...); re-recorded when the drift noise moved to noise_terms.h, whose B, K and R
# terms (all on in this trace) are exact step means and so draw a different stream; the
# zero-B/K/R scenarios of floated_noise_golden.py hold the older streams bit for bit.
GOLDEN = "3912750e55b7262c084c2bdbb6b8f4d1aa7b0501b7a0411b4c449adbe1cc5c02"


def _trace(extra: dict | None = None) -> str:
    h = hashlib.sha256()
    for mode in (0, 1, 2):
        start = dict(w0=2.4e-6, kO=4.9e-8, kI=1.5e-7, kS=-9.9e-8, kOS=1.5e-9, kSS=2e-9,
                     kIO=-1e-9, kII=-2e-9, kIS=1.3e-9, H=0.05, k_TM=2e-3, drift_N=5.8e-7,
                     drift_B=1e-7, drift_tau_B=100.0, drift_K=1e-9, drift_R=1e-12,
                     i_sigma=2e-6, rng_seed=7, mode=mode, I_float=1e-4, f_d=0.05,
                     **(extra or {}))
        fmu = FmuInstance("floated_gyro", start, "fg")
        t = 0.0
        for k in range(400):
            fmu.set(f_x=9.81 * (k % 7) / 7, f_y=-3.0 + 0.01 * k, f_z=1.5, w_y=1e-5 * (k % 5),
                    i_cmd=1e-4 if mode == 0 else 0.0)
            hh = (0.0, 0.01, 0.1, 1.0)[k % 4]
            fmu.do_step(t, hh)
            t += hh
            for v in fmu.get("i_tm", "omega_ind", "beta", "u_po", "omega_float"):
                h.update(struct.pack("<d", float(v)))
        fmu.terminate()
    return h.hexdigest()


def test_defaults_are_bitwise_the_model_without_environment():
    assert _trace() == GOLDEN
    # the environment parameters set but their inputs off: still bitwise the same
    assert _trace({"mag_s_I": 1e-3, "ac_c0": 1e-6, "res_fn_1": 50.0, "res_gI_1": 1e-6}) == GOLDEN
    # and the trace does see a change (the test can fail)
    assert _trace({"mag_s_I": 1e-3, "B_b_y": 1e-4}) != GOLDEN


def _drift(f):
    fO, fI, fS = f
    c = COEF
    return (c["w0"] + c["kO"] * fO + c["kI"] * fI + c["kS"] * fS + c["kOS"] * fO * fS
            + c["kSS"] * fS ** 2 + c["kIO"] * fI * fO + c["kII"] * fI ** 2 + c["kIS"] * fI * fS)


def _fmu(**kw) -> FmuInstance:
    return FmuInstance("floated_gyro", {**COEF, "mode": 1, **kw}, "fg")


F0 = (1.0, -2.0, 9.5)


def test_magnetic_term_is_s_dot_B_plus_even_term():
    fmu = _fmu(mag_s_O=2e-3, mag_s_I=-1e-3, mag_s_S=5e-4, mag_quad=0.4)
    B = (3e-4, -1e-4, 2e-4)
    fmu.set(f_x=F0[0], f_y=F0[1], f_z=F0[2], B_b_x=B[0], B_b_y=B[1], B_b_z=B[2])
    fmu.do_step(0.0, 0.1)
    want = _drift(F0) + 2e-3 * B[0] - 1e-3 * B[1] + 5e-4 * B[2] + 0.4 * sum(b * b for b in B)
    assert float(fmu.get("omega_float")[0]) == pytest.approx(want, rel=1e-13)
    fmu.terminate()


def test_acoustic_term_p2_c0_c1():
    fmu = _fmu(ac_c0=1e-9, ac_c1=2e-6)
    fmu.set(f_x=F0[0], f_y=F0[1], f_z=F0[2], w_y=0.3, ac_kind=1, ac_p=20.0)
    fmu.do_step(0.0, 0.1)
    want = 0.3 + _drift(F0) + 400.0 * (1e-9 + 2e-6 * 0.3)
    assert float(fmu.get("omega_float")[0]) == pytest.approx(want, rel=1e-13)
    fmu.terminate()


def _quad(d):
    c = COEF
    return (c["kOS"] * d[0] * d[2] + c["kSS"] * d[2] ** 2 + c["kIO"] * d[1] * d[0]
            + c["kII"] * d[1] ** 2 + c["kIS"] * d[1] * d[2])


@pytest.mark.parametrize("d", [(1.0, 0.0, 0.0), (0.0, 0.6, 0.8), (0.48, 0.6, 0.64)])
def test_sine_dwell_rectifies_the_anisoelastic_drift(d):
    """Over whole periods the mean drift is w*(f0) + (d'Qd) A^2/2, the linear term averages
    out; the per-step mean integrates the sine exactly over any step."""
    A, fv = 30.0, 37.0
    fmu = _fmu()
    fmu.set(f_x=F0[0], f_y=F0[1], f_z=F0[2], vib_kind=1, vib_freq=fv, vib_amp=A,
            vib_dir_b_x=d[0], vib_dir_b_y=d[1], vib_dir_b_z=d[2])
    n, h = 37, 1.0 / 37.0 / 3  # 3 steps a period, 12 1/3 periods
    vals = []
    for k in range(n):
        fmu.do_step(k * h, h)
        vals.append(float(fmu.get("omega_float")[0]))
    T = n * h
    # exact mean of A sin over [0, T] and of A^2 sin^2
    w = 2 * math.pi * fv
    m1 = (1 - math.cos(w * T)) / (w * T)
    m2 = 0.5 - math.sin(2 * w * T) / (4 * w * T)
    g = np.array([COEF["kO"] + COEF["kOS"] * F0[2] + COEF["kIO"] * F0[1],
                  COEF["kI"] + COEF["kIO"] * F0[0] + 2 * COEF["kII"] * F0[1] + COEF["kIS"] * F0[2],
                  COEF["kS"] + COEF["kOS"] * F0[0] + 2 * COEF["kSS"] * F0[2] + COEF["kIS"] * F0[1]])
    want = _drift(F0) + float(g @ d) * A * m1 + _quad(d) * A * A * m2
    assert np.mean(vals) == pytest.approx(want, rel=1e-11, abs=1e-20)
    assert float(fmu.get("vib_dose")[0]) == pytest.approx(0.5 * A * A * T, rel=1e-12)
    assert float(fmu.get("vib_re")[0]) == pytest.approx(A * float(g @ d), rel=1e-12)
    fmu.terminate()


def test_random_vibration_rectifies_its_mean_square():
    d = (0.0, 0.6, 0.8)
    fmu = _fmu()
    fmu.set(f_x=F0[0], f_y=F0[1], f_z=F0[2], vib_kind=2, vib_amp=20.0,
            vib_dir_b_x=d[0], vib_dir_b_y=d[1], vib_dir_b_z=d[2])
    fmu.do_step(0.0, 0.5)
    assert float(fmu.get("omega_float")[0]) == pytest.approx(_drift(F0) + _quad(d) * 400.0,
                                                             rel=1e-13)
    fmu.terminate()


def test_structural_mode_phasor_is_a_second_order_response():
    fn, Q, gI = 80.0, 12.0, 3e-7
    fmu = _fmu(res_fn_1=fn, res_q_1=Q, res_gI_1=gI, kO=0.0, kI=0.0, kS=0.0, kOS=0.0, kSS=0.0,
               kIO=0.0, kII=0.0, kIS=0.0)
    for f in (20.0, 79.0, 80.0, 150.0):
        fmu.set(vib_kind=1, vib_freq=f, vib_amp=5.0, vib_dir_b_y=1.0)
        fmu.do_step(0.0, 0.1)
        H = 1.0 / (1 - (f / fn) ** 2 + 1j * f / (Q * fn))
        got = complex(float(fmu.get("vib_re")[0]), float(fmu.get("vib_im")[0]))
        assert got == pytest.approx(5.0 * gI * H, rel=1e-12)
    fmu.terminate()


def test_dose_switches_the_passport_shifts_on():
    fmu = _fmu(dmg_dose=100.0, dmg_w0=1e-6, dmg_kI=2e-8)
    fmu.set(f_x=F0[0], f_y=F0[1], f_z=F0[2], vib_kind=2, vib_amp=10.0, vib_dir_b_x=1.0)
    fmu.do_step(0.0, 0.5)  # dose 50: below
    before = float(fmu.get("omega_float")[0])
    fmu.do_step(0.5, 0.5)  # dose 100 at the step end: shifts from the next step on
    fmu.do_step(1.0, 0.5)
    after = float(fmu.get("omega_float")[0])
    assert after - before == pytest.approx(1e-6 + 2e-8 * F0[1], rel=1e-9)
    fmu.terminate()
