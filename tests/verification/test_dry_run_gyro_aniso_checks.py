"""Closed loop of the anisoelastic schemes' two checks: gyro.tf_polar, then
vib.gyro_aniso_horizontal_I at two vibration frequencies with the tf_polar result chained as
``static``, on the FMU rig (two-axis table, slip-table shaker, floated gyro with kII = -kSS, the
symmetric bearing tf_polar assumes).

Noise-free: the static intercepts equal the tf_polar prediction (difference ~1e-20 rad/s) and the
slopes do not depend on the frequency. Noisy: the differences within their k = 2 u; the 200-run
figures (coverage of the differences, false-alarm rates of both checks) under
INERTEST_GYROENV_MC (make verify).
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import gyroenv_kit as K
from inertest_dsl.api import run_method
from inertest_dsl.check import check_source
from inertest_dsl.source import SourceText

SEQ = ("  s = gyro.tf_polar(servo_table: table, fgyro: gyro, dwell: 2 s, settle: 0.5 s)\n"
       "  r = vib.gyro_aniso_horizontal_I(vib: vib, servo_table: table, fgyro: gyro, "
       "angles: [0 deg, 60 deg, 120 deg, 180 deg, 240 deg, 300 deg], freqs: [50 Hz, 80 Hz], "
       "dwell: 2 s, settle: 0.5 s, static: s)\n")


def _plan(rig):
    src = ('method "aniso checks"\nversion 1.0.0\npurpose "closed loop"\n'
           'dut gyro { model "FG-1" serial required }\n'
           f"rig {{\n{K.VIB_SETUPS['horizontal'][2]}}}\nsequence {{\n{SEQ}}}\n")
    res = check_source(SourceText("aniso_checks.itm", src), rig)
    assert res.plan is not None, res.sink.render()
    return res.plan


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    rig = K.write_rig(tmp_path_factory.mktemp("gachk"), "horizontal")
    return rig, _plan(rig)


def _truth(rng, noise=True):
    t = K.truth(rng, noise=noise)
    t["kII"] = -t["kSS"]
    return t


def _run(rig, plan, t, seed=1):
    from rigs.fmu.rig import FmuRig

    fr = FmuRig(rig, truth={"fg1": dict(t)}, seed=seed)
    try:
        r = run_method(plan, fr, dut={"serial": "FG-1"}, keep_raw=False, seed=seed)
    finally:
        fr.close()
    assert r.status == "completed", r.fault
    assert not r.estimate_errors, r.estimate_errors
    return r.estimates["r"]


def _z(est) -> dict[str, float]:
    return {f"d{j}": est.parameters[f"static_diff_{j}"].value / est.parameters[f"static_diff_{j}"].u
            for j in range(5)}


def test_noise_free_intercepts_match_tf_polar_and_slopes_do_not_depend_on_frequency(setup):
    rig, plan = setup
    t = _truth(None, noise=False)
    est = _run(rig, plan, t)
    for j in range(5):
        assert abs(est.parameters[f"static_diff_{j}"].value) < 1e-16, j
    assert est.extra["static_check"]["against"] == "gyro.tf_polar"
    ft = est.extra["frequency_test"]
    assert ft["frequencies_hz"] == [50.0, 80.0] and ft["p_value"] > 0.99
    assert est.parameters["g2_IS"].value == pytest.approx(t["kIS"], rel=1e-8)
    assert not {"static_inconsistent", "frequency_dependent"} & set(est.flags)


def test_noisy_differences_within_their_uncertainty(setup):
    rig, plan = setup
    zs = [_z(_run(rig, plan, _truth(np.random.default_rng(910 + k)), seed=910 + k))
          for k in range(2)]
    assert max(abs(v) for z in zs for v in z.values()) < 4.5, zs


@pytest.mark.skipif(not os.environ.get("INERTEST_GYROENV_MC"),
                    reason="coverage run: INERTEST_GYROENV_MC=200 (make verify)")
def test_coverage_200_aniso_static_and_frequency_checks(tmp_path):
    n = int(os.environ["INERTEST_GYROENV_MC"])
    rig = K.write_rig(tmp_path, "horizontal")
    plan = _plan(rig)
    zs, st, fd = [], [], []
    for k in range(n):
        est = _run(rig, plan, _truth(np.random.default_rng(90_000 + k)), seed=90_000 + k)
        zs.append(_z(est))
        st.append("static_inconsistent" in est.flags)
        fd.append("frequency_dependent" in est.flags)
    cov = K.coverage(zs)
    print(f"vib.gyro_aniso_horizontal_I + gyro.tf_polar: k=2 coverage of the 5 static "
          f"differences over {n} runs: {cov:.3f}; false alarms at alpha = 0.05: static check "
          f"{np.mean(st):.3f}, frequency check {np.mean(fd):.3f}")
    assert 0.92 <= cov <= 0.98
    assert np.mean(st) <= 0.09 and np.mean(fd) <= 0.09
