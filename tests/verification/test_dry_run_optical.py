"""Closed-loop dry runs of the optical-gyro procedures on the FMU rig (FOG and RLG on a table).

gyro.optical_scale_factor and gyro.optical_bias on the FOG, gyro.rlg_lockin on the RLG: truth
file -> optical_gyro FMU -> run -> estimator -> truth within the reported u; noise-free runs hit
truth to ~1e-10; small seeded Monte-Carlo sets here, >= 200 trials with INERTEST_OPTICAL_MC.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

import optical_kit as ok

MC = int(os.environ.get("INERTEST_OPTICAL_MC", "8"))
SF_CALL = ("cal = gyro.optical_scale_factor(table: table, gyro: gyro, rates: [1 deg/s, "
           "10 deg/s, 100 deg/s], turns: [1, 1, 2], steps: 3, settle: 0.5 s)")
SF_NAMES = ["scale_factor", "scale_factor_error", "bias", "scale_factor_pos", "scale_factor_neg",
            "scale_factor_asymmetry"]
LOCK_CALL = "cal = gyro.rlg_lockin(table: table, gyro: gyro, dwell: 10 s, settle: 0.5 s)"
LOCK_NAMES = ["Omega_L", "band_centre", "h_ratio"]
BIAS_CALL = ("cal = gyro.optical_bias(table: table, gyro: gyro, runs: 3, segments: 4, "
             "segment: 30 s, warmup: 1 s, off_time: 1 s{extra})")


@pytest.fixture(scope="module")
def fog(kit, tmp_path_factory):
    rig = ok.write_rig(tmp_path_factory.mktemp("fog"), "fog")
    return rig, kit.compile_plan(ok.method(SF_CALL), rig)


@pytest.fixture(scope="module")
def rlg(kit, tmp_path_factory):
    rig = ok.write_rig(tmp_path_factory.mktemp("rlg"), "rlg")
    return rig, kit.compile_plan(ok.method(LOCK_CALL), rig)


def _sf_case(rng, noise=True):
    t = ok.fog_truth(rng, noise)
    return {"fog1": t}, ok.expected(t, *SF_NAMES)


@pytest.mark.parametrize("asym", [0.0, 2.5e-5])
def test_scale_factor_noise_free_hits_truth(kit, fog, asym):
    """The line fit is exact without asymmetry; the asymmetric fit is exact with it."""
    rig, plan = fog
    t = ok.fog_truth(np.random.default_rng(2), noise=False, asym=asym)
    truth, exp = {"fog1": t}, ok.expected(t, *SF_NAMES)
    est = kit.dry_run(plan, rig, truth).estimates["cal"]
    names = SF_NAMES[:3] if asym == 0 else SF_NAMES[3:]
    for n in names:
        err = abs(est[n].value - exp[n])
        scale = 1e-6 if n == "bias" else max(abs(exp[n]), 1e-4)  # bias: relative to 1e-6 rad/s
        assert err / scale < 1e-9, (n, est[n].value, exp[n])
    assert est["input_rate_range"].value == pytest.approx(100 * ok.DEG, rel=1e-4)  # |input|
    assert "range_not_extended" in est.flags


def test_scale_factor_within_u_and_earth_rate_term(kit, fog):
    rig, plan = fog
    truth, exp = _sf_case(np.random.default_rng(5))
    r = kit.dry_run(plan, rig, truth, seed=3)
    est = r.estimates["cal"]
    z = kit.z_scores(est, exp, SF_NAMES)
    assert max(z.values()) < 4, z
    # leaving out the Earth-rate term shifts the intercept by S U sin(lat), not the slope, and
    # biases the per-step S_j of the low rates by U sin(lat) / rate
    from stdlib_procedures.gyro_optical import optical_scale_factor

    rows = [x.row for x in r.readings]
    lat = math.radians(ok.LAT_DEG)
    no = optical_scale_factor(rows, latitude=lat, earth_rate=False)
    e = ok.OMEGA_E * math.sin(lat)
    # (exactly so for the line; the bias and S come from the asymmetric fit, whose intercept
    # takes S+ e or S- e by branch: the shift is e to within the asymmetry)
    asym = truth["fog1"]["asym"]
    assert no["bias"].value - est["bias"].value == pytest.approx(e, rel=abs(asym) + 1e-6)
    assert no["scale_factor"].value == pytest.approx(est["scale_factor"].value,
                                                     rel=abs(asym) * e + 1e-12)
    s_with = est.extra["steps"][0]["S_j"]
    s_without = no.extra["steps"][0]["S_j"]
    assert s_without / s_with - 1 == pytest.approx(e / ok.DEG, rel=1e-3)
    assert "earth_rate_omitted" in no.flags


def test_scale_factor_range_extension(kit, tmp_path):
    rig = ok.write_rig(tmp_path, "fog")
    call = ("cal = gyro.optical_scale_factor(table: table, gyro: gyro, rates: [10 deg/s, "
            "100 deg/s, 300 deg/s, 400 deg/s, 450 deg/s, 480 deg/s], turns: [1, 1, 1, 1, 1, 1], "
            "steps: 6, rated: 300 deg/s, settle: 0.5 s)")
    plan = kit.compile_plan(ok.method(call), rig)
    t = ok.fog_truth(None, rate_range=440 * ok.DEG)
    est = kit.dry_run(plan, rig, {"fog1": t}).estimates["cal"]
    assert est["input_rate_range"].value == pytest.approx(400 * ok.DEG, rel=1e-4)  # 440 in (400, 450]


def test_scale_factor_monte_carlo(kit, fog):
    rig, plan = fog
    cov = kit.monte_carlo("gyro.optical_scale_factor", plan, rig, _sf_case, runs=MC, seed=11,
                          names=SF_NAMES)
    if MC >= 200:
        cov.check()
    else:
        assert cov.zmax < 4.5, cov.summary()


def _lock_case(rng, noise=True):
    t = ok.rlg_truth(rng, noise)
    return {"rlg1": t}, ok.expected(t, *LOCK_NAMES)


def test_lockin_recovers_truth(kit, rlg):
    rig, plan = rlg
    truth, exp = _lock_case(None)
    est = kit.dry_run(plan, rig, truth, seed=4).estimates["cal"]
    z = kit.z_scores(est, exp, LOCK_NAMES)
    assert max(z.values()) < 4, (z, {n: est[n].value for n in LOCK_NAMES}, exp)
    t = truth["rlg1"]
    s = 1 + t["eps_S"]
    for sgn, nm in ((1, "pos"), (-1, "neg")):
        edge = -t["omega0"] + sgn * t["Omega_L"] / s
        for kind in ("lock_edge", "unlock_edge"):
            p = est[f"{kind}_{nm}"]
            assert abs(p.value - edge) <= math.sqrt(3) * p.u * 1.0001, (kind, nm, p, edge)
    assert not est.flags


def test_lockin_noise_free_within_quantisation(kit, rlg):
    rig, plan = rlg
    truth, exp = _lock_case(None, noise=False)
    est = kit.dry_run(plan, rig, truth, seed=4).estimates["cal"]
    for n in LOCK_NAMES:
        assert abs(est[n].value - exp[n]) < 4 * est[n].u, (n, est[n], exp[n])
    assert est["Omega_L"].u / exp["Omega_L"] < 1e-3


def test_lockin_dither_removes_the_band(kit, rlg):
    rig, _plan = rlg
    plan = kit.compile_plan(ok.method("cal = gyro.rlg_lockin(table: table, gyro: gyro, fine: 8, "
                                      "fine_step: 0.01 deg/s, dwell: 2 s, settle: 0.2 s)"), rig)
    truth, _ = _lock_case(None)
    truth["rlg1"]["dither"] = True
    est = kit.dry_run(plan, rig, truth, seed=4).estimates["cal"]
    assert "no_lockin_observable" in est.flags


def test_lockin_monte_carlo(kit, rlg):
    rig, plan = rlg
    cov = kit.monte_carlo("gyro.rlg_lockin", plan, rig, _lock_case, runs=MC if MC >= 200 else 2,
                          seed=21, names=LOCK_NAMES)
    if MC >= 200:
        cov.check()
    else:
        assert cov.zmax < 4.5, cov.summary()


# ------------------------------------------------------------------ bias
@pytest.fixture(scope="module")
def bias(kit, tmp_path_factory):
    rig = ok.write_rig(tmp_path_factory.mktemp("bias"), "fog")
    return rig, {k: kit.compile_plan(ok.method(BIAS_CALL.format(extra=x)), rig)
                 for k, x in (("up", ""), ("two", ", two_position: true"))}


def test_bias_noise_free_earth_rate_corrected(kit, bias):
    rig, plans = bias
    t = ok.fog_truth(None, noise=False)
    r = kit.dry_run(plans["up"], rig, {"fog1": t})
    est = r.estimates["cal"]
    from stdlib_procedures.gyro_optical import optical_bias

    rows = [x.row for x in r.readings]
    lat = math.radians(ok.LAT_DEG)
    exact = optical_bias(rows, latitude=lat, scale_factor=1 + t["eps_S"])
    assert abs(exact["bias"].value - t["omega0"]) < 1e-10 * 1e-6
    # without the scale factor the raw mean's SF error leaks eps_S (U sin lat + w0)
    e = ok.OMEGA_E * math.sin(lat)
    assert est["bias"].value == pytest.approx(t["omega0"] + t["eps_S"] * (e + t["omega0"]),
                                              rel=1e-9)
    assert est["earth_rate_term"].value == pytest.approx(e, rel=1e-15)
    assert any("mostly Earth rate" in w for w in est.warnings)


def test_bias_within_u_and_two_position(kit, bias):
    rig, plans = bias
    t = ok.fog_truth(None, omega0=0.3 * ok.DEG_H)
    est = kit.dry_run(plans["two"], rig, {"fog1": t}, seed=7).estimates["cal"]
    b = t["omega0"] + t["eps_S"] * t["omega0"]
    # IA-down runs flip the Earth-rate sign: the corrected biases of both senses agree
    runs = est.extra["runs"]
    assert {r["ia"] for r in runs} == {"up", "down"}
    assert abs(est["bias"].value - b - t["eps_S"] * ok.OMEGA_E * math.sin(
        math.radians(ok.LAT_DEG)) * (2 / 4)) < 4 * est["bias"].u
    assert abs(est["bias_two_position"].value - b) < 4 * est["bias_two_position"].u
    e = ok.OMEGA_E * math.sin(math.radians(ok.LAT_DEG)) * (1 + t["eps_S"])
    assert abs(est["earth_rate_vertical_est"].value - e) < 4 * est["earth_rate_vertical_est"].u
    assert "latitude_check_failed" not in est.flags
    assert est["in_run_stability"].value > 0 and est["bias_sd"].value > 0


def test_bias_refuses_without_latitude(kit):
    from inertest_dsl.errors import ProcedureError
    from stdlib_procedures.gyro_optical import optical_bias

    rows = [{"omega_out": 5.6e-5, "omega_out_u": 1e-7, "run": 1, "n": 100}]
    with pytest.raises(ProcedureError, match="latitude"):
        optical_bias(rows)


# ------------------------------------------------------------------ RLG test list
def test_rlg_test_list_links_resolve(kit, tmp_path):
    rig = ok.write_rig(tmp_path, "rlg")
    call = ("cal = gyro.rlg_test_list(table: table, gyro: gyro, sf_rates: [1 deg/s, 10 deg/s, "
            "100 deg/s, 480 deg/s], sf_turns: [1, 1, 1, 1], sf_steps: 4, rated: 100 deg/s, "
            "fine: 8, lockin_dwell: 2 s, bias_runs: 2, bias_segments: 2, bias_segment: 10 s, "
            "warmup: 1 s, off_time: 1 s, settle: 0.2 s, required: [7, 9, 10])")
    plan = kit.compile_plan(ok.method(call), rig)
    t = ok.rlg_truth(None, rate_range=450 * ok.DEG)
    r = kit.dry_run(plan, rig, {"rlg1": t})
    est = r.estimates["cal"]
    items = {row["item"]: row for row in est.extra["checklist"]}
    assert len(items) == 15
    inner = r.estimates["item"]
    for row in items.values():
        for link in row["links"]:  # every link names a record of this run
            assert inner[link["index"]].procedure == link["procedure"]
    assert [items[k]["status"] for k in (7, 9, 10)] == ["done"] * 3
    assert items[11]["status"] == items[12]["status"] == "partial"  # noise.gyro_allan absent
    assert all(items[k]["status"] == "no_procedure" for k in (1, 2, 3, 4, 5, 6, 8, 13, 14, 15))
    assert est.extra["verdict"] == "pass" and est["overall_pass"].value == 1.0
    assert est["items_done"].value == 3


def test_rlg_test_list_never_marks_without_a_record():
    from inertest_dsl.estimates import Estimate
    from stdlib_procedures._result import param
    from stdlib_procedures.gyro_rlg import rlg_test_list

    sf = Estimate("gyro.optical_scale_factor", {"scale_factor": param("scale_factor", -1.0, 1e-6)},
                  flags=("range_not_extended",))
    est = rlg_test_list([(9, sf)])
    items = {row["item"]: row for row in est.extra["checklist"]}
    assert items[7]["status"] == "failed" and est.extra["verdict"] == "fail"
    assert items[11]["status"] == items[12]["status"] == "not_done"
    assert items[10]["status"] == "partial"  # no range extension in that record
    assert rlg_test_list([]).extra["verdict"] == "incomplete"


# ------------------------------------------------------------------ SF uncertainty rules
def _sf_rows(asym: float, n: int, rng: np.random.Generator, u: float = 5e-7):
    rows = []
    for r in (1.0, -1.0, 10.0, -10.0, 100.0, -100.0):
        w = r * ok.DEG + ok.OMEGA_E * math.sin(math.radians(ok.LAT_DEG))
        s = (1 + 1e-4) * (1 + 0.5 * asym * np.sign(w))
        rows.append({"omega_out": s * w + u * rng.standard_normal(), "omega_out_u": u,
                     "omega_x": 0.0, "omega_y": 0.0, "omega_z": w, "n": n, "rate": r * ok.DEG})
    return rows


def test_scale_factor_u_not_inflated_by_asymmetry():
    """The symmetric outputs come from the asymmetric fit: an asymmetry far above the noise
    leaves their u at the readings' level (the line's sigma-hat held the misfit: 98.5 %
    coverage over 200 trials), and S stays (S+ + S-)/2."""
    from stdlib_procedures.gyro_optical import optical_scale_factor

    u = {}
    for a in (0.0, 3e-5):
        est = optical_scale_factor(_sf_rows(a, 3600, np.random.default_rng(3)))
        u[a] = est["scale_factor"].u
        mean = 0.5 * (est["scale_factor_pos"].value + est["scale_factor_neg"].value)
        assert est["scale_factor"].value == pytest.approx(mean, rel=1e-14)
    assert u[3e-5] == pytest.approx(u[0.0], rel=1e-6)
    assert u[0.0] < 1e-6  # reading level (5e-7 / ~1 rad/s), not the asymmetry (~1.5e-5)


def test_scale_factor_dof_from_the_readings_batch_means():
    """Absolute weights from each step's batch-means u: short steps (10 batches, 9 dof) give
    the outputs a finite Welch-Satterthwaite dof, long ones (50 batches) a larger one."""
    from stdlib_procedures.gyro_optical import optical_scale_factor

    short = optical_scale_factor(_sf_rows(0.0, 72, np.random.default_rng(4)))
    long_ = optical_scale_factor(_sf_rows(0.0, 36000, np.random.default_rng(4)))
    for n in ("scale_factor_pos", "scale_factor_neg", "scale_factor"):
        assert 9 <= short[n].dof < 49 <= long_[n].dof, (n, short[n].dof, long_[n].dof)
    assert short.extra["weighting"] == "absolute"
    rel = optical_scale_factor(_sf_rows(0.0, 72, np.random.default_rng(4)), weights="relative")
    assert rel["scale_factor_pos"].dof == 3
