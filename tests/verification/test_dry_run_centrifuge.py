"""Closed-loop dry runs of the centrifuge procedures (accel.centrifuge_linear, _poly, _overrange).

method text -> check_source -> Executor on FmuRig (centrifuge + accel_single_axis FMUs with an
injected truth) -> estimates vs. the truth: random truths within 4u, a small seeded Monte-Carlo
coverage (INERTEST_CENTRIFUGE_MC=200 in `make verify`), noise-free runs to ~1e-10, the radius
error biasing k_x by dR/R and separated by the static scale factor, the over-range test stopping
at the first anomaly with the arm at rest.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from tests.rig_sections import accelerometer, centrifuge, dividing_head, rig_text, site

G = 9.8107
R = 1.0
RIG = rig_text("centrifuge dry-run rig",
               [site(G), dividing_head(), centrifuge(radius=R),
                accelerometer("ak50", input_range="50 g")],
               {"head": "odg5", "arm": "cf1", "meter": "ak50.u"})
FAST = "settle: 1 s, dwell: 2 s"
CALLS = {
    "accel.centrifuge_linear":
        f"  cal = accel.centrifuge_linear(arm: arm, meter: meter, radius: {R} m, rated: 50 g, "
        f"repeats: 1, {FAST}, radius_u: 1e-3 m)",
    "accel.centrifuge_poly":
        f"  cal = accel.centrifuge_poly(arm: arm, meter: meter, radius: {R} m, rated: 50 g, degree: 3, {FAST})",
    "accel.centrifuge_overrange":
        "  cal = accel.centrifuge_overrange(head: head, arm: arm, meter: meter, radius: "
        f"{R} m, rated: 50 g, {FAST}, static_dwell: 5 s)",
}
NAMES = {"accel.centrifuge_linear": ["offset_with_gravity_x", "scale_factor_x"],
         "accel.centrifuge_poly": ["poly_k0_x", "poly_k1_x", "poly_k2_x", "poly_k3_x",
                                   "nonlin_2_x", "nonlin_3_x"],
         "accel.centrifuge_overrange": ["shift_bias_x", "shift_scale_factor_x"]}
METHOD = """method "centrifuge dry run"
version 1.0.0
purpose "closed-loop dry run"
dut accelerometer {{
  model "AK-50"
  serial required
}}
rig {{
  head : dividing_head(axes: 1, spindle: horizontal)
  arm : centrifuge
  meter : voltmeter
}}
sequence {{
{call}
}}
"""


def truth_of(rng, pid: str, noise: bool = True) -> dict:
    r = rng if rng is not None else np.random.default_rng(11)
    t = {"k1": 0.0102 * (1 + r.uniform(-0.02, 0.02)), "K0": r.uniform(-1, 1),
         "delta_o": r.uniform(-3e-4, 3e-4), "delta_p": r.uniform(-3e-4, 3e-4),
         "allan_N": 2e-3 if noise else 0.0}
    if pid == "accel.centrifuge_poly":
        t.update(K2=r.uniform(1e-6, 4e-6), K3=r.uniform(-8e-9, -2e-9))
    if pid == "accel.centrifuge_overrange":
        t.update(damage_level=1.15 * 50 * 9.80665, damage_shift_bias=r.uniform(0.05, 0.5),
                 damage_shift_sf_rel=r.uniform(-1e-3, 1e-3))
    return t


def expected(t: dict, pid: str) -> dict[str, float]:
    """Closed forms: u = k1 (K0 + e_i.f + K2 a^2 + K3 a^3) with f = (a, 0, g) on the arm."""
    k1, K0, do, dp = t["k1"], t["K0"], t["delta_o"], t["delta_p"]
    kx = k1 * math.cos(dp) * math.cos(do)
    c0 = k1 * (K0 - math.sin(dp) * G)
    K2, K3 = t.get("K2", 0.0), t.get("K3", 0.0)
    return {"offset_with_gravity_x": c0, "scale_factor_x": kx,
            "poly_k0_x": c0, "poly_k1_x": kx, "poly_k2_x": k1 * K2, "poly_k3_x": k1 * K3,
            "nonlin_2_x": k1 * K2 / kx, "nonlin_3_x": k1 * K3 / kx,
            "shift_bias_x": k1 * t.get("damage_shift_bias", 0.0),
            "shift_scale_factor_x": kx * t.get("damage_shift_sf_rel", 0.0)}


@pytest.fixture(scope="module")
def plans(kit, tmp_path_factory):
    from inertest_dsl.rigfile import load_rig

    p = tmp_path_factory.mktemp("cf_rig") / "rig.toml"
    p.write_text(RIG, encoding="utf-8")
    rig = load_rig(p)
    return rig, {pid: kit.compile_plan(METHOD.format(call=c), rig) for pid, c in CALLS.items()}


@pytest.mark.parametrize("pid", sorted(CALLS))
def test_noise_free_recovers_truth(kit, plans, pid):
    rig, p = plans
    t = truth_of(None, pid, noise=False)
    est = kit.dry_run(p[pid], rig, {"ak50": t}, seed=5).estimates["cal"]
    e = expected(t, pid)
    rel = kit.relative_errors(est, e, None, NAMES[pid])
    assert max(rel.values()) < 2e-9, rel


@pytest.mark.parametrize("pid", sorted(CALLS))
def test_monte_carlo_coverage(kit, plans, pid):
    """Small seeded set in CI; INERTEST_CENTRIFUGE_MC=200 for the coverage figure."""
    rig, p = plans
    runs = int(os.environ.get("INERTEST_CENTRIFUGE_MC", "0") or 0)
    cov = kit.Coverage(pid)
    rng = np.random.default_rng(sorted(CALLS).index(pid) + 21)
    for i in range(runs or 6):
        t = truth_of(rng, pid)
        est = kit.dry_run(p[pid], rig, {"ak50": t}, seed=700 + i).estimates["cal"]
        cov.add(kit.z_scores(est, expected(t, pid), NAMES[pid]),
                {n: est.parameters[n].dof for n in NAMES[pid]})
    if runs:
        cov.check()
    else:
        assert cov.zmax < 4.5, cov.summary()


def test_radius_error_biases_kx_and_is_separated(kit, plans, tmp_path):
    """A true radius R + dR: k_x is biased by dR/R (linear, no k_static); the polynomial fit with
    the static scale factor reports R_eff = R + dR and the unbiased K2, K3."""
    from inertest_dsl.rigfile import load_rig
    from rigs.fmu.rig import FmuRig
    from inertest_dsl.api import run_method

    dR = 0.004
    p = tmp_path / "rig.toml"
    p.write_text(RIG.replace('accel = "50 rad/s^2"\n',
                             f'accel = "50 rad/s^2"\n[devices.cf1.parameters]\n'
                             f'par_radius_error = {dR!r}\n'), encoding="utf-8")
    rig = load_rig(p)
    t = truth_of(None, "accel.centrifuge_poly", noise=False)
    e = expected(t, "accel.centrifuge_poly")
    lin = kit.compile_plan(METHOD.format(call=CALLS["accel.centrifuge_linear"]), rig)
    est = kit.dry_run(lin, rig, {"ak50": {**t, "K2": 0.0, "K3": 0.0}}).estimates["cal"]
    assert est.parameters["scale_factor_x"].value / e["scale_factor_x"] == pytest.approx(
        1 + dR / R, rel=1e-9)
    call = CALLS["accel.centrifuge_poly"].replace(
        "degree: 3,", f"degree: 3, k_static: {e['scale_factor_x']!r},")
    poly = kit.compile_plan(METHOD.format(call=call), rig)
    est = kit.dry_run(poly, rig, {"ak50": t}).estimates["cal"]
    P = est.parameters
    assert P["centrifuge_radius_eff"].value == pytest.approx(R + dR, rel=1e-9)
    assert P["radius_error"].value == pytest.approx(dR, rel=1e-6)
    assert P["nonlin_2_x"].value == pytest.approx(e["nonlin_2_x"], rel=1e-8)
    assert P["nonlin_3_x"].value == pytest.approx(e["nonlin_3_x"], rel=1e-7)
    del FmuRig, run_method


def test_overrange_stops_at_the_first_anomaly(kit, plans):
    """Damage at 1.15 x rated: the anomaly is the first step >= 1.15 (1.16), the remaining
    steps are skipped, the arm is stopped before the post-calibration, the bias shift is found."""
    from rigs.fmu.rig import FmuRig
    from inertest_dsl.api import run_method

    rig, p = plans
    t = truth_of(None, "accel.centrifuge_overrange", noise=True)
    fr = FmuRig(rig, truth={"ak50": t}, seed=3)
    try:
        r = run_method(p["accel.centrifuge_overrange"], fr, dut={"serial": "x"}, seed=3)
        assert fr.device("arm").settled()
    finally:
        fr.close()
    assert r.status == "completed", r.fault
    est = r.estimates["cal"]
    P = est.parameters
    rated = 50 * 9.80665
    assert P["first_anomaly_level"].value / rated == pytest.approx(1.16, abs=1e-6)
    assert P["max_level_reached"].value / rated == pytest.approx(1.14, abs=1e-6)
    assert P["aborted"].value == 1.0 and "aborted" in est.flags
    levels = [x.row["level"] for x in r.readings if x.row.get("level", 0) > 0]
    assert max(levels) / rated == pytest.approx(1.16, abs=1e-9)  # nothing recorded after it
    e = expected(t, "accel.centrifuge_overrange")
    z = kit.z_scores(est, e, NAMES["accel.centrifuge_overrange"])
    assert max(z.values()) < 4, z
