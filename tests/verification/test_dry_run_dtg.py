"""Closed-loop dry runs of the DTG procedures on a two-axis table: gyro.dtg_polar (20 drift
coefficients: I-N, I-S at 8 angles, scheme II) and gyro.dtg_drift_stability (window means,
chained coefficients); 20-gyros errata C.1 (pairing) and C.2 (sign of the linear terms).

``INERTEST_DTGIMU_MC=200`` runs the coverage Monte Carlo (make verify).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest

from inertest_dsl.rigfile import load_rig
from stdlib_procedures.gyro_dtg import ALL, dtg_polar, fourier, polar_closed_form

RIG = """name = "dtg rig"
[site]
latitude = "50.45 deg"
gravity = "9.8107 m/s^2"
azimuth = "0 deg"
[devices.tt2]
kind = "rate_table"
axes = 2
fmu = "positioner"
settle = "0.1 s"
[devices.tt2.envelope]
angle = ["-1e6 deg", "1e6 deg"]
rate = "360 deg/s"
accel = "3600 deg/s^2"
[devices.dtg1]
kind = "dtg"
fmu = "dtg"
channels = ["rate_x", "rate_z", "i_x", "i_z"]
[devices.dtg1.envelope]
input_range = "10 g"
rate_range = "100 deg/s"
sample_rate = "100 Hz"
[roles]
table = "tt2"
gyro = "dtg1.rate"
"""
METHOD = """method "dtg"
version 1.0.0
dut gyro {
  model "DTG-1"
  serial required
}
rig {
  table : rate_table(axes: 2)
  gyro : channel
}
sequence {
  cal = gyro.dtg_polar(table: table, gyro: gyro, average: 2 s, settle: 0.5 s, rate: 360 deg/s)
  stab = gyro.dtg_drift_stability(table: table, gyro: gyro, window: 2 s, windows: 24,
                                  coefficients: cal)
}
"""
LAT = np.radians(50.45)
G = 9.8107


def _name_to_truth(n: str) -> str:
    m = re.fullmatch(r"bias_([xz])|g_sens_([xz])([xyz])|g2_([xz])_([xyz]{2})", n)
    ch = (m.group(1) or m.group(2) or m.group(4)).upper()
    return f"d{ch}" + ("0" if m.group(1) else (m.group(3) or m.group(5)))


def truth(rng, noise=True):
    t = {}
    for ch in "XZ":
        t[f"d{ch}0"] = rng.uniform(-5e-6, 5e-6)
        for c in ("x", "y", "z"):
            t[f"d{ch}{c}"] = rng.uniform(-5e-7, 5e-7)
        for c in ("xy", "yz", "zx", "xx", "yy"):
            t[f"d{ch}{c}"] = rng.uniform(-5e-9, 5e-9)
        t[f"d{ch}zz"] = -t[f"d{ch}xx"]
    t.update(S_TM_x=0.01, S_TM_z=0.0102, allan_N=2e-6 if noise else 0.0)
    return t


def expected(t):
    return {n: t[_name_to_truth(n)] for n in ALL}


@pytest.fixture(scope="module")
def setup(kit, tmp_path_factory):
    d = tmp_path_factory.mktemp("dtg")
    (d / "rig.toml").write_text(RIG)
    rig = load_rig(d / "rig.toml")
    return rig, kit.compile_plan(METHOD, rig)


def _rows(r, plan, target):
    cid = next(s.id for s in plan.commands() if s.op == "begin_call" and s.target == target)
    return [x.row for x in r.readings if x.call == cid]


def test_noise_free_recovers_the_20_coefficients(kit, setup):
    rig, plan = setup
    t = truth(np.random.default_rng(3), noise=False)
    r = kit.dry_run(plan, rig, {"dtg1": t}, seed=2)
    est = r.estimates["cal"]
    err = {n: abs(est[n].value - v) / max(abs(v), 1e-12) for n, v in expected(t).items()}
    assert max(err.values()) < 1e-8, sorted(err.items(), key=lambda kv: -kv[1])[:3]
    # errata C.1: the closed forms of the polar test (Fourier coefficients) give the same
    # coefficients, with textbook k_z1 -> g_sens_xy (multiplies f_y) and k_y1 -> g_sens_xz
    rows = _rows(r, plan, "cal")
    f = np.array([[row[f"f_{a}"] for a in "xyz"] for row in rows])
    for c, j in enumerate("xz"):
        y = np.array([row[f"rate_{j}"] - row[f"omega_{j}"] for row in rows])
        N = [i for i, row in enumerate(rows) if row["scheme"] == "I-N"]
        S = [i for i, row in enumerate(rows) if row["scheme"] == "I-S"]
        aN = np.arctan2(-f[N, 0], -f[N, 2])   # f_x = -g c sin a, f_z = -g c cos a
        aS = np.arctan2(f[S, 0], -f[S, 2])    # f_x = +g c sin a
        up = next(i for i, row in enumerate(rows) if row["scheme"] == "II-up")
        dn = next(i for i, row in enumerate(rows) if row["scheme"] == "II-down")
        d = polar_closed_form(fourier(aN, y[N]), fourier(aS, y[S]), y[up], y[dn], G, LAT)
        ch = "XZ"[c]
        for term, v in d.items():
            assert v == pytest.approx(t[f"d{ch}{term}"], rel=1e-7, abs=1e-16), (j, term)
        assert d["y"] != pytest.approx(t[f"d{ch}z"], rel=1e-3)  # the pairing matters


def test_sign_of_the_linear_terms(kit, setup):
    """Errata C.2: a gravity-vector projection (g_b = -f) flips the linear terms only."""
    rig, plan = setup
    t = truth(np.random.default_rng(4), noise=False)
    r = kit.dry_run(plan, rig, {"dtg1": t}, seed=2)
    rows = _rows(r, plan, "cal")
    flipped = dtg_polar([{**row, **{f"f_{a}": -row[f"f_{a}"] for a in "xyz"}} for row in rows],
                        gravity=G)
    for n, v in expected(t).items():
        sign = -1 if n.startswith("g_sens") else 1
        assert flipped[n].value == pytest.approx(sign * v, rel=1e-7, abs=1e-16), n


def test_earth_rate_subtracted(kit, setup):
    rig, plan = setup
    t = {k: 0.0 for k in truth(np.random.default_rng(1))}
    t.update(S_TM_x=0.01, S_TM_z=0.0102, allan_N=1e-14)
    r = kit.dry_run(plan, rig, {"dtg1": t}, seed=2)
    rows = _rows(r, plan, "cal")
    ii = [row for row in rows if row["scheme"].startswith("II")]
    # channel z sees -+ Omega_E sin(lat) in scheme II; corrected, the drift is 0
    assert abs(ii[0]["rate_z"]) > 5e-5
    for row in ii:
        assert abs(row["rate_z"] - row["omega_z"]) < 1e-13 and abs(row["rate_x"]) < 1e-13
    est = r.estimates["cal"]
    assert all(abs(p.value) < 4 * p.u for p in est.parameters.values())


def test_noisy_within_4u_and_drift_stability(kit, setup):
    rig, plan = setup
    rng = np.random.default_rng(12)
    t = truth(rng)
    r = kit.dry_run(plan, rig, {"dtg1": t}, seed=8)
    z = kit.z_scores(r.estimates["cal"], expected(t), ALL)
    assert max(z.values()) < 4, z
    st = r.estimates["stab"]
    assert st.extra["g_terms_subtracted"]
    # polar position, g terms subtracted: the window means scatter as N / sqrt(T) about d_j0
    for j in "xz":
        sd = st[f"random_drift_sigma_{j}"]
        assert abs(sd.value - 2e-6 / np.sqrt(2.0)) < 4 * sd.u
        m = st[f"systematic_drift_mean_{j}"]
        assert abs(m.value - t[f"d{j.upper()}0"]) < 4 * m.u


def test_monte_carlo_coverage(kit, setup):
    rig, plan = setup
    runs = int(os.environ.get("INERTEST_DTGIMU_MC", "0"))
    cov = kit.monte_carlo("gyro.dtg_polar", plan, rig,
                          lambda rng: ({"dtg1": (t := truth(rng))}, expected(t)),
                          runs=runs or 5, seed=77, names=ALL)
    if runs:
        cov.check()
    else:
        assert cov.coverage > 0.85 and cov.zmax < 5, cov.summary()


def test_virtual_rig_truth_file_is_consistent():
    import tomllib
    t = tomllib.loads((Path(__file__).resolve().parents[2] / "rigs/truth/dtg_nominal.toml")
                      .read_text())
    for ch in "XZ":
        assert t[f"d{ch}xx"] == -t[f"d{ch}zz"]  # symmetric suspension


def test_tilt_guard_predicts_the_earth_rate_leakage(kit, setup):
    """20-gyros self-check: a tilt eps_1 of H leaks U sin(eps_1) into channel X (and eps_2
    -U cos(eps_1) sin(eps_2) into Z); beyond the drift budget the estimate is flagged."""
    from stdlib_procedures.gyro_dtg import tilt_leakage

    rig, plan = setup
    t = truth(np.random.default_rng(3), noise=False)
    rows = _rows(kit.dry_run(plan, rig, {"dtg1": t}, seed=2), plan, "cal")
    U = 7.2921150e-5
    e1, e2 = 2e-3, -1.5e-3
    leak = tilt_leakage(e1, e2)
    assert leak["x"] == pytest.approx(U * e1, rel=1e-6)
    assert leak["z"] == pytest.approx(-U * e2, rel=1e-5)
    budget = 0.5 * U * e1  # eps_max = e1 / 2: channel X (U e1) and Z (U |e2|) both over
    est = dtg_polar(rows, gravity=G, tilt_1=e1, tilt_2=e2, drift_budget=budget)
    assert "tilt_exceeds_budget" in est.flags
    assert any("tilt limit" in w and "X, Z" in w for w in est.warnings), est.warnings
    assert est.extra["tilt_leakage"]["tilt_max"] == pytest.approx(e1 / 2)
    quiet = dtg_polar(rows, gravity=G, tilt_1=e1, tilt_2=e2, drift_budget=2 * U * e1)
    assert "tilt_exceeds_budget" not in quiet.flags
    for n in ALL:  # the guard reports; it does not change the coefficients
        assert quiet[n].value == est[n].value
    from inertest_dsl.errors import ProcedureError

    with pytest.raises(ProcedureError, match="drift_budget"):
        dtg_polar(rows, gravity=G, drift_budget=0.0)


def test_equal_dwells_pool_their_reading_variances(kit, setup):
    """Weights from each dwell's own 9-dof u favoured the readings whose u came out low and
    under-stated u (91.9 % k=2 coverage over 200 trials): equal dwells pool their variances,
    and the outputs carry the pooled dof."""
    rig, plan = setup
    r = kit.dry_run(plan, rig, {"dtg1": truth(np.random.default_rng(6))}, seed=9)
    rows = _rows(r, plan, "cal")
    rms = {j: float(np.sqrt(np.mean([row[f"rate_{j}_u"] ** 2 for row in rows]))) for j in "xz"}
    flat = dtg_polar([{**row, **{f"rate_{j}_u": rms[j] for j in "xz"}} for row in rows], gravity=G)
    est = dtg_polar(rows, gravity=G)
    for n in ALL:
        assert est[n].u == pytest.approx(flat[n].u, rel=1e-9) and est[n].value == pytest.approx(
            flat[n].value, rel=1e-9, abs=1e-18), n
    assert min(est[n].dof for n in ALL) > 9 * len(rows) / 2  # pooled: ~9 per dwell, summed


# random_drift_sigma is a statistic (chi-distributed, u from itself): not in the k=2 check
STAB = [f"{k}_{j}" for j in "xz" for k in ("systematic_drift", "systematic_drift_mean")]


def _stab_case(rng):
    t = truth(rng)
    e = {}
    for j in "xz":
        e[f"systematic_drift_{j}"] = e[f"systematic_drift_mean_{j}"] = t[f"d{j.upper()}0"]
    return {"dtg1": t}, e


def test_drift_stability_monte_carlo(kit, setup):
    rig, plan = setup
    runs = int(os.environ.get("INERTEST_DTGIMU_MC", "0"))
    cov = kit.monte_carlo("gyro.dtg_drift_stability", plan, rig, _stab_case, target="stab",
                          runs=runs or 5, seed=78, names=STAB)
    if runs:
        cov.check()
    else:
        assert cov.zmax < 5, cov.summary()
