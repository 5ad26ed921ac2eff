"""Closed-loop dry runs of accel.supply_sensitivity and emc.accel_helmholtz on the FMU rig
(dividing head, power_supply and helmholtz FMUs, accel_single_axis with an injected truth):
noise-free to ~1e-10, the ratiometric self-check, random truths within 4u, a small seeded
Monte-Carlo set (INERTEST_EMC_MC=200 in `make verify`)."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from tests.rig_sections import (accelerometer, dividing_head, helmholtz, power_supply, rig_text,
                                 site)

RIG = rig_text("emc dry-run rig",
               [site(), dividing_head(), helmholtz(), power_supply(), accelerometer("ak10")],
               {"head": "odg5", "coils": "hc1", "supply": "ps1", "meter": "ak10.u"})
FAST = "dwell: 2 s, settle: 0.1 s, rate: 360 deg/s"
CALLS = {
    "accel.supply_sensitivity": "  cal = accel.supply_sensitivity(head: head, supply: supply, "
                                f"meter: meter, supplies: [14 V, 15 V, 16 V], warmup: 1 s, {FAST})",
    "emc.accel_helmholtz": f"  cal = emc.accel_helmholtz(head: head, coils: coils, meter: meter, "
                           f"field: 1 mT, {FAST})",
}
NAMES = {"accel.supply_sensitivity": ["bias_x", "scale_factor_x", "supply_sens_bias",
                                      "supply_sens_sf", "supply_sens_sf_rel"],
         "emc.accel_helmholtz": [f"mag_sens_{k}_{a}" for k in ("bias", "sf") for a in "xyz"]
         + ["mag_sens_bias_quad"]}
METHOD = """method "emc dry run"
version 1.0.0
purpose "closed-loop dry run"
dut accelerometer {{
  model "AK-10"
  serial required
}}
rig {{
  head : dividing_head(axes: 1, spindle: horizontal)
  coils : helmholtz
  supply : power_supply
  meter : voltmeter
}}
sequence {{
{call}
}}
"""


def truth_of(rng, pid: str, noise: bool = True) -> dict:
    r = rng if rng is not None else np.random.default_rng(17)
    t = {"k1": 0.102 * (1 + r.uniform(-0.02, 0.02)), "K0": r.uniform(-0.5, 0.5),
         "delta_o": r.uniform(-5e-4, 5e-4), "delta_p": r.uniform(-5e-4, 5e-4),
         "allan_N": 4.9e-4 if noise else 0.0, "V_nom": 15.0}
    if pid == "accel.supply_sensitivity":
        t.update(supply_sens_bias=r.uniform(-5e-3, 5e-3), supply_sens_sf_rel=r.uniform(-2e-3, 2e-3))
    else:
        for a in "xyz":
            t[f"mag_sens_bias_{a}"] = r.uniform(-20.0, 20.0)  # m/s^2 per T (~2 mg/mT)
            t[f"mag_sens_sf_{a}"] = r.uniform(-2.0, 2.0)      # 1/T (2e-3 per mT)
        t["mag_sens_bias_quad"] = r.uniform(-5e3, 5e3)
    return t


def expected(t: dict, pid: str) -> dict[str, float]:
    k1, cc = t["k1"], math.cos(t["delta_p"]) * math.cos(t["delta_o"])
    out = {"bias_x": k1 * t["K0"], "scale_factor_x": k1 * cc}
    if t.get("ratiometric"):
        out.update(supply_sens_bias=k1 * t["K0"] / t["V_nom"], supply_sens_sf_rel=1 / t["V_nom"],
                   supply_sens_sf=k1 * cc / t["V_nom"])
    else:
        out.update(supply_sens_bias=t.get("supply_sens_bias", 0.0),
                   supply_sens_sf_rel=t.get("supply_sens_sf_rel", 0.0),
                   supply_sens_sf=k1 * cc * t.get("supply_sens_sf_rel", 0.0))
    for a in "xyz":
        out[f"mag_sens_bias_{a}"] = t.get(f"mag_sens_bias_{a}", 0.0) / cc
        out[f"mag_sens_sf_{a}"] = t.get(f"mag_sens_sf_{a}", 0.0)
    out["mag_sens_bias_quad"] = t.get("mag_sens_bias_quad", 0.0) / cc
    return out


@pytest.fixture(scope="module")
def plans(kit, tmp_path_factory):
    from inertest_dsl.rigfile import load_rig

    p = tmp_path_factory.mktemp("emc_rig") / "rig.toml"
    p.write_text(RIG, encoding="utf-8")
    rig = load_rig(p)
    return rig, {pid: kit.compile_plan(METHOD.format(call=c), rig) for pid, c in CALLS.items()}


@pytest.mark.parametrize("pid", sorted(CALLS))
def test_noise_free_recovers_truth(kit, plans, pid):
    rig, p = plans
    t = truth_of(None, pid, noise=False)
    est = kit.dry_run(p[pid], rig, {"ak10": t}, seed=5).estimates["cal"]
    rel = kit.relative_errors(est, expected(t, pid), None, NAMES[pid])
    assert max(rel.values()) < 1e-9, rel


def test_ratiometric_part(kit, plans):
    """Self-check: a ratiometric part gives s_u0 = u_0/V_nom and s_k,rel = 1/V_nom, and its
    ratiometric errors vanish."""
    rig, p = plans
    t = {**truth_of(None, "accel.supply_sensitivity", noise=False), "ratiometric": True}
    est = kit.dry_run(p["accel.supply_sensitivity"], rig, {"ak10": t}, seed=5).estimates["cal"]
    rel = kit.relative_errors(est, expected(t, "accel.supply_sensitivity"), None,
                              NAMES["accel.supply_sensitivity"])
    assert max(rel.values()) < 1e-9, rel
    assert est.parameters["ratiometric_error_bias"].value < 1e-9
    assert est.parameters["ratiometric_error_sf"].value < 1e-9
    assert "drift" not in est.flags


@pytest.mark.parametrize("pid", sorted(CALLS))
def test_monte_carlo_coverage(kit, plans, pid):
    rig, p = plans
    runs = int(os.environ.get("INERTEST_EMC_MC", "0") or 0)
    cov = kit.Coverage(pid)
    rng = np.random.default_rng(sorted(CALLS).index(pid) + 31)
    for i in range(runs or 3):
        t = truth_of(rng, pid)
        est = kit.dry_run(p[pid], rig, {"ak10": t}, seed=900 + i).estimates["cal"]
        cov.add(kit.z_scores(est, expected(t, pid), NAMES[pid]),
                {n: est.parameters[n].dof for n in NAMES[pid]})
    if runs:
        cov.check()
    else:
        assert cov.zmax < 4.5, cov.summary()
