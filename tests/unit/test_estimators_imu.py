"""imu.general_lsq, imu.accel_triad_8pos, imu.pendulous_triad_11pos, imu.gyro_triad_rates.

Synthetic readings come from an independent kinematics model: the mountings of 30-imu §2.1 as
TRIAD orientations (conventions §5.4), head rotations as body-fixed Rodrigues rotations, rate
runs as level-fixed rotations about Up sampled over one whole revolution (conventions §5.5, §7).
"""

import numpy as np
import pytest

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import estimator
from stdlib_procedures import stats

G = 9.8062
OM = 7.2921150e-5
LAT = np.radians(48.1)
from tests.synthetic_geometry import EX, EY, EZ, N, U, rodrigues, triad




MOUNT = {"A": (triad(EX, EZ, N, U), EX), "B": (triad(EY, EZ, N, U), EY), "C": (triad(EZ, EY, N, U), EZ)}
POS11 = [("A", 0), ("A", 90), ("A", 180), ("A", 270), ("B", 0), ("B", 90), ("B", 180), ("B", 270),
         ("A", 45), ("B", 45), ("C", 45)]


def orientation(m, deg):
    C0, ax = MOUNT[m]
    return C0 @ rodrigues(ax, np.radians(deg))


def truth(seed=0, N_sq=False):
    rng = np.random.default_rng(seed)
    B = rng.uniform(-0.05, 0.05, 3)
    K = np.diag([0.1, 0.12, 0.09]) + rng.uniform(-1e-4, 1e-4, (3, 3))
    M = rng.uniform(-2e-5, 2e-5, (3, 3))
    Nm = rng.uniform(-2e-5, 2e-5, (3, 3)) if N_sq else np.zeros((3, 3))
    Nm[0, 2] = Nm[1, 0] = Nm[2, 1] = 0.0          # structural zeros
    return B, K, M, Nm


def accel_rows(positions, B, K, M, Nm, u=1e-6):
    rows = []
    for m, a in positions:
        f = orientation(m, a).T @ np.array([0, 0, G])
        q = np.array([f[0] * f[1], f[1] * f[2], f[2] * f[0]])
        Ua = B + K @ f + M @ q + Nm @ f**2
        rows.append({"mounting": m, "angle": np.radians(a), **{f"accel_{j}": Ua[i] for i, j in enumerate("xyz")},
                     **{f"accel_{j}_u": u for j in "xyz"}})
    return rows


def K_of(e):
    return np.array([[e[f"scale_factor_{j}" if j == m else f"cross_coupling_{j}{m}"].value for m in "xyz"]
                     for j in "xyz"])


def closed_8(rows, printed=False):
    Uu = np.array([[r[f"accel_{j}"] for j in "xyz"] for r in rows[:8]]).T   # 3 x 8
    U1, U2, U3, U4, U5, U6, U7, U8 = Uu.T
    Bh = Uu.mean(axis=1)
    Kh = np.column_stack([(U8 - U6) / (2 * G), (U2 - U4) / (2 * G), (U1 + U5 - U3 - U7) / (4 * G)])
    return Bh, (-Kh if printed else Kh)


# --------------------------------------------------------------------------- 8 positions

def test_8pos_recovers_truth_and_equals_closed_form():
    B, K, M, Nm = truth(1)
    rows = accel_rows(POS11[:8], B, K, M, Nm)
    e = estimator("imu.accel_triad_8pos").func(rows, gravity=G)
    assert np.allclose(K_of(e), K, rtol=1e-9, atol=0)
    assert np.allclose([e[f"bias_{j}"].value for j in "xyz"], B, rtol=1e-9, atol=0)
    Bh, Kh = closed_8(rows)
    assert np.allclose(K_of(e), Kh, rtol=1e-12, atol=1e-15)
    assert np.allclose([e[f"bias_{j}"].value for j in "xyz"], Bh, rtol=1e-12)
    assert e["misalignment_xz"].value == pytest.approx(K[0, 1] / K[0, 0], rel=1e-9)
    assert e["misalignment_zx"].value == pytest.approx(-K[2, 1] / K[2, 2], rel=1e-9)
    # noise propagation for the nominal plan
    assert e["bias_x"].u == pytest.approx(1e-6 / np.sqrt(8), rel=1e-6)
    assert e["scale_factor_x"].u == pytest.approx(1e-6 / (np.sqrt(2) * G), rel=1e-6)
    assert e["cross_coupling_yz"].u == pytest.approx(1e-6 / (2 * G), rel=1e-6)
    assert e.residuals.shape == (8, 3)


def test_8pos_printed_eq_4_10_returns_minus_K():
    B, K, M, Nm = truth(2)
    _, Kp = closed_8(accel_rows(POS11[:8], B, K, M, Nm), printed=True)
    assert np.allclose(Kp, -K, rtol=1e-9)


def test_8pos_single_mounting_is_rejected_and_design_names_it():
    B, K, M, Nm = truth(3)
    rows = accel_rows(POS11[:4], B, K, M, Nm)
    with pytest.raises(ProcedureError, match="scale_factor_x"):
        estimator("imu.accel_triad_8pos").func(rows, gravity=G)
    A, names = estimator("imu.accel_triad_8pos").design(rows, gravity=G)
    unobs = stats.observability(A, names)["unobservable"]
    assert set(unobs) == {"scale_factor_x", "cross_coupling_yx", "cross_coupling_zx"}


def test_8pos_with_f_columns_and_closure_drift():
    B, K, M, Nm = truth(4)
    rows = accel_rows(POS11[:8] + [("B", 0)], B, K, M, Nm)
    for r in rows:
        f = orientation(r["mounting"], np.degrees(r["angle"])).T @ np.array([0, 0, G])
        r.update(f_x=f[0], f_y=f[1], f_z=f[2])
    rows[-1]["accel_x"] += 1e-5
    e = estimator("imu.accel_triad_8pos").func(rows, gravity=G)
    assert "drift" in e.flags
    assert any(r["kind"] == "repeatability" for r in e.extra["repeats"])


# --------------------------------------------------------------------------- 11 positions

def closed_11(rows, printed=None):
    Bh, Kh = closed_8(rows)
    U9, U10, U11 = (np.array([rows[p][f"accel_{j}"] for j in "xyz"]) for p in (8, 9, 10))
    s = c = np.sqrt(2) / 2
    l2 = 2 / G**2 * (U9 - Bh - Kh[:, 1] * G * s - Kh[:, 2] * G * c)
    l3 = -2 / G**2 * (U10 - Bh + Kh[:, 0] * G * s - Kh[:, 2] * G * c)
    if printed == "general":
        l1 = -2 / G**2 * (U11 - Bh + Kh[:, 0] * G * s - Kh[:, 2] * G * c)
    elif printed == "45":
        l1 = -2 / G**2 * (U11 - Bh - np.sqrt(2) / 2 * G * (Kh[:, 0] + Kh[:, 2]))
    else:
        l1 = 2 / G**2 * (U11 - Bh - Kh[:, 0] * G * s - Kh[:, 1] * G * c)
    return Bh, Kh, np.column_stack([l1, l2, l3])


def M_of(e):
    return np.array([[e[f"cross_product_{j}_{p}"].value for p in ("xy", "yz", "zx")] for j in "xyz"])


def test_11pos_recovers_truth_equals_closed_form_and_eq_4_15_erratum():
    B, K, M, Nm = truth(5)
    rows = accel_rows(POS11, B, K, M, Nm)
    e = estimator("imu.pendulous_triad_11pos").func(rows, gravity=G)
    assert np.allclose(K_of(e), K, rtol=1e-9, atol=0)
    assert np.allclose(M_of(e), M, rtol=1e-9, atol=0)
    _, _, Mc = closed_11(rows)
    assert np.allclose(Mc, M, rtol=1e-9)
    assert np.allclose(M_of(e), Mc, rtol=1e-9)
    for printed in ("general", "45"):
        _, _, Mp = closed_11(rows, printed)
        assert not np.allclose(Mp[:, 0], M[:, 0], rtol=1e-3)
        assert np.allclose(Mp[:, 1:], M[:, 1:], rtol=1e-9)     # eqs. 4.13, 4.14 printed correctly
    assert not np.allclose(closed_11(rows, "general")[2][:, 0], closed_11(rows, "45")[2][:, 0])
    p = e["cross_product_y_yz"]
    assert p.dof == 0 and "no_internal_check" in p.flags
    assert p.u == pytest.approx(np.sqrt(6) * 1e-6 / G**2, rel=1e-6)
    assert e["cross_product_z_xy"].u == pytest.approx(np.sqrt(6.5) * 1e-6 / G**2, rel=1e-6)


def test_11pos_squares_aliasing_and_structural_option():
    B, K, M, Nm = truth(6, N_sq=True)
    rows = accel_rows(POS11, B, K, M, Nm)
    e = estimator("imu.pendulous_triad_11pos").func(rows, gravity=G)
    n1, n2, n3 = Nm[:, 0], Nm[:, 1], Nm[:, 2]
    assert np.allclose([e[f"bias_{j}"].value for j in "xyz"], B + G**2 / 4 * (n1 + n2 + 2 * n3), rtol=1e-9)
    assert np.allclose(K_of(e), K, rtol=1e-9)
    Me = M_of(e)
    assert np.allclose(Me[:, 0], M[:, 0] + 0.5 * (n1 + n2 - 2 * n3), rtol=1e-8, atol=1e-14)
    assert np.allclose(Me[:, 1], M[:, 1] + 0.5 * (n2 - n1), rtol=1e-8, atol=1e-14)
    assert np.allclose(Me[:, 2], M[:, 2] + 0.5 * (n2 - n1), rtol=1e-8, atol=1e-14)
    es = estimator("imu.pendulous_triad_11pos").func(rows, gravity=G, squares="structural")
    assert np.allclose(M_of(es), M, rtol=1e-8, atol=1e-15)
    assert np.allclose([es[f"bias_{j}"].value for j in "xyz"], B, rtol=1e-9)
    assert es["square_x_yy"].value == pytest.approx(Nm[0, 1], rel=1e-8)
    assert "square_x_zz" not in es.parameters
    with pytest.raises(ProcedureError, match="rank-deficient in a 1 g"):
        estimator("imu.pendulous_triad_11pos").func(rows, gravity=G, squares="full")


def test_11pos_tilt_guard_and_general_lsq():
    B, K, M, Nm = truth(7)
    bad = [(m, 2 if a == 45 else a) for m, a in POS11]
    with pytest.raises(ProcedureError, match="singular"):
        estimator("imu.pendulous_triad_11pos").func(accel_rows(bad, B, K, M, Nm), gravity=G)
    other = [(m, 35 if a == 45 else a) for m, a in POS11]
    rows = accel_rows(other, B, K, M, Nm)
    e = estimator("imu.general_lsq").func(rows, gravity=G, blocks=("bias", "linear", "products"))
    assert np.allclose(M_of(e), M, rtol=1e-9)
    # fixed block: K known -> only B and M estimated, same values
    fixed = {("scale_factor_" + j if j == m else f"cross_coupling_{j}{m}"): (K["xyz".index(j), "xyz".index(m)], 0.0)
             for j in "xyz" for m in "xyz"}
    ef = estimator("imu.general_lsq").func(rows, gravity=G, blocks=("bias", "linear", "products"), fixed=fixed)
    assert "scale_factor_x" not in ef.parameters
    assert np.allclose(M_of(ef), M, rtol=1e-9)


# --------------------------------------------------------------------------- gyro rates

def gyro_rows(S, Bw, rates, Mg=None, down=False, earth=True):
    rows = []
    up_ref = {"x": triad(EX, EY, U, N), "y": triad(EY, EZ, U, N), "z": triad(EZ, EX, U, N)}
    dn_ref = {"x": triad(-EX, EY, U, N), "y": triad(-EY, EZ, U, N), "z": triad(-EZ, EX, U, N)}
    for ax in "xyz":
        for sign, ref in ((1, up_ref), (-1, dn_ref)) if down else ((1, up_ref),):
            for r in rates[ax]:
                T = 2 * np.pi / abs(r)
                ts = np.arange(16) * T / 16
                w_ie = OM * np.array([0, np.cos(LAT), np.sin(LAT)]) if earth else np.zeros(3)
                out, om = [], []
                for t in ts:
                    C = rodrigues(U, r * t) @ ref[ax]
                    w = C.T @ (w_ie + r * U)
                    f = C.T @ np.array([0, 0, G])
                    out.append(Bw + S @ w + (Mg @ f if Mg is not None else 0))
                    om.append(w)
                Um = np.mean(out, axis=0)
                rows.append({"axis": ("-" if sign < 0 else "") + ax, "rate": r,
                             **{f"gyro_{j}": Um[i] for i, j in enumerate("xyz")},
                             **{f"gyro_{j}_u": 1e-7 for j in "xyz"}, "_om": np.mean(om, axis=0)})
    return rows


def S_of(e):
    return K_of(e)


SYM = {a: [-1.0, -0.5, -0.1, 0.1, 0.5, 1.0] for a in "xyz"}
ASYM = {"x": [0.2, 0.7, 1.1], "y": [-0.3, 0.4, 0.9, 1.3], "z": [-1.2, 0.05, 0.6]}


@pytest.mark.parametrize("rates", [SYM, ASYM])
def test_gyro_recovers_truth(rates):
    rng = np.random.default_rng(8)
    S = np.diag([1.0, 1.2, 0.8]) + rng.uniform(-2e-3, 2e-3, (3, 3))
    Bw = rng.uniform(-1e-3, 1e-3, 3)
    e = estimator("imu.gyro_triad_rates").func(gyro_rows(S, Bw, rates), latitude=LAT)
    assert np.allclose(S_of(e), S, rtol=1e-9, atol=0)
    assert np.allclose([e[f"bias_{j}"].value for j in "xyz"], Bw, rtol=1e-9, atol=0)
    for m in "xyz":
        assert e[f"bias_series_{m}_x"].value == pytest.approx(Bw[0], rel=1e-9)
    assert e.flags == ()
    assert e["misalignment_yx"].value == pytest.approx(S[1, 2] / S[1, 1], rel=1e-9)


def test_gyro_ignoring_earth_rate_shifts_series_biases():
    rng = np.random.default_rng(9)
    S = np.diag([1.0, 1.2, 0.8]) + rng.uniform(-2e-3, 2e-3, (3, 3))
    Bw = rng.uniform(-1e-3, 1e-3, 3)
    rows = gyro_rows(S, Bw, SYM)
    for r in rows:   # regressors without Earth rate (the textbook's omission)
        ax = r["axis"]
        r.update({f"omega_{a}": (r["rate"] if a == ax else 0.0) for a in "xyz"})
    e = estimator("imu.gyro_triad_rates").func(rows)
    assert np.allclose(S_of(e), S, rtol=1e-9)
    for k, m in enumerate("xyz"):
        for i, j in enumerate("xyz"):
            assert e[f"bias_series_{m}_{j}"].value == pytest.approx(Bw[i] + S[i, k] * OM * np.sin(LAT), rel=1e-9)


def test_gyro_g_drift_flagged_and_axis_down():
    rng = np.random.default_rng(10)
    S = np.diag([1.0, 1.2, 0.8]) + rng.uniform(-2e-3, 2e-3, (3, 3))
    Bw = rng.uniform(-1e-3, 1e-3, 3)
    Mg = rng.uniform(-2e-5, 2e-5, (3, 3))
    e = estimator("imu.gyro_triad_rates").func(gyro_rows(S, Bw, SYM, Mg=Mg), latitude=LAT)
    assert "bias_depends_on_mounting" in e.flags and "bias_x" not in e.parameters
    assert e["bias_series_x_y"].value == pytest.approx(Bw[1] + G * Mg[1, 0], rel=1e-9)
    ed = estimator("imu.gyro_triad_rates").func(gyro_rows(S, Bw, SYM, Mg=Mg, down=True), latitude=LAT)
    up, dn = ed["bias_series_z_x"].value, ed["bias_series_zdown_x"].value
    assert 0.5 * (up + dn) == pytest.approx(Bw[0], rel=1e-9)
    assert 0.5 * (up - dn) == pytest.approx(G * Mg[0, 2], rel=1e-9)


def test_gyro_bad_inputs():
    S, Bw = np.eye(3), np.zeros(3)
    rows = gyro_rows(S, Bw, SYM)
    with pytest.raises(ProcedureError, match="latitude"):
        estimator("imu.gyro_triad_rates").func(rows)
    one = [r for r in gyro_rows(S, Bw, {"x": [0.5], "y": [0.5, 1.0], "z": [0.5, 1.0]})]
    with pytest.raises(ProcedureError, match="distinct rates|does not determine"):
        estimator("imu.gyro_triad_rates").func(one, latitude=LAT)
    rows[0]["axis"] = "q"
    with pytest.raises(ProcedureError, match="tag 'axis'"):
        estimator("imu.gyro_triad_rates").func(rows, latitude=LAT)
