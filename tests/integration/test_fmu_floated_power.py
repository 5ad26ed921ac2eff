"""floated_gyro FMU power input: unpowered, every output is 0 and nothing is drawn; the vibration
dose still accrues, so the passport shifts due after it apply once the gyro is powered again,
its torque-feedback loop starting locked."""

from __future__ import annotations

import pytest

from rigs.fmu.build import build_fmu
from rigs.fmu.slave import FmuInstance

COEF = dict(w0=2.4e-6, kI=1.5e-7, H=0.05, k_TM=2e-3, mode=1)
OUT = ("omega_float", "i_tm", "omega_ind", "beta", "u_po", "vib_re", "vib_im", "vib_f")


@pytest.fixture(scope="module", autouse=True)
def _built():
    build_fmu("floated_gyro")


def test_unpowered_outputs_zero_dose_accrues_shift_applies_after():
    fmu = FmuInstance("floated_gyro", {**COEF, "dmg_dose": 500.0, "dmg_w0": 3e-7,
                                       "drift_N": 1e-6, "rng_seed": 3}, "fg")
    try:
        fmu.set(f_y=-9.8, power_on=False, vib_kind=2, vib_amp=10.0, vib_dir_b_y=1.0)
        t = 0.0
        for _ in range(60):  # 6 s at 10 m/s^2 rms: dose 600 (m/s^2)^2 s
            fmu.do_step(t, 0.1)
            t += 0.1
            assert all(v == 0.0 for v in fmu.get(*OUT))
        assert float(fmu.get("vib_dose")[0]) == pytest.approx(600.0, rel=1e-12)
        fmu.set(power_on=True, vib_kind=0, vib_amp=0.0)
        fmu.do_step(t, 0.1)
        w = float(fmu.get("omega_ind")[0])
        want = 2.4e-6 + 1.5e-7 * -9.8 + 3e-7  # locked at once, the shift applied
        assert w == pytest.approx(want, abs=5 * 1e-6 / 0.1 ** 0.5)
    finally:
        fmu.terminate()


def test_unpowered_draws_nothing():
    def run(off_steps):
        fmu = FmuInstance("floated_gyro", {**COEF, "drift_N": 1e-6, "i_sigma": 1e-6,
                                           "rng_seed": 9}, "fg")
        try:
            t = 0.0
            fmu.set(power_on=False)
            for _ in range(off_steps):
                fmu.do_step(t, 0.1)
                t += 0.1
            fmu.set(power_on=True)
            out = []
            for _ in range(5):
                fmu.do_step(t, 0.1)
                t += 0.1
                out.append(float(fmu.get("omega_float")[0]))
            return out
        finally:
            fmu.terminate()
    assert run(0) == run(7)  # the same noise stream after any time unpowered
