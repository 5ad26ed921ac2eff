"""Random-life, resonance-sweep and acoustic gyro estimators on synthetic inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Estimate, ParameterEstimate
from stdlib_procedures.gyro_acoustic import acoustic_gyro_rate_table, pressure
from stdlib_procedures.gyro_resonance import modal as _modes, resonance_sweep
from stdlib_procedures.gyro_vib_life import random_life


def _est(proc, vals, u=1e-8):
    return Estimate(procedure=proc, parameters={
        n: ParameterEstimate(name=n, value=v, u=u, unit="rad/s", dof=None, flags=())
        for n, v in vals.items()})


def test_random_life_flags_only_significant_changes():
    pre = _est("gyro.tf_polar", {"bias": 1e-6, "g_sens_I": 2e-7})
    post = _est("gyro.tf_polar", {"bias": 1.1e-6, "g_sens_I": 2e-7 + 5e-9})
    est = random_life([], inner=[(0, pre), (1, post)])
    d = est.parameters["delta_bias"]
    assert d.value == pytest.approx(1e-7) and d.u == pytest.approx(math.sqrt(2) * 1e-8)
    assert "changed" in d.flags
    assert "changed" not in est.parameters["delta_g_sens_I"].flags
    assert est.extra["changed"] == ["bias"]
    with pytest.raises(ProcedureError, match="pre- and post-calibration"):
        random_life([], inner=[(0, pre)])
    warn = random_life([], inner=[(0, pre), (1, _est("gyro.tf_oa_vertical", {"bias": 1e-6}))])
    assert any("differ" in w for w in warn.warnings)


def test_random_life_not_operating_takes_no_records_and_reports_the_level():
    pre = _est("gyro.tf_polar", {"bias": 1e-6})
    post = _est("gyro.tf_polar", {"bias": 1e-6})
    est = random_life([], operating=False, level=49.0, inner=[(0, pre), (1, post)])
    assert est.parameters["g_rms"].value == 49.0 and "vib_shift" not in est.parameters
    row = dict(state="during", axis="I", level=49.0, i_tm=1e-5, i_tm_u=1e-8, n=100)
    with pytest.raises(ProcedureError, match="operating = false"):
        random_life([row], operating=False, torquer_scale=-0.04, inner=[(0, pre), (1, post)])
    with pytest.raises(ProcedureError, match="must be positive"):
        random_life([], operating=False, level=0.0, inner=[(0, pre), (1, post)])


def test_resonance_sweep_recovers_two_modes():
    f = np.geomspace(5, 2000, 120)
    true = [2e-9, 3e-8, 120.0, 15.0, -1e-8, 700.0, 25.0]
    H = _modes(f, np.array(true), 2)
    rows = [dict(orientation="I", freq=x, level=9.80665, vib_re=(h * 9.80665).real,
                 vib_im=(h * 9.80665).imag) for x, h in zip(f, H)]
    est = resonance_sweep(rows, service_band=[100, 200])
    p = est.parameters
    assert p["resonance_count"].value == 2
    assert p["resonance_f_1"].value == pytest.approx(120.0, rel=1e-8)
    assert p["resonance_q_1"].value == pytest.approx(15.0, rel=1e-8)
    assert p["resonance_f_2"].value == pytest.approx(700.0, rel=1e-8)
    assert p["resonance_q_2"].value == pytest.approx(25.0, rel=1e-8)
    assert p["resonance_gain_1"].value == pytest.approx(3e-8 * 15.0, rel=1e-8)
    assert p["resonance_free_high"].value == pytest.approx(120 * (1 + 2 / 15), rel=1e-8)
    assert any("service band" in w for w in est.warnings)


def _acoustic_rows(c0=1e-9, c1=2e-6, S=1.0, B=3e-6, lat=math.radians(50.45), u=1e-9,
                   sense=1.0):
    E = 7.2921150e-5 * math.sin(lat)
    def y(rate, spl):  # sense -1: the table turns the other way for the same command
        w = sense * rate + E
        return B + S * w + pressure(spl) ** 2 * (c0 + c1 * w)
    Om = math.radians(10)
    spec = [("S1", 0, 0), ("S2", Om, 0), ("S3", Om, 140), ("S4", -Om, 140), ("S4b", -Om, 0)]
    for W in (math.radians(-30), math.radians(30)):
        spec += [("S5", W, 0), ("S5", W, 130), ("S5", W, 140)]
    spec += [("S6", 0, 0)]
    return [dict(step=s, rate=r, spl=L, omega_ind=y(r, L), omega_ind_u=u) for s, r, L in spec]


def test_acoustic_exact_and_reversal_flips_the_odd_part():
    lat = math.radians(50.45)
    est = acoustic_gyro_rate_table(_acoustic_rows(), latitude=lat)
    p = est.parameters
    E = 7.2921150e-5 * math.sin(lat)
    p2 = pressure(140) ** 2
    assert p["scale_factor"].value == pytest.approx(1.0, rel=1e-9)
    assert p["acoustic_c0"].value == pytest.approx(1e-9, rel=1e-7)
    assert p["acoustic_c1"].value == pytest.approx(2e-6, rel=1e-7)
    assert p["acoustic_bias_shift"].value == pytest.approx(p2 * (1e-9 + 2e-6 * E), rel=1e-7)
    assert p["acoustic_sf_change"].value == pytest.approx(p2 * 2e-6, rel=1e-7)
    # a table that counts the rate the other way: the odd part flips, the even part stays
    rows = _acoustic_rows()
    f = acoustic_gyro_rate_table(_acoustic_rows(sense=-1.0), latitude=lat)
    assert f.extra["delta_odd"] == pytest.approx(-est.extra["delta_odd"], rel=1e-9)
    assert f.extra["delta_even"] == pytest.approx(est.extra["delta_even"], rel=1e-9)


def test_acoustic_no_effect_is_not_significant():
    est = acoustic_gyro_rate_table(_acoustic_rows(c0=0.0, c1=0.0), latitude=0.8)
    for n in ("acoustic_c0", "acoustic_c1", "acoustic_bias_shift"):
        p = est.parameters[n]
        assert abs(p.value) <= 2 * p.u


def test_resonance_uncertainty_with_a_noisy_frf():
    f = np.geomspace(20, 400, 60)
    true = [0.0, 3e-8, 120.0, 15.0]
    rng = np.random.default_rng(5)
    H = _modes(f, np.array(true), 1)
    H = H + 2e-9 * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size))
    rows = [dict(orientation="I", freq=x, level=1.0, vib_re=h.real, vib_im=h.imag)
            for x, h in zip(f, H)]
    p = resonance_sweep(rows).parameters
    fn, q = p["resonance_f_1"], p["resonance_q_1"]
    assert 0 < fn.u < 1.0 and abs(fn.value - 120.0) < 4 * fn.u
    assert abs(q.value - 15.0) < 0.1 * 15.0 and abs(q.value - 15.0) < 4 * q.u
