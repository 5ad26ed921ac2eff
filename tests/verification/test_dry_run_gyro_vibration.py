"""Closed-loop dry runs of the floated gyro under vibration and sound: shaker / acoustic FMUs
driving the floated_gyro FMU's environmental inputs (shaker axis in case axes from the pose).

Anisoelastic schemes (horizontal I and II, vertical) noise-free to ~1e-9 through `during`
vibration dwells of whole periods; the vertical scheme II refused; the random-life procedure
with a dose-triggered passport shift detected (and none without it); the acoustic rate-table
test recovering c0, c1 and S (the resonance sweep: test_dry_run_gyro_resonance.py).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

import gyroenv_kit as K

FAST = "dwell: 2 s, settle: 0.5 s"
ANISO = {"vib.gyro_aniso_horizontal_I": ("horizontal", ("g2_IS", "g2_II", "g2_SS")),
         "vib.gyro_aniso_horizontal_II": ("horizontal", ("g2_IO", "g2_II")),
         "vib.gyro_aniso_vertical": ("vertical", ("g2_IO", "g2_OS", "g2_IS", "g2_SS", "g2_II"))}


@pytest.fixture(scope="module")
def rigs(tmp_path_factory):
    d = tmp_path_factory.mktemp("gvib")
    return {k: K.write_rig(d, k) for k in ("horizontal", "vertical", "life", "acoustic")}


@pytest.mark.parametrize("proc", list(ANISO))
def test_aniso_noise_free(rigs, proc):
    which, names = ANISO[proc]
    rig = rigs[which]
    plan = K.plan_for(rig, which, f"{proc}(vib: vib, servo_table: table, fgyro: gyro, "
                                   f"angles: [0 deg, 60 deg, 120 deg, 180 deg, 240 deg, 300 deg], "
                                   f"{FAST})")
    t = K.truth(None, noise=False)
    est = K.dry_run(plan, rig, t)
    for n in names:
        assert est.parameters[n].value == pytest.approx(t[K.FLOATED[n]], rel=1e-8), n


def test_vertical_scheme_II_is_refused_at_check_time(rigs):
    res = K.check(rigs["vertical"], "vertical",
                  f'vib.gyro_aniso_vertical(vib: vib, servo_table: table, fgyro: gyro, '
                  f'scheme: "II", {FAST})')
    assert res.plan is None
    text = res.sink.render()
    assert "E280" in text and "OA vertical" in text


def test_random_life_detects_a_dose_triggered_shift(rigs):
    rig = rigs["life"]
    call = ("vib.gyro_random_life(vib: vib, head: head, servo_table: table, supply: supply, "
            "fgyro: gyro, "
            "exposure: 5 s, spin_up: 0.5 s, record_dwell: 2 s, cal_dwell: 5 s, cal_settle: 0.5 s)")
    plan = K.plan_for(rig, "life", call)
    shift = dict(dmg_dose=1.0, dmg_w0=5e-7, dmg_kI=3e-8)
    est = K.dry_run(plan, rig, K.truth(None, noise=True, **shift))
    p = est.parameters
    assert "changed" in p["delta_bias"].flags and "changed" in p["delta_g_sens_I"].flags
    assert p["delta_bias"].value == pytest.approx(5e-7, abs=4 * p["delta_bias"].u)
    # noise-free: exactly the injected shifts, nothing else
    t = K.truth(None, noise=False, **shift)
    p = K.dry_run(plan, rig, t).parameters
    assert p["delta_bias"].value == pytest.approx(5e-7, rel=1e-8)
    assert p["delta_g_sens_I"].value == pytest.approx(3e-8, rel=1e-8)
    for n in ("g_sens_O", "g_sens_S", "g2_IS", "g2_SS"):
        assert abs(p[f"delta_{n}"].value) < 1e-9 * abs(t[K.FLOATED[n]]), n
    # the operating exposure: the rectified shift of the mean, kII A^2 + kSS A^2 ... per axis
    assert "vib_shift" in p


def test_acoustic_rate_table_noise_free(rigs):
    rig = rigs["acoustic"]
    call = ("dyn.acoustic_gyro_rate_table(table: rt, horn: horn, fgyro: gyro, record_time: 2 s, "
            "rate_stable: 1 s, spl_stable: 1 s)")
    plan = K.plan_for(rig, "acoustic", call)
    t = K.truth(None, noise=False, ac_c0=2e-9, ac_c1=3e-6)
    est = K.dry_run(plan, rig, t)
    p = est.parameters
    assert p["scale_factor"].value == pytest.approx(1.0, rel=1e-9)
    assert p["acoustic_c0"].value == pytest.approx(2e-9, rel=1e-8)
    assert p["acoustic_c1"].value == pytest.approx(3e-6, rel=1e-8)


def _aniso_mc(rig, which, proc, names, n, seed0, freqs=""):
    plan = K.plan_for(rig, which, f"{proc}(vib: vib, servo_table: table, fgyro: gyro, "
                                  "angles: [0 deg, 60 deg, 120 deg, 180 deg, 240 deg, 300 deg], "
                                  f"{freqs}{FAST})")
    zs = []
    for k in range(n):
        rng = np.random.default_rng(seed0 + k)
        t = K.truth(rng)
        est = K.dry_run(plan, rig, t, seed=seed0 + k)
        zs.append(K.normalised_errors(est, t, {m: K.FLOATED[m] for m in names}))
    return zs


def _acoustic_mc(rig, n, seed0, zero=False):
    call = ("dyn.acoustic_gyro_rate_table(table: rt, horn: horn, fgyro: gyro, record_time: 2 s, "
            "rate_stable: 1 s, spl_stable: 1 s)")
    plan = K.plan_for(rig, "acoustic", call)
    zs, insignificant = [], []
    for k in range(n):
        rng = np.random.default_rng(seed0 + k)
        c0, c1 = (0.0, 0.0) if zero else (rng.uniform(1e-9, 3e-9), rng.uniform(1e-6, 4e-6))
        t = K.truth(rng, ac_c0=c0, ac_c1=c1)
        p = K.dry_run(plan, rig, t, seed=seed0 + k).parameters
        zs.append({"S": (p["scale_factor"].value - 1.0) / p["scale_factor"].u,
                   "c0": (p["acoustic_c0"].value - c0) / p["acoustic_c0"].u,
                   "c1": (p["acoustic_c1"].value - c1) / p["acoustic_c1"].u})
        insignificant += [abs(p[m].value) <= 2 * p[m].u
                          for m in ("acoustic_c0", "acoustic_c1", "acoustic_bias_shift")]
    return zs, insignificant


def test_seeded_monte_carlo(rigs):
    zs = []
    for proc, (which, names) in ANISO.items():
        zs += _aniso_mc(rigs[which], which, proc, names, 3, 500, "freqs: [50 Hz], ")
    za, _ = _acoustic_mc(rigs["acoustic"], 4, 900)
    assert max(abs(v) for z in zs + za for v in z.values()) < 4.5
    assert K.coverage(zs + za) >= 0.8


@pytest.mark.skipif(not os.environ.get("INERTEST_GYROENV_MC"),
                    reason="coverage run: INERTEST_GYROENV_MC=200 (make verify)")
def test_coverage_200_vibration(tmp_path):
    n = int(os.environ["INERTEST_GYROENV_MC"])
    for proc, (which, names) in ANISO.items():
        cov = K.coverage(_aniso_mc(K.write_rig(tmp_path, which), which, proc, names, n, 30_000))
        print(f"{proc} k=2 coverage over {n} runs x {len(names)} coefficients: {cov:.3f}")
        assert 0.92 <= cov <= 0.98
    zs, _ = _acoustic_mc(K.write_rig(tmp_path, "acoustic"), n, 40_000)
    _, ins = _acoustic_mc(K.write_rig(tmp_path, "acoustic"), n, 50_000, zero=True)
    cov, frac = K.coverage(zs), float(np.mean(ins))
    print(f"dyn.acoustic_gyro_rate_table k=2 coverage of S, c0, c1 over {n} runs: {cov:.3f}; "
          f"c0 = c1 = 0: c0, c1 and the bias shift not significant in {frac:.3f} of "
          f"{n} runs x 3")
    assert 0.92 <= cov <= 0.98 and frac >= 0.92


@pytest.mark.skipif(not os.environ.get("INERTEST_GYROENV_MC"),
                    reason="coverage run: INERTEST_GYROENV_MC=200 (make verify)")
def test_coverage_200_random_life_false_alarms(tmp_path):
    """No change injected: each passport parameter is flagged 'changed' in about 5 % of runs."""
    n = int(os.environ["INERTEST_GYROENV_MC"])
    rig = K.write_rig(tmp_path, "life")
    plan = K.plan_for(rig, "life", "vib.gyro_random_life(vib: vib, head: head, servo_table: "
                                   "table, supply: supply, fgyro: gyro, exposure: 2 s, "
                                   "spin_up: 0.5 s, record_dwell: 2 s, cal_dwell: 5 s, "
                                   "cal_settle: 0.5 s)")
    flags = []
    for k in range(n):
        rng = np.random.default_rng(60_000 + k)
        p = K.dry_run(plan, rig, K.truth(rng), seed=60_000 + k).parameters
        flags += ["changed" in p[f"delta_{m}"].flags for m in K.FLOATED if f"delta_{m}" in p]
    rate = float(np.mean(flags))
    print(f"vib.gyro_random_life false-alarm rate at 2 sigma over {n} runs: {rate:.3f}")
    assert 0.02 <= rate <= 0.08
