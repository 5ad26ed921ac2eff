"""Monte Carlo verification of the stdlib estimators (conventions §11, §13 item 9).

Per estimator: seeded runs with white noise on the channel means (noise-free readings from an
independent kinematics model, then N(0, sigma) added; ``<ch>_u`` = sigma). The suite runs a small
set (``CI_RUNS``) checked by the verification kit's ``Coverage.check_small`` plus the 4u rule
below; ``INERTEST_SYNTH_MC=200`` (make verify) runs 200 with the checks below, over every model
parameter of every run:

* |error| < 4u. Allowance: the number of exceedances may not exceed the 0.1 % Poisson quantile of
  the number of runs expected to contain one (union bound over the run's parameters, normal for
  absolute weights, Student t with the reported dof otherwise); parameters of one run are
  strongly correlated (bias_x, bias_in_x), so runs, not parameters, are counted. The allowance
  is 1 or 2 runs for every case here.
* pooled k = 2 coverage within 95 +- 3 %.
"""

import os

import numpy as np
import pytest

from inertest_dsl.estimates import Estimate, estimator

MC_RUNS = int(os.environ.get("INERTEST_SYNTH_MC", "0") or 0)  # 200 in make verify
# the suite's sets: enough that a u off by sqrt(2) either way, or a 1u bias, fails check_small
# (the tumble's three outputs are two: bias_in_x follows bias_x)
CI_RUNS = {"accel.tumble_2pos": 80}
G = 9.80123
OM = 7.2921150e-5
LAT = np.radians(48.1)
from tests.synthetic_geometry import EX, EY, EZ, N, U, triad
from tests.synthetic_geometry import rodrigues as rod


def fb(C):
    return C.T @ np.array([0, 0, G])


SZ = triad(EY, EZ, U, N)
SY = triad(EZ, EY, U, N)
MOUNT = {"A": (triad(EX, EZ, N, U), EX), "B": (triad(EY, EZ, N, U), EY), "C": (triad(EZ, EY, N, U), EZ)}


# --------------------------------------------------------------------------- cases

def case_tumble():
    u0, k = 0.012, 0.5
    rows = [{"angle": np.radians(a), "u": u0 + k * fb(SZ @ rod(EZ, np.radians(a)))[0]} for a in (270, 90)]
    return rows, {"u": 2e-6}, {"bias_x": u0, "scale_factor_x": k, "bias_in_x": u0 / k}, {"gravity": G}


def case_6pos():
    u0, k, ky, kz = 0.012, 0.5, 4e-4, -3e-4
    plan = [(SZ, EZ, 270), (SZ, EZ, 90), (SZ, EZ, 180), (SZ, EZ, 0), (SY, EY, 180), (SY, EY, 0)]
    rows = []
    for i, (C0, ax, a) in enumerate(plan, 1):
        f = fb(C0 @ rod(ax, np.radians(a)))
        rows.append({"position": i, "u": u0 + k * f[0] + ky * f[1] + kz * f[2]})
    t = {"bias_x": u0, "scale_factor_x": k, "cross_coupling_xy": ky, "cross_coupling_xz": kz,
         "misalignment_xz": ky / k, "misalignment_xy": -kz / k,
         **{f"bias_pair_mean_{a}": u0 for a in "xyz"}}
    return rows, {"u": 2e-6}, t, {"gravity": G}


def case_seq():
    u0, kx, ky, kxy, a0 = 0.012, 0.5, 6e-4, 3e-3, np.radians(0.2)
    rows = []
    for a in np.radians(np.arange(0, 360, 5.0)):
        f = fb(SZ @ rod(EZ, a + a0))
        rows.append({"angle": a, "u": u0 + kx * f[0] + ky * f[1] + kxy * f[0] * f[1]})
    t = {"bias_x": u0, "scale_factor_x": kx, "cross_coupling_xy": ky, "vibropendulous_x": kxy,
         "head_zero_error": a0, "scale_factor_rot": np.hypot(kx, ky), "fourier_C0": u0,
         "fourier_C1": G * (kx * np.cos(a0) - ky * np.sin(a0)),
         "fourier_C2": G * (kx * np.sin(a0) + ky * np.cos(a0)),
         "fourier_C3": G**2 / 2 * kxy * np.cos(2 * a0), "fourier_C4": G**2 / 2 * kxy * np.sin(2 * a0)}
    return rows, {"u": 1e-4}, t, {"gravity": G}


def _imu_truth(seed):
    rng = np.random.default_rng(seed)
    B = rng.uniform(-0.05, 0.05, 3)
    K = np.diag([0.1, 0.12, 0.09]) + rng.uniform(-1e-4, 1e-4, (3, 3))
    M = rng.uniform(-2e-5, 2e-5, (3, 3))
    return B, K, M


def _k_truth(B, K, prefix=""):
    t = {f"bias_{j}": B[i] for i, j in enumerate("xyz")}
    for i, j in enumerate("xyz"):
        for k, m in enumerate("xyz"):
            t[f"scale_factor_{j}" if j == m else f"cross_coupling_{j}{m}"] = K[i, k]
    t.update(misalignment_xz=K[0, 1] / K[0, 0], misalignment_xy=-K[0, 2] / K[0, 0],
             misalignment_yz=-K[1, 0] / K[1, 1], misalignment_yx=K[1, 2] / K[1, 1],
             misalignment_zy=K[2, 0] / K[2, 2], misalignment_zx=-K[2, 1] / K[2, 2])
    return t


POS11 = [("A", 0), ("A", 90), ("A", 180), ("A", 270), ("B", 0), ("B", 90), ("B", 180), ("B", 270),
         ("A", 45), ("B", 45), ("C", 45)]


def _imu_rows(pos, B, K, M):
    rows = []
    for m, a in pos:
        C0, ax = MOUNT[m]
        f = fb(C0 @ rod(ax, np.radians(a)))
        Ua = B + K @ f + M @ np.array([f[0] * f[1], f[1] * f[2], f[2] * f[0]])
        rows.append({"mounting": m, "angle": np.radians(a), **{f"accel_{j}": Ua[i] for i, j in enumerate("xyz")}})
    return rows


def case_8pos():
    B, K, M = _imu_truth(1)
    rows = _imu_rows(POS11[:8], B, K, 0 * M)
    return rows, {f"accel_{j}": 2e-6 for j in "xyz"}, _k_truth(B, K), {"gravity": G}


def case_11pos():
    B, K, M = _imu_truth(2)
    t = _k_truth(B, K)
    t.update({f"cross_product_{j}_{p}": M[i, k] for i, j in enumerate("xyz") for k, p in enumerate(("xy", "yz", "zx"))})
    return _imu_rows(POS11, B, K, M), {f"accel_{j}": 2e-6 for j in "xyz"}, t, {"gravity": G}


def case_gyro():
    rng = np.random.default_rng(3)
    S = np.diag([1.0, 1.2, 0.8]) + rng.uniform(-2e-3, 2e-3, (3, 3))
    Bw = rng.uniform(-1e-3, 1e-3, 3)
    ref = {"x": triad(EX, EY, U, N), "y": triad(EY, EZ, U, N), "z": triad(EZ, EX, U, N)}
    rows = []
    for ax in "xyz":
        for r in (-1.0, -0.3, 0.3, 1.0):
            ts = np.arange(16) * 2 * np.pi / abs(r) / 16
            w = np.mean([(rod(U, r * t) @ ref[ax]).T @ (OM * np.array([0, np.cos(LAT), np.sin(LAT)]) + r * U)
                         for t in ts], axis=0)
            Ug = Bw + S @ w
            rows.append({"axis": ax, "rate": r, **{f"gyro_{j}": Ug[i] for i, j in enumerate("xyz")}})
    t = _k_truth(Bw, S)
    t.update({f"bias_series_{m}_{j}": Bw[i] for m in "xyz" for i, j in enumerate("xyz")})
    return rows, {f"gyro_{j}": 1e-4 for j in "xyz"}, t, {"latitude": LAT}


def _thermal_case(pid, temps, bias, sf, truth):
    """Inner accel.tumble_2pos at each temperature (noisy readings), then the thermal estimator."""
    inner = estimator("accel.tumble_2pos").func

    def rows_at(T):
        return [{"angle": np.radians(a), "u": bias(T) + sf(T) * fb(SZ @ rod(EZ, np.radians(a)))[0]}
                for a in (270, 90)]

    clean = [rows_at(T) for T in temps]

    def run(rng):
        pts = []
        for i, (T, rows) in enumerate(zip(temps, clean)):
            noisy = [dict(r, u=r["u"] + rng.normal(0, 2e-5), u_u=2e-5) for r in rows]
            e = inner(noisy, gravity=G)
            pts.append(((T, i), Estimate(e.procedure, e.parameters, extra={"T_dut": T})))
        return estimator(pid).func(pts, T_u=0.0)

    return run, truth


TH = 298.15


def case_thermal_linear():
    a, b = 2e-4, 3e-5
    return _thermal_case("thermal.accel_linear", [TH, TH + 40, TH], lambda T: 0.01 + a * (T - TH),
                         lambda T: 0.5 + b * (T - TH),
                         {"bias_x": 0.01, "scale_factor_x": 0.5, "bias_tempco_x": a,
                          "scale_factor_tempco_x": b, "scale_factor_tempco_rel_x": b / 0.5})


def case_thermal_piecewise():
    a1, a2, b1, b2 = 1e-4, 3e-4, -6e-5, 8e-5
    h = lambda T, s1, s2: s1 * min(T - TH, 0) + s2 * max(T - TH, 0)  # noqa: E731
    return _thermal_case("thermal.accel_piecewise", [TH, TH - 40, TH, TH + 50, TH],
                         lambda T: 0.01 + h(T, a1, a2), lambda T: 0.5 * (1 + h(T, b1, b2)),
                         {"bias_x": 0.01, "scale_factor_x": 0.5, "bias_tempco_below_x": a1,
                          "bias_tempco_above_x": a2, "scale_factor_tempco_rel_below_x": b1,
                          "scale_factor_tempco_rel_above_x": b2})


def case_thermal_cubic():
    c = [0.01, 1e-4, -2e-6, 3e-8]
    d = [0.5, 2e-5, 1e-7, -2e-9]
    temps = list(TH + np.array([-60, -35, -10, 15, 40, 65.0]))
    return _thermal_case("thermal.accel_cubic", temps, lambda T: np.polyval(c[::-1], T - TH),
                         lambda T: np.polyval(d[::-1], T - TH),
                         {**{f"tempco_poly_bias_x_{k}": c[k] for k in range(4)},
                          **{f"tempco_poly_scale_factor_x_{k}": d[k] for k in range(4)}})


READINGS = {"accel.tumble_2pos": case_tumble, "accel.cross_coupling_6pos": case_6pos,
            "accel.sequential_rotations": case_seq, "imu.accel_triad_8pos": case_8pos,
            "imu.pendulous_triad_11pos": case_11pos, "imu.gyro_triad_rates": case_gyro}
DERIVED = {"thermal.accel_linear": case_thermal_linear, "thermal.accel_piecewise": case_thermal_piecewise,
           "thermal.accel_cubic": case_thermal_cubic}


def _check(pid, estimates, truth, kit):
    cov, skipped = kit.Coverage(pid), 0
    for e in estimates:
        z_run, dof = {}, {}
        for nm, tv in truth.items():
            if nm not in e.parameters and "bias_depends_on_mounting" in e.flags and nm.startswith("bias_"):
                skipped += 1          # the consistency test withholds the common bias (p = 0.01)
                continue
            p = e[nm]
            assert p.u > 0, (pid, nm)
            z_run[nm], dof[nm] = abs(p.value - tv) / p.u, p.dof
        cov.add(z_run, dof)
    assert skipped <= 0.05 * len(estimates) * len(truth)
    if not MC_RUNS:
        cov.check_small()
    else:
        # runs with any |error| >= 4u: at most the union bound's count (Poisson 0.1 % tail)
        cov.check_tails(pid)
        assert 0.92 <= cov.coverage <= 0.98, (pid, cov.coverage)
    return cov.coverage


@pytest.mark.parametrize("pid", sorted(READINGS))
def test_monte_carlo_readings(kit, pid):
    rows, noise, truth, kw = READINGS[pid]()
    func = estimator(pid).func
    rng = np.random.default_rng(sorted(READINGS).index(pid) + 100)
    ests = []
    for _ in range(MC_RUNS or CI_RUNS.get(pid, 40)):
        noisy = []
        for r in rows:
            r2 = dict(r)
            for ch, s in noise.items():
                r2[ch] = r[ch] + rng.normal(0, s)
                r2[ch + "_u"] = s
            noisy.append(r2)
        ests.append(func(noisy, **kw))
    assert set(ests[0].parameters) <= set(estimator(pid).outputs)
    _check(pid, ests, truth, kit)


@pytest.mark.parametrize("pid", sorted(DERIVED))
def test_monte_carlo_thermal(kit, pid):
    run, truth = DERIVED[pid]()
    rng = np.random.default_rng(sorted(DERIVED).index(pid) + 200)
    ests = [run(rng) for _ in range(MC_RUNS or CI_RUNS.get(pid, 40))]
    assert set(ests[0].parameters) <= set(estimator(pid).outputs)
    _check(pid, ests, truth, kit)
