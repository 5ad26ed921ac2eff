"""k = 2 coverage of the shaker and acoustic estimators of a single accelerometer (issue 11).

Closed loop: random truth -> accel_single_axis FMU on the shaker / horn FMUs (DUT white noise,
control-channel noise) -> run -> estimator, |err| / u pooled over INERTEST_VIB_MC runs (20 in
the suite with a loose check, 200 in ``make verify`` with ``Coverage.check``: 95 +- 3 % at the
dof each parameter reports). Every u here comes from the records (batch means, fit residuals).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from stdlib_procedures._resonance_fit import half_power_q, peak_freq
from tests.verification import acoustic_lines as AL
from tests.verification import vib_kit as V
from tests.verification.test_dry_run_vibration import compile_plan

MC_RUNS = int(os.environ.get("INERTEST_VIB_MC", "20"))
G0 = 9.80665
CTRL_NOISE = 0.02  # (m/s^2)/sqrt(Hz) on the control channel
AC_F_LO, AC_F_HI = 45.0, 2000.0  # the horn's band (pink)
AC_AREA, AC_MASS = 4e-4, 0.05  # exposed surface [m^2], mass [kg] of the DUT


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    from rigs.fmu.build import build_all
    from inertest_dsl.rigfile import load_rig

    build_all()
    d = tmp_path_factory.mktemp("vibcov_rig")
    V.write_rig(d, par_ctrl_noise=CTRL_NOISE)
    # the horn's band 45 Hz - 2 kHz: the DUT's synthesis costs 16 samples per period of its top;
    # no level lag, so that the pressure over a reading is the command's (the truth below)
    p = d / "vib_rig.toml"
    p.write_text(p.read_text().replace("[devices.ac1.envelope]", "[devices.ac1.parameters]\n"
                                       f"par_f_hi = {AC_F_HI!r}\npar_tau = 0.0\n"
                                       "[devices.ac1.envelope]"))
    return load_rig(p)


def _k1(rng) -> float:
    return V.K1 * (1 + rng.uniform(-0.02, 0.02))


def _finish(cov, kit) -> None:
    """The suite's sets are small: no gross under-coverage; the 200-run figure is the test."""
    if MC_RUNS >= 200:
        cov.check()
    else:
        print(cov.summary())
        assert cov.coverage >= 0.75, cov.summary()


def _collect(kit, pid, plan, rig, make, seed, runs: int | None = None):
    cov = kit.Coverage(pid)
    rng = np.random.default_rng(seed)
    for i in range(MC_RUNS if runs is None else runs):
        truth, expected = make(rng)
        est = V.run(plan, rig, truth, seed=seed * 1000 + i).estimates["cal"]
        if callable(expected):  # a truth that depends on what the run chose (a reference)
            expected = expected(est)
        z = V.z(est, expected)
        cov.add(z, {n: est.parameters[n].dof for n in expected})
        assert max(z.values()) < 6, (i, z)
    return cov


def test_stability_coverage(kit, rig):
    call = (f"  cal = vib.accel_stability(vib: vib, head: head, meter: meter, freq: 200 Hz, "
            f"level: 10 g, duration: 2 s, scale_factor: {V.K1!r} V/(m/s^2), natural_freq: 800 Hz, "
            "damping_ratio: 0.3, baseline: 1 s, settle: 0.3 s)")
    plan = compile_plan(V.method(["head", "vib", "meter"], call), rig)
    A, r = 10 * G0, 200 / 800
    mu = 1 / math.sqrt((1 - r * r) ** 2 + 4 * 0.3 ** 2 * r * r)

    def make(rng):
        K2, k1 = rng.uniform(-5e-6, 5e-6), _k1(rng)
        t = V.truth(None, K2=K2, k1=k1, K0=rng.uniform(-0.5, 0.5))
        # sensed amplitude k1 A mu (1 + 2 K2 g): the incremental gain at the +1 g point
        return t, {"vib_mean_shift_x": k1 * K2 * A * A / 2,
                   "vib_mean_shift_in_x": k1 * K2 * A * A / 2 / V.K1,
                   "vib_ac_amplitude_x": k1 * A * mu * (1 + 2 * K2 * V.G_SITE),
                   "vib_ac_ratio_x": k1 / V.K1 * (1 + 2 * K2 * V.G_SITE),
                   "vib_post_shift_x": 0.0}

    _finish(_collect(kit, "vib.accel_stability", plan, rig, make, 21), kit)


def test_strength_coverage(kit, rig):
    call = ("  cal = vib.accel_strength(vib: vib, head: head, meter: meter, freq: 200 Hz, "
            "level: 30 g, duration: 1 s, dwell: 2 s, settle: 0.3 s)")
    plan = compile_plan(V.method(["head", "vib", "meter"], call), rig)

    def make(rng):
        k1, K0 = _k1(rng), rng.uniform(-0.5, 0.5)
        db, sr = rng.uniform(-0.01, 0.01), rng.uniform(-1e-3, 1e-3)
        t = V.truth(None, k1=k1, K0=K0, damage_level=20 * G0, damage_shift_bias=db,
                    damage_shift_sf_rel=sr)
        return t, {"shift_bias_x": k1 * db, "shift_scale_factor_x": k1 * sr,
                   "bias_pre_x": k1 * K0, "scale_factor_pre_x": k1}

    _finish(_collect(kit, "vib.accel_strength", plan, rig, make, 22), kit)


def test_vibropendulous_coverage(kit, rig):
    call = ("  cal = vib.accel_vibropendulous(vib: slip, table: table, meter: meter, "
            f"scale_factor: {V.K1!r} V/(m/s^2), levels: [5 g, 10 g], static_dwell: 1 s, "
            "vib_dwell: 2 s, settle: 0.3 s)")
    plan = compile_plan(V.method(["table", "slip", "meter"], call), rig)

    def make(rng):
        k1 = _k1(rng)
        K2, Kip, Kpp = rng.uniform(-5e-6, 5e-6, 3)
        t = V.truth(None, k1=k1, K2=K2, K_ip=Kip, K_pp=Kpp)
        return t, {"vibropendulous_in_x": Kip * k1 / V.K1, "nonlin_2_x": K2 * k1 / V.K1,
                   "cross_square_pp_x": Kpp * k1 / V.K1}

    _finish(_collect(kit, "vib.accel_vibropendulous", plan, rig, make, 23), kit)


def test_resonance_search_coverage(kit, tmp_path):
    """DUT f0 700-900 Hz, xi 0.03-0.08 on a fixture at 1500 Hz, Q 20: f_r, the half-power Q
    and the gain (dB over the reference frequency) of the DUT from the local fits of the up and
    down sweeps."""
    rig = V.write_rig(tmp_path, par_fix_fn=1500.0, par_fix_q=20.0, par_ctrl_noise=CTRL_NOISE)
    call = ("  cal = vib.accel_resonance_search(vib: vib, head: head, meter: meter, "
            "f_start: 500 Hz, f_stop: 2000 Hz, rate: 2 oct/min, window: 0.5 s, windows: 130)")
    plan = compile_plan(V.method(["head", "vib", "meter"], call), rig)

    def make(rng):
        f0, xi = rng.uniform(700, 900), rng.uniform(0.03, 0.08)
        t = V.truth(None, f0=f0, xi=xi, delay=rng.uniform(0, 5e-5), k1=_k1(rng))

        def T(f):  # |H| of the model's DUT on its fixture (the delay and k1 drop out)
            z, r = f / f0, f / 1500.0
            return np.abs(1 / (1 - z * z + 2j * xi * z)
                          * (1 + 1j * r / 20) / (1 - r * r + 1j * r / 20))

        fr = peak_freq(f0, xi)
        peak = T(np.linspace(0.97 * fr, 1.03 * fr, 60001)).max()
        return t, lambda est: {
            "resonance_freq_1": fr, "resonance_q_1": half_power_q(f0, xi),
            "resonance_gain_db_1": 20 * math.log10(peak / T(est.extra["gain_reference_hz"]))}

    _finish(_collect(kit, "vib.accel_resonance_search", plan, rig, make, 24), kit)


def test_resonance_search_broad_peak_coverage(kit, tmp_path):
    """The AV-20's own broad peak, xi 0.1-0.35 (Q 1.2-5), under a fixture at 2.5 kHz above the
    band, on the shaker example's sweep (25 Hz - 2 kHz at 2 oct/min): f_r and Q (the span
    capped at +-50 % of f_r). 5 runs in the suite (each sweeps 6.3 octaves twice), 200 in verify."""
    rig = V.write_rig(tmp_path, par_fix_fn=2500.0, par_fix_q=20.0, par_ctrl_noise=CTRL_NOISE)
    call = ("  cal = vib.accel_resonance_search(vib: vib, head: head, meter: meter, "
            "f_start: 25 Hz, f_stop: 2000 Hz, rate: 2 oct/min, window: 0.5 s, windows: 380, "
            "expected_q: 20)")
    plan = compile_plan(V.method(["head", "vib", "meter"], call), rig)

    def make(rng):
        f0, xi = rng.uniform(700, 900), rng.uniform(0.1, 0.35)
        t = V.truth(None, f0=f0, xi=xi, delay=rng.uniform(0, 5e-5), k1=_k1(rng))
        return t, {"resonance_freq_1": peak_freq(f0, xi), "resonance_q_1": half_power_q(f0, xi)}

    _finish(_collect(kit, "vib.accel_resonance_search", plan, rig, make, 26,
                     runs=MC_RUNS if MC_RUNS >= 200 else 5), kit)


def acoustic_truth(rng, k1: float, seed: int, level_db: float = 140.0) -> float:
    """The DUT's acoustic rms at the output over the realised lines of its first line set:
    k1 (S/m) p sqrt(sum a_i^2 mu_i^2 / sum a_i^2), p = P_min 10^(L/20)."""
    f, a, _ = AL.power_law_lines(AL.vib_rng(seed), AC_F_LO, AC_F_HI, -1.0, 1.0)
    p = 2e-5 * 10 ** (level_db / 20)
    return k1 * AC_AREA / AC_MASS * p * AL.line_mu_rms(f, a, 800.0, 0.3)


def test_acoustic_coverage(kit, rig):
    """The mean shift on - baseline (truth 0: the acoustic input enters after the
    nonlinearity) from the DUT's white noise, and the rms increase sqrt(ms_on - ms_floor) of
    the output's mean square over its noise floor against the DUT's realised lines."""
    call = (f"  cal = vib.accel_acoustic(horn: horn, head: head, meter: meter, "
            f"levels: [140 dB_SPL], reversed_level: 140 dB_SPL, scale_factor: {V.K1!r} V/(m/s^2), "
            "natural_freq: 800 Hz, damping_ratio: 0.3, f_hi: 2 kHz, dwell: 5 s, settle: 0.3 s)")
    plan = compile_plan(V.method(["head", "horn", "meter"], call), rig)
    seeds = iter(range(7000, 7000 + MC_RUNS))

    def make(rng):
        k1, seed = _k1(rng), next(seeds)
        t = V.truth(None, k1=k1, K0=rng.uniform(-0.5, 0.5), K2=rng.uniform(-5e-6, 5e-6),
                    acoustic_area=AC_AREA, acoustic_mass=AC_MASS, rng_seed=seed)
        return t, {"acoustic_mean_shift_x": 0.0,
                   "acoustic_rms_increase_x": acoustic_truth(rng, k1, seed)}

    cov = _collect(kit, "vib.accel_acoustic", plan, rig, make, 25)
    print("vib.accel_acoustic k=2 coverage per output:", cov.per_parameter())
    _finish(cov, kit)
