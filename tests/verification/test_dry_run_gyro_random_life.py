"""vib.gyro_random_life with a chosen PSD profile and its non-operating variant
(operating: false), closed loop: gyro.tf_polar before and after, the exposure on
the vertical shaker with the gyro unpowered through its supply (no output, the dose counting),
a dose-triggered passport shift detected with its size, none flagged without it; an unknown
profile name is a located check error. The 200-run false-alarm rate of the 2u significance test
runs under INERTEST_GYROENV_MC (make verify)."""

from __future__ import annotations

import os

import numpy as np
import pytest

import gyroenv_kit as K

OFF = ("vib.gyro_random_life(vib: vib, head: head, servo_table: table, supply: supply, "
       "fgyro: gyro, operating: false, psd: \"transport\", level: 5 g, exposure: 20 s, "
       "spin_up: 1 s, cal_dwell: 5 s, cal_settle: 0.5 s)")
SHIFT = dict(dmg_dose=3000.0, dmg_w0=5e-7, dmg_kI=1.2e-7)


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    return K.write_rig(tmp_path_factory.mktemp("glife"), "life_off")


@pytest.fixture(scope="module")
def plan(rig):
    return K.plan_for(rig, "life_off", OFF)


def test_nonoperating_noise_free_recovers_the_shift_after_an_unpowered_exposure(rig, plan):
    t = K.truth(None, noise=False, **SHIFT)
    p = K.dry_run(plan, rig, t).parameters
    assert p["delta_bias"].value == pytest.approx(5e-7, rel=1e-8)
    assert p["delta_g_sens_I"].value == pytest.approx(1.2e-7, rel=1e-8)
    for n in ("g_sens_O", "g_sens_S", "g2_IS", "g2_SS"):
        assert abs(p[f"delta_{n}"].value) < 1e-9 * abs(t[K.FLOATED[n]]), n
    assert p["g_rms"].value == pytest.approx(5 * 9.80665, rel=1e-12)
    assert "vib_shift" not in p  # no output recorded during an unpowered exposure


def test_nonoperating_noisy_detects_the_shift_and_not_without_the_dose(rig, plan):
    p = K.dry_run(plan, rig, K.truth(np.random.default_rng(4), **SHIFT), seed=4).parameters
    assert "changed" in p["delta_bias"].flags and "changed" in p["delta_g_sens_I"].flags
    assert p["delta_bias"].value == pytest.approx(5e-7, abs=4 * p["delta_bias"].u)
    # the dose of three 20 s exposures at 5 g rms is 1.4e5 (m/s^2)^2 s: a threshold above it
    p = K.dry_run(plan, rig, K.truth(np.random.default_rng(4), **dict(SHIFT, dmg_dose=2e5)),
                  seed=4).parameters
    assert abs(p["delta_bias"].value) < 4 * p["delta_bias"].u


def test_unknown_profile_is_a_located_error(tmp_path):
    rig = K.write_rig(tmp_path, "life_off")
    res = K.check(rig, "life_off", OFF.replace('"transport"', '"road"'))
    assert res.plan is None
    text = res.sink.render()
    assert "E246" in text and "'road'" in text and "known: nav, transport" in text
    assert "^" in text  # a caret under the location


def test_the_variant_is_a_parameter_of_the_one_catalogue_id(tmp_path):
    rig = K.write_rig(tmp_path, "life_off")
    res = K.check(rig, "life_off", OFF.replace("vib.gyro_random_life(",
                                               "vib.gyro_random_life_nonoperating("))
    assert res.plan is None and "gyro_random_life_nonoperating" in res.sink.render()
    res = K.check(rig, "life_off", OFF.replace("operating: false", 'operating: "no"'))
    assert res.plan is None and "operating" in res.sink.render()


@pytest.mark.skipif(not os.environ.get("INERTEST_GYROENV_MC"),
                    reason="coverage run: INERTEST_GYROENV_MC=200 (make verify)")
def test_coverage_200_nonoperating_false_alarms(tmp_path):
    n = int(os.environ["INERTEST_GYROENV_MC"])
    rig = K.write_rig(tmp_path, "life_off")
    plan = K.plan_for(rig, "life_off", OFF)
    flags, hits = [], []
    for k in range(n):
        rng = np.random.default_rng(70_000 + k)
        p = K.dry_run(plan, rig, K.truth(rng), seed=70_000 + k).parameters
        flags += ["changed" in p[f"delta_{m}"].flags for m in K.FLOATED if f"delta_{m}" in p]
    rate = float(np.mean(flags))
    for k in range(max(n // 10, 5)):
        rng = np.random.default_rng(75_000 + k)
        p = K.dry_run(plan, rig, K.truth(rng, **SHIFT), seed=75_000 + k).parameters
        hits.append("changed" in p["delta_bias"].flags)
    print(f"vib.gyro_random_life (operating: false) false-alarm rate at 2 sigma over {n} runs x 9 "
          f"parameters: {rate:.3f}; a 5e-7 rad/s bias shift detected in {np.mean(hits):.3f} of "
          f"{len(hits)} runs")
    assert 0.02 <= rate <= 0.08 and np.mean(hits) >= 0.95
