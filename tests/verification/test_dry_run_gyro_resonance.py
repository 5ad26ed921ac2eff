"""vib.gyro_resonance_sweep closed loop: the shaker FMU's log sweep driving the floated_gyro FMU
(two structural modes seen along different case axes), its tracking-filter phasor with the
filter's output noise, and the modal fit of the window means.

Noise-free: f_n, Q and the peak gain to ~1e-10 (the window-mean model is exact for the log sweep,
also for the windows where the sweep holds at f_stop). Noisy: the k = 2 intervals from the
residual scatter; a seeded Monte Carlo here, the 200-run coverage under INERTEST_GYROENV_MC
(make verify).
"""

from __future__ import annotations

import math
import os
import re

import numpy as np
import pytest

import gyroenv_kit as K
from stdlib_procedures.gyro_resonance import modal, resonance_sweep, window_grid, window_model

CALL = ("vib.gyro_resonance_sweep(vib: vib, head: head, fgyro: gyro, f_start: 60 Hz, "
        "f_stop: 480 Hz, rate: 16 oct/min, window: 0.2 s, windows: 57, sample: 0.01 s)")
TF_SIGMA = 1e-6  # tracking-filter noise per component per sample at 100 Hz [rad/s]


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    return K.write_rig(tmp_path_factory.mktemp("gres"), "life")


@pytest.fixture(scope="module")
def plan(rig):
    return K.plan_for(rig, "life", CALL)


def modes_truth(rng: np.random.Generator | None, noise: bool = True) -> dict:
    """Mode 1 along the IA, mode 2 along the SA (none along the OA: that sweep finds nothing)."""
    if rng is None:
        m = dict(res_fn_1=120.0, res_q_1=12.0, res_gI_1=2e-7, res_fn_2=300.0, res_q_2=20.0,
                 res_gS_2=-1.5e-7)
    else:
        m = dict(res_fn_1=rng.uniform(100, 140), res_q_1=rng.uniform(8, 20),
                 res_gI_1=rng.uniform(1e-7, 3e-7) * rng.choice([-1, 1]),
                 res_fn_2=rng.uniform(250, 350), res_q_2=rng.uniform(12, 30),
                 res_gS_2=rng.uniform(1e-7, 3e-7) * rng.choice([-1, 1]))
    return K.truth(rng, noise=noise, vib_tf_sigma=TF_SIGMA if noise else 0.0, **m)


def _z(est, t) -> dict[str, float]:
    p = est.parameters
    want = {"resonance_f_1": t["res_fn_1"], "resonance_q_1": t["res_q_1"],
            "resonance_gain_1": abs(t["res_gI_1"]) * t["res_q_1"],
            "resonance_f_2": t["res_fn_2"], "resonance_q_2": t["res_q_2"],
            "resonance_gain_2": abs(t["res_gS_2"]) * t["res_q_2"]}
    return {n: (p[n].value - v) / p[n].u for n, v in want.items()}


def test_noise_free_sweep_recovers_both_modes(rig, plan):
    t = modes_truth(None, noise=False)
    est = K.dry_run(plan, rig, t)
    p = est.parameters
    assert p["resonance_count"].value == 2
    assert p["resonance_f_1"].value == pytest.approx(120.0, rel=1e-10)
    assert p["resonance_q_1"].value == pytest.approx(12.0, rel=1e-10)
    assert p["resonance_gain_1"].value == pytest.approx(2e-7 * 12.0, rel=1e-10)
    assert p["resonance_f_2"].value == pytest.approx(300.0, rel=1e-10)
    assert p["resonance_q_2"].value == pytest.approx(20.0, rel=1e-10)
    assert p["resonance_free_high"].value == pytest.approx(120 * (1 + 2 / 12), rel=1e-10)
    orient = {d["orientation"] for d in est.extra["resonances"]}
    assert orient == {"I", "S"}  # the OA sweep sees neither mode
    # the frequencies came from the data: the sweep held at 480 Hz for the last windows
    assert max(est.extra["frf"]["I"]["f"]) == pytest.approx(480.0, rel=1e-12)


def test_response_above_the_destruction_limit_stops_the_sweep(rig):
    # mode 1 peaks at A c Q = 9.807 x 2e-7 x 12 = 2.4e-5 rad/s; the limit 1e-5 stops the sweep
    plan = K.plan_for(rig, "life", CALL[:-1] + ", output_limit: 1e-5 rad/s)")
    est = K.dry_run(plan, rig, modes_truth(None, noise=False))
    assert "stopped" in est.flags and "response_limit" in est.flags
    why = next(w for w in est.warnings if "destruction-risk limit" in w)
    f = float(re.search(r"at ([0-9.]+) Hz", why).group(1))
    assert 100.0 < f < 120.0  # stopped on the flank of the 120 Hz mode
    assert set(est.extra["windows"]) == {"I"}  # nothing recorded after the stop
    # no limit reached: the same plan runs to the end
    assert "stopped" not in K.dry_run(plan, rig, modes_truth(None, noise=False) | {
        "res_gI_1": 5e-8, "res_gS_2": -3e-8}).flags


def test_seeded_monte_carlo_closed_loop(rig, plan):
    zs = []
    for k in range(3):
        rng = np.random.default_rng(700 + k)
        t = modes_truth(rng)
        zs.append(_z(K.dry_run(plan, rig, t, seed=700 + k), t))
    assert max(abs(v) for z in zs for v in z.values()) < 4.5, zs


def _synthetic_rows(rng, x, sigma, n=20, k=math.log(2) * 16 / 60, dt=0.01, f_end=480.0):
    f_a = 60.0 * np.exp(k * dt * n * np.arange(57))
    grid = [np.minimum(fa * np.exp(k * dt * np.arange(1, n + 1)), f_end) for fa in f_a]
    fm = np.array([g.mean() for g in grid])
    H = window_model(grid, np.asarray(x), 2)
    H = H + sigma / math.sqrt(n) * (rng.standard_normal(H.size) + 1j * rng.standard_normal(H.size))
    return [dict(orientation="I", vib_f=f, level=1.0, vib_re=h.real, vib_im=h.imag, n=n)
            for f, h in zip(fm, H)]


def test_estimator_monte_carlo_coverage_on_window_means():
    """40 seeded sweeps of the window-mean model with white noise: k = 2 coverage of f_n, Q
    and gain of both modes (the u is the residual scatter's)."""
    inside = []
    for s in range(40):
        rng = np.random.default_rng(s)
        x = [1e-8, 2e-7, rng.uniform(100, 140), rng.uniform(8, 20), -1.5e-7,
             rng.uniform(250, 350), rng.uniform(12, 30)]
        p = resonance_sweep(_synthetic_rows(rng, x, 4e-8), rate=16 / 60, sample=0.01,
                            f_stop=480.0).parameters
        for j, (fn, q, c) in enumerate(((x[2], x[3], x[1]), (x[5], x[6], x[4])), 1):
            for n, v in ((f"resonance_f_{j}", fn), (f"resonance_q_{j}", q),
                         (f"resonance_gain_{j}", abs(c) * q)):
                inside.append(abs(p[n].value - v) <= 2 * p[n].u)
    assert 0.88 <= np.mean(inside) <= 0.995, np.mean(inside)


def test_windows_ending_before_f_stop_warn():
    rng = np.random.default_rng(1)
    x = [1e-8, 2e-7, 120.0, 12.0, -1.5e-7, 300.0, 20.0]
    rows = _synthetic_rows(rng, x, 4e-8, f_end=450.0)  # the last windows held at 450 Hz
    est = resonance_sweep(rows, rate=16 / 60, sample=0.01, f_stop=450.0)
    assert not any("before the sweep reaches" in w for w in est.warnings)
    est = resonance_sweep(rows, rate=16 / 60, sample=0.01, f_stop=2000.0)
    assert any("before the sweep reaches f_stop = 2000 Hz" in w for w in est.warnings)


def test_window_grid_is_the_log_sweep_and_holds_at_the_end():
    k, dt = 0.2, 0.01
    g = window_grid(np.array([100.0]), np.array([10]), k, dt)[0]
    np.testing.assert_allclose(g[1:] / g[:-1], math.exp(k * dt), rtol=1e-14)
    assert g.mean() == pytest.approx(100.0, rel=1e-14)
    true = np.minimum(470.0 * np.exp(k * dt * np.arange(1, 11)), 480.0)
    h = window_grid(np.array([true.mean()]), np.array([10]), k, dt, 480.0)[0]
    np.testing.assert_allclose(h, true, rtol=1e-12)
    assert modal(np.array([50.0]), np.array([0.0, 1.0, 50.0, 10.0]), 1)[0] == pytest.approx(-10j)


@pytest.mark.skipif(not os.environ.get("INERTEST_GYROENV_MC"),
                    reason="coverage run: INERTEST_GYROENV_MC=200 (make verify)")
def test_coverage_200_resonance_sweep(tmp_path):
    n = int(os.environ["INERTEST_GYROENV_MC"])
    rig = K.write_rig(tmp_path, "life")
    plan = K.plan_for(rig, "life", CALL)
    zs = []
    for k in range(n):
        rng = np.random.default_rng(80_000 + k)
        t = modes_truth(rng)
        zs.append(_z(K.dry_run(plan, rig, t, seed=80_000 + k), t))
    cov = K.coverage(zs)
    per = {m: float(np.mean([abs(z[m]) <= 2 for z in zs])) for m in zs[0]}
    print(f"vib.gyro_resonance_sweep k=2 coverage over {n} runs x 6 (f_n, Q, gain of two "
          f"modes): {cov:.3f}; per output {per}")
    assert 0.92 <= cov <= 0.98
