"""Closed-loop dry runs of the shaker and acoustic procedures (10-accelerometers 3E).

truth -> accel_single_axis FMU driven by the shaker / acoustic FMUs -> run -> estimator: the
frequency-response fit recovers f0, xi, K and tau_d (noise-free to 1e-9, noisy within its u,
a seeded Monte Carlo for k = 2 coverage: INERTEST_VIB_MC runs, 12 in the suite, 200 in
``make verify``); rectification separates K2 and K3 by IA up / IA down; the vibropendulous
test recovers K_ip, K2 and K_pp; stability, strength (damage threshold) and acoustics.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from inertest_dsl.check import check_source
from inertest_dsl.source import SourceText

from stdlib_procedures._resonance_fit import half_power_q, peak_freq
from tests.verification import vib_kit as V

MC_RUNS = int(os.environ.get("INERTEST_VIB_MC", "12"))
FREQS = ("[50 Hz, 100 Hz, 200 Hz, 300 Hz, 400 Hz, 500 Hz, 600 Hz, 700 Hz, 800 Hz, 900 Hz, "
         "1000 Hz, 1200 Hz, 1500 Hz, 2000 Hz]")
FRF = (f"  cal = dyn.accel_frequency_response(vib: vib, head: head, meter: meter, freqs: {FREQS}, "
       f"settle: 0.3 s, dwell: 0.5 s)")
FRF_NAMES = ["dyn_scale_factor_x", "natural_freq_x", "damping_ratio_x", "delay_x"]


def compile_plan(text: str, rig):
    res = check_source(SourceText("vib.itm", text), rig)
    errors = [d for d in res.sink.items if d.severity == "error"]
    assert not errors and res.plan is not None, res.sink.render()
    return res.plan


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    from rigs.fmu.build import build_all

    build_all()
    return V.write_rig(tmp_path_factory.mktemp("vib_rig"))


@pytest.fixture(scope="module")
def frf_plan(rig):
    return compile_plan(V.method(["head", "vib", "meter"], FRF), rig)


def frf_expected(t):
    a = t["av20"]
    return {"dyn_scale_factor_x": a["k1"], "natural_freq_x": a["f0"], "damping_ratio_x": a["xi"],
            "delay_x": a["delay"]}


def test_frequency_response_noise_free(rig, frf_plan):
    t = V.truth(None, noise=False)
    est = V.run(frf_plan, rig, t).estimates["cal"]
    rel = V.rel(est, frf_expected(t))
    assert max(rel.values()) < 1e-9, rel
    # the figures follow the model: peak 1/(2 xi sqrt(1 - xi^2)), phase 90 deg at f0
    xi = 0.3
    assert est.parameters["peak_gain_db_x"].value == pytest.approx(
        20 * math.log10(1 / (2 * xi * math.sqrt(1 - xi * xi))), rel=1e-9)
    assert est.parameters["freq_phase90_x"].value == pytest.approx(800.0, rel=1e-9)
    assert "peak_exceeds_3dB" in est.flags  # xi < 0.38268
    table = est.extra["freq_response"]
    assert len(table) == 14 and table[0]["phase_lag_deg"] == pytest.approx(
        math.degrees(math.atan2(2 * xi * 50 / 800, 1 - (50 / 800) ** 2)) + 360 * 50 * 2e-5, rel=1e-6)


def test_frequency_response_flags(rig, frf_plan):
    est = V.run(frf_plan, rig, V.truth(None, noise=False, xi=0.5)).estimates["cal"]
    assert "peak_exceeds_3dB" not in est.flags
    low = compile_plan(V.method(["head", "vib", "meter"], FRF.replace(
        FREQS, "[25 Hz, 50 Hz, 100 Hz, 150 Hz, 200 Hz, 300 Hz]")), rig)
    est = V.run(low, rig, V.truth(None, noise=False, f0=1500.0, xi=0.5)).estimates["cal"]
    assert "resonance_not_reached" in est.flags and "corr_f0_xi" in est.extra


def test_frequency_response_coverage(kit, rig, frf_plan):
    cov = kit.Coverage("dyn.accel_frequency_response")
    rng = np.random.default_rng(11)
    for i in range(MC_RUNS):
        t = V.truth(rng)
        est = V.run(frf_plan, rig, t, seed=500 + i).estimates["cal"]
        e = frf_expected(t)
        cov.add(V.z(est, e), {n: est.parameters[n].dof for n in e})
        assert max(V.z(est, e).values()) < 5, (i, V.z(est, e))
    if MC_RUNS >= 200:
        cov.check()


# --------------------------------------------------------------------------- rectification

RECT = ("  cal = vib.accel_rectification(vib: vib, head: head, meter: meter, "
        "levels: [5 g, 10 g, 20 g], static_dwell: 2 s, vib_dwell: 4 s, settle: 0.3 s)")


@pytest.fixture(scope="module")
def rect_plan(rig):
    return compile_plan(V.method(["head", "vib", "meter"], RECT), rig)


def test_rectification_separates_k2_and_k3(rig, rect_plan):
    K2, K3 = 2.0e-6, 1.0e-8
    t = V.truth(None, noise=False, K2=K2, K3=K3)
    est = V.run(rect_plan, rig, t).estimates["cal"]
    # k1 from the up/down statics carries k1 (1 + K3 g^2): the closed form of the estimator
    k1e = V.K1 * (1 + K3 * V.G_SITE ** 2)
    exp = {"nonlin_2_x": K2 * V.K1 / k1e, "nonlin_3_x": K3 * V.K1 / k1e,
           "vib_rect_coeff_x": K2 * V.K1 / k1e}
    assert max(V.rel(est, exp).values()) < 1e-9, V.rel(est, exp)
    # with noise: within the reported uncertainty
    t = V.truth(None, noise=True, K2=K2, K3=K3)
    est = V.run(rect_plan, rig, t, seed=3).estimates["cal"]
    assert max(V.z(est, {"nonlin_2_x": K2, "nonlin_3_x": K3}).values()) < 4


def test_rectification_coverage(kit, rig, rect_plan):
    cov = kit.Coverage("vib.accel_rectification")
    rng = np.random.default_rng(12)
    for i in range(max(MC_RUNS // 2, 4)):
        K2, K3 = rng.uniform(-5e-6, 5e-6), rng.uniform(-2e-8, 2e-8)
        t = V.truth(rng, K2=K2, K3=K3, f0=2000.0)
        est = V.run(rect_plan, rig, t, seed=700 + i).estimates["cal"]
        e = {"nonlin_2_x": K2, "nonlin_3_x": K3}
        cov.add(V.z(est, e))
        assert max(V.z(est, e).values()) < 5
    if MC_RUNS >= 200:
        cov.check()


# --------------------------------------------------------------------------- vibropendulous

def test_vibropendulous_recovers_kip_k2_kpp(rig):
    call = ("  cal = vib.accel_vibropendulous(vib: slip, table: table, meter: meter, "
            f"scale_factor: {V.K1!r} V/(m/s^2), levels: [5 g, 10 g], static_dwell: 2 s, "
            "vib_dwell: 4 s, settle: 0.3 s)")
    plan = compile_plan(V.method(["table", "slip", "meter"], call), rig)
    K2, Kip, Kpp = 2.0e-6, 3.0e-6, 1.0e-6
    est = V.run(plan, rig, V.truth(None, noise=False, K2=K2, K_ip=Kip, K_pp=Kpp)).estimates["cal"]
    exp = {"vibropendulous_in_x": Kip, "nonlin_2_x": K2, "cross_square_pp_x": Kpp,
           "nonlin_2_plus_cross_square_pp_x": K2 + Kpp, "vibropendulous_x": V.K1 * Kip}
    assert max(V.rel(est, exp).values()) < 1e-9, V.rel(est, exp)
    est = V.run(plan, rig, V.truth(None, K2=K2, K_ip=Kip, K_pp=Kpp), seed=4).estimates["cal"]
    assert max(V.z(est, {k: exp[k] for k in ("vibropendulous_in_x", "nonlin_2_x",
                                              "cross_square_pp_x")}).values()) < 4


def test_vibropendulous_sign_follows_the_declared_pa(rig):
    """The same part declared with PA reversed (OA = IA x PA kept): K_ip changes sign (§1.5)."""
    call = ("  cal = vib.accel_vibropendulous(vib: slip, table: table, meter: meter, "
            f"scale_factor: {V.K1!r} V/(m/s^2), levels: [10 g], static_dwell: 1 s, "
            "vib_dwell: 2 s, settle: 0.3 s)")
    plan = compile_plan(V.method(["table", "slip", "meter"], call), rig)
    t = V.truth(None, noise=False, K_ip=3e-6, pa_b_y=-1.0, oa_b_z=-1.0)
    est = V.run(plan, rig, t).estimates["cal"]
    # the model's K_ip multiplies a_i a_p on the declared axes: the body-y projection flips
    assert est.parameters["vibropendulous_in_x"].value == pytest.approx(-3e-6, rel=1e-9)


# --------------------------------------------------------------------------- stability, strength

def test_stability_mean_shift_and_ac_amplitude(rig):
    call = (f"  cal = vib.accel_stability(vib: vib, head: head, meter: meter, freq: 200 Hz, "
            f"level: 10 g, duration: 4 s, scale_factor: {V.K1!r} V/(m/s^2), natural_freq: 800 Hz, "
            "damping_ratio: 0.3, baseline: 2 s, settle: 0.3 s)")
    plan = compile_plan(V.method(["head", "vib", "meter"], call), rig)
    K2, A = 2e-6, 10 * 9.80665
    est = V.run(plan, rig, V.truth(None, noise=False, K2=K2, delay=0.0)).estimates["cal"]
    assert est.parameters["vib_mean_shift_x"].value == pytest.approx(V.K1 * K2 * A * A / 2, rel=1e-9)
    # sensed amplitude k1 A mu (1 + 2 K2 g): the incremental gain at the +1 g operating point
    assert est.parameters["vib_ac_ratio_x"].value == pytest.approx(1 + 2 * K2 * V.G_SITE, rel=1e-9)
    assert "not_significant" in est.parameters["vib_post_shift_x"].flags


@pytest.mark.parametrize("damaged", [True, False])
def test_strength_detects_damage(rig, damaged):
    call = ("  cal = vib.accel_strength(vib: vib, head: head, meter: meter, freq: 200 Hz, "
            "level: 30 g, duration: 2 s, dwell: 4 s, settle: 0.3 s)")
    plan = compile_plan(V.method(["head", "vib", "meter"], call), rig)
    lvl = 20 * 9.80665 if damaged else 40 * 9.80665
    t = V.truth(None, damage_level=lvl, damage_shift_bias=0.01, damage_shift_sf_rel=1e-3)
    est = V.run(plan, rig, t, seed=6).estimates["cal"]
    sb, sk = est.parameters["shift_bias_x"], est.parameters["shift_scale_factor_x"]
    if damaged:
        assert "not_significant" not in sb.flags and "not_significant" not in sk.flags
        assert abs(sb.value - V.K1 * 0.01) < 4 * sb.u
        assert abs(sk.value - V.K1 * 1e-3) < 4 * sk.u
    else:
        assert "not_significant" in sb.flags and "not_significant" in sk.flags


# --------------------------------------------------------------------------- acoustics

def test_acoustic_prediction_and_measurement(rig):
    call = (f"  cal = vib.accel_acoustic(horn: horn, head: head, meter: meter, "
            f"levels: [140 dB_SPL], reversed_level: 140 dB_SPL, scale_factor: {V.K1!r} V/(m/s^2), "
            "natural_freq: 800 Hz, damping_ratio: 0.3, dwell: 3 s, settle: 0.3 s)")
    plan = compile_plan(V.method(["head", "horn", "meter"], call), rig)
    t = V.truth(None, acoustic_area=4e-4, acoustic_mass=0.05)
    est = V.run(plan, rig, t, seed=7).estimates["cal"]
    # n0 from the control microphone's level (recorded with the DUT), a little under the
    # command while the source's level still lags it
    L = est.extra["spl_level"]
    assert est.extra["spl_used"] == "measured" and 139.5 < L < 140.0
    n0 = 4e-4 * 2e-5 * 10 ** (L / 20) / 0.05
    assert est.parameters["acoustic_equiv_accel"].value == pytest.approx(n0, rel=1e-12)
    # the rms of a 64-line synthesis of the pink band through mu(f/f0): within 15 %
    assert est.parameters["acoustic_ratio_x"].value == pytest.approx(1.0, abs=0.15)
    assert "not_significant" in est.parameters["acoustic_mean_shift_x"].flags
    assert est.extra["spl_log"]


# --------------------------------------------------------------------------- resonance search

def test_resonance_search_finds_dut_and_fixture(tmp_path):
    """DUT f0 = 800 Hz, xi = 0.05 (Q = 10) on a fixture at 1500 Hz, Q = 20, noise-free: both
    found (the spec's recipe: 1 % and 10 %); the DUT's f_r and Q from the local fits to the
    sweep model's accuracy, and each sweep direction alone unbiased (the window averaging and
    the chirp lag modelled: the lag alone was +-3e-4 relative, up and down)."""
    rig = V.write_rig(tmp_path, par_fix_fn=1500.0, par_fix_q=20.0)
    call = ("  cal = vib.accel_resonance_search(vib: vib, head: head, meter: meter, "
            "f_start: 500 Hz, f_stop: 2000 Hz, rate: 2 oct/min, window: 0.5 s, windows: 130)")
    plan = compile_plan(V.method(["head", "vib", "meter"], call), rig)
    est = V.run(plan, rig, V.truth(None, noise=False, xi=0.05)).estimates["cal"]
    f1, f2 = est.parameters["resonance_freq_1"].value, est.parameters["resonance_freq_2"].value
    assert f2 == pytest.approx(1500.0, rel=0.01)
    assert "fixture_resonance_in_band" in est.flags
    assert f1 == pytest.approx(peak_freq(800.0, 0.05), rel=1e-5)
    assert est.parameters["resonance_q_1"].value == pytest.approx(half_power_q(800.0, 0.05),
                                                                  rel=5e-4)
    up, down = est.extra["peak_fits"][0]
    for fit in (up, down):
        assert fit["f0"] == pytest.approx(800.0, rel=1e-5)
        assert fit["xi"] == pytest.approx(0.05, rel=5e-4)
    assert "up_down_mismatch" not in est.flags
    # the gains: the fitted stationary peak over |H| at the reference frequency, against the
    # model's DUT x fixture transmissibility (the peak finder's parabola read 0.04 dB low)
    def T(f):
        z, r = f / 800.0, f / 1500.0
        return abs(1 / (1 - z * z + 0.1j * z) * (1 + 1j * r / 20) / (1 - r * r + 1j * r / 20))

    f_ref = est.extra["gain_reference_hz"]
    for k, lo, hi in ((1, 700.0, 900.0), (2, 1300.0, 1700.0)):
        g = 20 * math.log10(T(np.linspace(lo, hi, 200001)).max() / T(f_ref))
        assert est.parameters[f"resonance_gain_db_{k}"].value == pytest.approx(g, abs=2e-3)
    # both sweeps hold at their end frequency (the shaker's controller does): the down sweep's
    # lowest window is at f_start, not below it
    t = est.extra["transmissibility"]
    assert min(r["f"] for r in t["down"]) == pytest.approx(500.0, rel=1e-9)
    assert max(r["f"] for r in t["up"]) == pytest.approx(2000.0, rel=1e-9)


# --------------------------------------------------------------------------- errata (Part 4)

def test_errata_acoustic_level_formula():
    """§2.5.4: P = P_min 10^(L/20) used as the amplitude (not the printed equation number's
    formula); the sqrt(2) peak factor only as an explicit option."""
    from stdlib_procedures.accel_vibration import equiv_accel

    assert equiv_accel(140.0, 4e-4, 0.05) == pytest.approx(4e-4 * 200.0 / 0.05, rel=1e-15)
    assert equiv_accel(140.0, 4e-4, 0.05, peak_factor=True) == pytest.approx(
        math.sqrt(2) * 1.6, rel=1e-15)


def test_errata_overdamped_roots_in_the_fit(rig, frf_plan):
    """§2.3 eq. 2.50, xi > 1: sqrt(xi^2 - 1), not sqrt(1 - xi^2): an over-damped part fits."""
    t = V.truth(None, noise=False, xi=1.5, f0=600.0)
    est = V.run(frf_plan, rig, t).estimates["cal"]
    assert est.parameters["damping_ratio_x"].value == pytest.approx(1.5, rel=1e-9)
    assert est.parameters["peak_gain_db_x"].value == 0.0  # no peak above xi = 1/sqrt(2)


def test_resonance_search_broad_peak_and_mismatch(tmp_path):
    """The AV-20's own peak (xi = 0.3, Q = 1.33) under a fixture at 2.5 kHz: the local fit's
    span is capped at +-50 % of f_r (over +-1.5 bandwidths, i.e. the whole band, f_r read 22 u
    low); a down sweep read 2 % off flags up_down_mismatch, the sweeps as run do not."""
    from stdlib_procedures.accel_dynamic import resonance_search

    rig = V.write_rig(tmp_path, par_fix_fn=2500.0, par_fix_q=20.0)
    call = ("  cal = vib.accel_resonance_search(vib: vib, head: head, meter: meter, "
            "f_start: 25 Hz, f_stop: 2000 Hz, rate: 2 oct/min, window: 0.5 s, windows: 380, "
            "expected_q: 20)")
    plan = compile_plan(V.method(["head", "vib", "meter"], call), rig)
    r = V.run(plan, rig, V.truth(None, noise=False, xi=0.3))
    est = r.estimates["cal"]
    assert est.parameters["resonance_freq_1"].value == pytest.approx(peak_freq(800.0, 0.3),
                                                                     rel=2e-4)
    assert est.parameters["resonance_q_1"].value == pytest.approx(half_power_q(800.0, 0.3),
                                                                  rel=3e-3)
    assert "up_down_mismatch" not in est.flags
    rows = [dict(x.row) for x in r.readings if "u_dre" in x.row]
    for row in rows:
        if row["direction"] == "down":
            row["u_freq"] *= 1.02
    assert "up_down_mismatch" in resonance_search(rows).flags


def test_resonance_search_sweep_advice(tmp_path):
    """inertest check warns (W282, at the call) when the sweep is too fast for a peak of the
    expected Q, the windows too short for the lowest frequency or too few for the sweep; the
    procedure's defaults draw none."""
    rig = V.write_rig(tmp_path)
    base = "  cal = vib.accel_resonance_search(vib: vib, head: head, meter: meter{})"
    quiet = check_source(SourceText("vib.itm", V.method(["head", "vib", "meter"],
                                                        base.format(""))), rig)
    assert not [d for d in quiet.sink.items if d.code == "W282"], quiet.sink.render()
    fast = check_source(SourceText("vib.itm", V.method(["head", "vib", "meter"], base.format(
        ", f_start: 20 Hz, rate: 8 oct/min, window: 0.4 s, windows: 100, expected_q: 80"))), rig)
    w = [d for d in fast.sink.items if d.code == "W282"]
    text = " ".join(d.message for d in w)
    assert len(w) == 4 and fast.plan is not None, fast.sink.render()
    assert "2.71 cycles" in text and "8 cycles at 20 Hz" in text and "not recorded" in text
    assert {(d.span.line, d.span.column) for d in w} == {(17, 9)}
