"""Floated-gyro procedures closed loop: truth -> FMU rig (servo table, FG-1) -> estimator.

Noise-free runs hit the injected truth to ~1e-10; noisy runs land within their reported u;
the spec's errata are regressions: the printed (gravity-down) formulas, applied to the very
readings of the run, give the opposite sign, and the corrected closed forms agree with the fit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import floated_kit as FK

SERVO = ["gyro.servo_polar", "gyro.servo_vertical", "gyro.servo_horizontal"]
TF = [("gyro.tf_polar", ""), ("gyro.tf_oa_vertical", ""),
      ("gyro.tf_oa_horizontal", ", bias: {w0} rad/s")]


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    return FK.write_rig(tmp_path_factory.mktemp("fg"))


@pytest.fixture(scope="module")
def runs(rig):
    """One noise-free run of each servo scheme, shared by the tests below."""
    t = FK.truth(None, noise=False)
    return t, {p: FK.dry_run(FK.plan_for(rig, p), rig, t) for p in SERVO}


@pytest.mark.parametrize("proc", SERVO)
def test_servo_noise_free_hits_truth(runs, proc):
    t, rs = runs
    est = rs[proc].estimates["r"]
    for name, p in est.parameters.items():
        if "statistic" in p.flags:
            continue
        assert p.value == pytest.approx(FK.expected(t, name), rel=3e-9), name


@pytest.mark.parametrize("proc,extra", TF)
def test_tf_noise_free_hits_truth(rig, proc, extra):
    t = FK.truth(None, noise=False)
    plan = FK.plan_for(rig, proc, FK.TF_FAST + extra.format(w0=repr(t["w0"])))
    est = FK.dry_run(plan, rig, t).estimates["r"]
    for name, p in est.parameters.items():
        if "statistic" in p.flags:
            continue
        assert p.value == pytest.approx(FK.expected(t, name), rel=1e-9), name


@pytest.mark.parametrize("proc,extra,seed", [("gyro.servo_polar", "", 3),
                                             ("gyro.tf_polar", FK.TF_FAST, 4)])
def test_noisy_runs_within_u(rig, proc, extra, seed):
    t = FK.truth(np.random.default_rng(seed), noise=True)
    est = FK.dry_run(FK.plan_for(rig, proc, extra), rig, t, seed=seed).estimates["r"]
    z = {n: (p.value - FK.expected(t, n)) / p.u for n, p in est.parameters.items()
         if "statistic" not in p.flags}
    assert max(abs(v) for v in z.values()) < 4.0, z
    assert sum(abs(v) < 2.0 for v in z.values()) >= len(z) - 2, z


# ------------------------------------------------------------------ errata (20-gyros Part C)
def test_servo_polar_printed_linear_formulas_have_the_opposite_sign(runs):
    """Errata 2 (eqs 3.35, 3.36, 3.38): gravity-down projection flips kI, kO, kS."""
    t, rs = runs
    r = rs["gyro.servo_polar"]
    est = r.estimates["r"]
    C = {k: np.array(v["C"]) for k, v in est.extra["fourier"].items()}
    lat, g = math.radians(50.45), 9.8107
    s, c = math.sin(lat), math.cos(lat)
    printed = {"g_sens_I": (C["S"][0] - C["N"][0]) / (2 * g * s),
               "g_sens_O": -(C["N"][1] + C["S"][1]) / (2 * g * c),
               "g_sens_S": (C["S"][2] - C["N"][2]) / (2 * g * c)}
    closed = est.extra["closed_form"]
    for n, v in printed.items():
        assert v == pytest.approx(-FK.expected(t, n), rel=2e-3)  # the harmonic-mean effect
        assert closed[n] == pytest.approx(FK.expected(t, n), rel=2e-3)
        assert closed[n] == pytest.approx(est.parameters[n].value, rel=2e-3)
    # the quadratic terms do not depend on the convention
    for n in ("g2_OS", "g2_SS", "g2_IO", "g2_IS"):
        assert closed[n] == pytest.approx(FK.expected(t, n), rel=5e-3), n


def test_servo_horizontal_eq_3_55_signs(runs):
    """Errata 2 and 4: eq. 3.55 prints kO = -C1/g, kS = +C2/g (gravity-down); spec: +C1/g, -C2/g."""
    t, rs = runs
    est = rs["gyro.servo_horizontal"].estimates["r"]
    C = next(iter(est.extra["fourier"].values()))["C"]
    g = 9.8107
    assert -C[1] / g == pytest.approx(-FK.expected(t, "g_sens_O"), rel=1e-3)
    assert C[2] / g == pytest.approx(-FK.expected(t, "g_sens_S"), rel=1e-3)
    assert est.extra["closed_form"]["g_sens_O"] == pytest.approx(FK.expected(t, "g_sens_O"),
                                                                 rel=1e-3)


def test_servo_vertical_eq_3_49_sign_and_confounding(runs):
    """Eq. 3.49's printed sign gives -kI; the scheme names w0 + g²·kII as its combination."""
    t, rs = runs
    est = rs["gyro.servo_vertical"].estimates["r"]
    m = est.extra["mean_drift"]
    g = 9.8107
    assert (m["down"] - m["up"]) / (2 * g) == pytest.approx(-FK.expected(t, "g_sens_I"), rel=1e-3)
    assert est.extra["confounded"] == ["w0 + g²·kII"]


def test_tf_polar_eq_3_66_3_67_and_linear_signs(rig):
    """Errata 2 and 3: the duplicated printed kIO formula is not kOS (eq. 3.69 is), and the
    printed linear forms (3.64, 3.65, 3.68) flip sign."""
    t = FK.truth(None, noise=False)
    est = FK.dry_run(FK.plan_for(rig, "gyro.tf_polar", FK.TF_FAST), rig, t).estimates["r"]
    C = {k: np.array(v) for k, v in est.extra["fourier"].items()}
    lat, g = math.radians(50.45), 9.8107
    s, c, s2 = math.sin(lat), math.cos(lat), math.sin(2 * lat)
    N, S = C["N"], C["S"]
    assert (N[1] + S[1]) / (g * g * s2) == pytest.approx(FK.expected(t, "g2_IO"), rel=1e-9)
    assert (S[2] - N[2]) / (g * g * s2) == pytest.approx(FK.expected(t, "g2_OS"), rel=1e-9)
    assert (N[1] + S[1]) / (g * g * s2) != pytest.approx(FK.expected(t, "g2_OS"), rel=0.1)
    assert (S[0] - N[0]) / (2 * g * s) == pytest.approx(-FK.expected(t, "g_sens_O"), rel=1e-9)
    assert (S[1] - N[1]) / (2 * g * c) == pytest.approx(-FK.expected(t, "g_sens_I"), rel=1e-9)
    for n, v in est.extra["closed_form"].items():
        assert v == pytest.approx(FK.expected(t, n), rel=1e-9), n


def test_specific_force_sign_reaches_the_gyro(rig):
    """§0.4: the rig feeds specific force (OA up reads +g): the OA-up dwell shows w0 + kO g."""
    t = FK.truth(None, noise=False, w0=0.0, kO=1e-7)
    est = FK.dry_run(FK.plan_for(rig, "gyro.tf_oa_vertical", FK.TF_FAST), rig, t).estimates["r"]
    drift = est.extra["drift"]  # down, up
    assert drift[1] == pytest.approx(+1e-7 * 9.8107, rel=1e-9)
    assert drift[0] == pytest.approx(-1e-7 * 9.8107, rel=1e-9)


def test_tf_oa_horizontal_wrong_w0_shifts_kSS(rig):
    t = FK.truth(None, noise=False)
    dw = 0.1 * FK.D
    plan = FK.plan_for(rig, "gyro.tf_oa_horizontal",
                       FK.TF_FAST + f", bias: {t['w0'] + dw!r} rad/s")
    est = FK.dry_run(plan, rig, t).estimates["r"]
    assert est.parameters["g2_SS"].value == pytest.approx(t["kSS"] - dw / 9.8107 ** 2, rel=1e-9)
    assert est.parameters["g_sens_S"].value == pytest.approx(t["kS"], rel=1e-9)
