"""accel.tumble_2pos, accel.cross_coupling_6pos, accel.sequential_rotations.

Readings are generated independently of the estimators: C_b^l from the TRIAD shorthand
(conventions §5.4) and Rodrigues body-fixed rotations (§5.3, §5.5), f^b = (C_b^l)^T (0, 0, g),
then the unified static model of 10-accelerometers §1.6 in output units.
"""

import numpy as np
import pytest

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import estimator
from stdlib_procedures import accel_static as acc
from stdlib_procedures import stats

G = 9.80123
from tests.synthetic_geometry import EY, EZ, N, U, rodrigues, triad




def f_body(C, g=G):
    return C.T @ np.array([0, 0, g])


def mount_sz(theta, alpha0=0.0):   # orient {y: up, z: head_axis(north)}, rotate body.z
    return triad(EY, EZ, U, N) @ rodrigues(EZ, theta + alpha0)


def mount_sy(theta):               # orient {z: up, y: head_axis(north)}, rotate body.y
    return triad(EZ, EY, U, N) @ rodrigues(EY, theta)


TRUTH = dict(u0=0.0123, k1=0.51, d_o=2.0 / 3437.75, d_p=-3.0 / 3437.75, K2=0.0, K3=0.0, Kip=0.0,
             Kpp=0.0, Koo=0.0)


def model(f, t):
    """Unified static model (§1.6): IA = x, PA = y, OA = z; u = k1 (K0 + d)."""
    ai, ap, ao = f
    d = (ai + t["K2"] * ai**2 + t["K3"] * ai**3 + t["d_o"] * ap - t["d_p"] * ao
         + t["Kip"] * ai * ap + t["Kpp"] * ap**2 + t["Koo"] * ao**2)
    return t["u0"] + t["k1"] * d


def row(C, t, u=1e-6, **tags):
    return {"u": model(f_body(C), t), "u_u": u, **tags}


# --------------------------------------------------------------------------- tumble_2pos

def test_tumble_recovers_truth_and_abba():
    t = dict(TRUTH)
    rows = [row(mount_sz(np.radians(a)), t, angle=np.radians(a)) for a in (270, 90)]
    e = acc.tumble_2pos(rows, gravity=G)
    kx = t["k1"]
    assert e["bias_x"].value == pytest.approx(t["u0"], rel=1e-9)
    assert e["scale_factor_x"].value == pytest.approx(kx, rel=1e-9)
    assert e["bias_in_x"].value == pytest.approx(t["u0"] / kx, rel=1e-9)
    assert e["bias_x"].u == pytest.approx(0.5 * np.sqrt(2) * 1e-6, rel=1e-6)
    assert e["scale_factor_x"].u == pytest.approx(np.sqrt(2) * 1e-6 / (2 * G), rel=1e-6)
    assert e.flags == () and e.cov_names == ("bias_x", "scale_factor_x", "bias_in_x")
    abba = [row(mount_sz(np.radians(a)), t, angle=np.radians(a)) for a in (270, 90, 90, 270)]
    e2 = acc.tumble_2pos(abba, gravity=G)
    assert e2["scale_factor_x"].value == pytest.approx(kx, rel=1e-9)
    # read-back angles not exactly vertical: LS with f = g sin(theta); with cross-coupling k_y
    # the in-plane error leaks in as k_x cos d + k_y sin d (spec guard), without it k_x is exact
    t0 = dict(t, d_o=0.0)
    rb = [row(mount_sz(np.radians(a)), t0, angle=np.radians(a)) for a in (269.9, 90.05)]
    assert acc.tumble_2pos(rb, gravity=G)["scale_factor_x"].value == pytest.approx(kx, rel=1e-9)


def test_tumble_even_odd_terms_and_gravity_u():
    t = dict(TRUTH, K2=20e-6 / G, K3=-15e-6 / G**2)
    rows = [row(mount_sz(np.radians(a)), t, angle=np.radians(a)) for a in (270, 90)]
    e = acc.tumble_2pos(rows, gravity=G, gravity_u=2e-4, pendulous=True)
    assert e["bias_x"].value == pytest.approx(t["u0"] + t["k1"] * t["K2"] * G**2, rel=1e-9)
    assert e["scale_factor_x"].value == pytest.approx(t["k1"] * (1 + t["K3"] * G**2), rel=1e-9)
    k = e["scale_factor_x"].value
    uA = np.sqrt(2) * 1e-6 / (2 * G)
    assert e["scale_factor_x"].u == pytest.approx(np.hypot(uA, k * 2e-4 / G), rel=1e-6)
    assert e["bias_x"].u == pytest.approx(np.sqrt(2) * 1e-6 / 2, rel=1e-6)
    assert "even_terms_in_bias" in e.flags


def test_tumble_polarity_reversed():
    t = dict(TRUTH, k1=-0.4)
    rows = [row(mount_sz(np.radians(a)), t, angle=np.radians(a)) for a in (270, 90)]
    e = acc.tumble_2pos(rows, gravity=G)
    assert e["scale_factor_x"].value == pytest.approx(-0.4, rel=1e-9)
    assert "polarity_reversed" in e.flags


def test_tumble_bad_inputs():
    t = dict(TRUTH)
    up = row(mount_sz(np.pi / 2), t, angle=np.pi / 2)
    with pytest.raises(ProcedureError, match=r"needs readings at angle 90 deg and 270 deg.*got 90 deg only"):
        acc.tumble_2pos([up, dict(up)])
    with pytest.raises(ProcedureError, match="column 'u'"):
        acc.tumble_2pos([{"angle": np.pi / 2}, {"angle": 1.5 * np.pi, "u": 1.0}])
    with pytest.raises(ProcedureError, match="reading uncertainty"):
        acc.tumble_2pos([{"angle": np.pi / 2, "u": 1.0}, {"angle": 1.5 * np.pi, "u": -1.0}])
    with pytest.raises(ProcedureError, match="mounting"):
        acc.tumble_2pos([{"u": 1.0, "u_u": 1e-3}, {"u": 2.0, "u_u": 1e-3}])


# --------------------------------------------------------------------------- cross_coupling_6pos

def six_rows(t, u=1e-6, tag="position"):
    plan = [("z", 270), ("z", 90), ("z", 180), ("z", 0), ("y", 180), ("y", 0)]
    out = []
    for k, (m, a) in enumerate(plan, 1):
        C = mount_sz(np.radians(a)) if m == "z" else mount_sy(np.radians(a))
        tags = {"position": k} if tag == "position" else {"mounting": "S_" + m, "angle": np.radians(a)}
        out.append(row(C, t, u, **tags))
    return out


def test_6pos_recovers_truth_both_tag_styles():
    t = dict(TRUTH)
    for tag in ("position", "mount"):
        e = acc.cross_coupling_6pos(six_rows(t, tag=tag), gravity=G)
        k1 = t["k1"]
        assert e["scale_factor_x"].value == pytest.approx(k1, rel=1e-9)
        assert e["cross_coupling_xy"].value == pytest.approx(k1 * t["d_o"], rel=1e-9)
        assert e["cross_coupling_xz"].value == pytest.approx(-k1 * t["d_p"], rel=1e-9)
        assert e["misalignment_xz"].value == pytest.approx(t["d_o"], rel=1e-9)
        assert e["misalignment_xy"].value == pytest.approx(t["d_p"], rel=1e-9)
        assert e["bias_x"].value == pytest.approx(t["u0"], rel=1e-9)
        for a in "xyz":
            assert e[f"bias_pair_mean_{a}"].value == pytest.approx(t["u0"], rel=1e-9)
        assert e["scale_factor_x"].u == pytest.approx(1e-6 / (np.sqrt(2) * G), rel=1e-6)
        assert e["bias_x"].u == pytest.approx(1e-6 / np.sqrt(6), rel=1e-6)
    # f columns instead of tags
    rows = six_rows(t)
    for r in rows:
        f = acc.specific_force([r], "t", G, "S_z", positions=True)[0]
        r.update(f_x=f[0], f_y=f[1], f_z=f[2])
        del r["position"]
    assert acc.cross_coupling_6pos(rows, gravity=G)["scale_factor_x"].value == pytest.approx(t["k1"], rel=1e-9)


def test_6pos_without_remount_flags_kz():
    e = acc.cross_coupling_6pos(six_rows(dict(TRUTH))[:4], gravity=G)
    assert "kz_not_measured" in e.flags
    assert "cross_coupling_xz" not in e.parameters and "misalignment_xy" not in e.parameters
    assert e["scale_factor_x"].value == pytest.approx(TRUTH["k1"], rel=1e-9)


def test_6pos_even_term_extension():
    t = dict(TRUTH, K2=30e-6 / G, Kpp=-12e-6 / G)
    e0 = acc.cross_coupling_6pos(six_rows(t), gravity=G)
    k1 = t["k1"]
    assert e0["bias_pair_mean_x"].value - e0["bias_pair_mean_z"].value == pytest.approx(
        k1 * t["K2"] * G**2, rel=1e-9)
    assert e0["bias_pair_mean_y"].value - e0["bias_pair_mean_z"].value == pytest.approx(
        k1 * t["Kpp"] * G**2, rel=1e-9)
    assert "nonlin_2_x" not in e0.parameters          # refused without K_oo_zero
    assert "even_terms_present" in e0.flags
    e = acc.cross_coupling_6pos(six_rows(t), gravity=G, K_oo_zero=True)
    assert e["nonlin_2_x"].value == pytest.approx(t["K2"], rel=1e-9)
    assert e["cross_square_pp_x"].value == pytest.approx(t["Kpp"], rel=1e-9)
    assert e["bias_x"].value == pytest.approx(t["u0"], rel=1e-9)


def test_6pos_bad_plan_names_parameters():
    rows = six_rows(dict(TRUTH))[:2]  # only the x pair
    with pytest.raises(ProcedureError, match="cross_coupling_xy"):
        acc.cross_coupling_6pos(rows + [dict(rows[0])], gravity=G)
    A, names = estimator("accel.cross_coupling_6pos").design(six_rows(dict(TRUTH))[:4], gravity=G)
    assert stats.observability(A, names)["unobservable"] == ["cross_coupling_xz"]


# --------------------------------------------------------------------------- sequential_rotations

SEQ = dict(u0=0.0123, kx=0.51, ky=7e-4, kxy=3e-3, a0=np.radians(0.15))


def seq_rows(angles_deg, t=SEQ, u=1e-7, convention="spec"):
    out = []
    for a in angles_deg:
        f = f_body(mount_sz(np.radians(a), t["a0"]))
        tag = np.radians(a) - (np.pi if convention == "textbook" else 0.0)
        out.append({"u": t["u0"] + t["kx"] * f[0] + t["ky"] * f[1] + t["kxy"] * f[0] * f[1],
                    "u_u": u, "angle": tag})
    return out


@pytest.mark.parametrize("angles", [np.arange(0, 360, 15), np.arange(0, 361, 15)])
def test_seq_recovers_truth(angles):
    e = acc.sequential_rotations(seq_rows(angles), gravity=G)
    assert e["bias_x"].value == pytest.approx(SEQ["u0"], rel=1e-9)
    assert e["scale_factor_x"].value == pytest.approx(SEQ["kx"], rel=1e-9)
    assert e["cross_coupling_xy"].value == pytest.approx(SEQ["ky"], rel=1e-9)
    assert e["vibropendulous_x"].value == pytest.approx(SEQ["kxy"], rel=1e-9)
    assert e["head_zero_error"].value == pytest.approx(SEQ["a0"], rel=1e-9)
    assert e["scale_factor_rot"].value == pytest.approx(np.hypot(SEQ["kx"], SEQ["ky"]), rel=1e-9)
    assert e.flags == ()
    assert e.residuals.shape == (len(angles),) and e["fourier_C0"].dof == len(angles) - 5


def test_seq_textbook_convention_gives_identical_outputs():
    a = np.arange(0, 360, 15)
    e1 = acc.sequential_rotations(seq_rows(a), gravity=G)
    e2 = acc.sequential_rotations(seq_rows(a, convention="textbook"), gravity=G, convention="textbook")
    for nm in ("scale_factor_x", "cross_coupling_xy", "vibropendulous_x", "head_zero_error"):
        assert e2[nm].value == pytest.approx(e1[nm].value, rel=1e-9)


def test_seq_signed_kxy_branch_erratum():
    """C3 < 0 (negative k_xy): the signed branch is right; the textbook's unsigned root and the
    atan2 variant are wrong (10-accelerometers Part 4, eqs. 2.76-2.77)."""
    t = dict(SEQ, kxy=-3e-3)
    e = acc.sequential_rotations(seq_rows(np.arange(0, 360, 15), t), gravity=G)
    assert e["vibropendulous_x"].value == pytest.approx(t["kxy"], rel=1e-9)
    assert e["scale_factor_x"].value == pytest.approx(t["kx"], rel=1e-9)
    C3, C4 = e["fourier_C3"].value, e["fourier_C4"].value
    assert C3 < 0
    unsigned = 2 / G**2 * np.hypot(C3, C4)
    assert unsigned == pytest.approx(-t["kxy"], rel=1e-9)   # printed form: wrong sign
    a0_atan2 = 0.5 * np.arctan2(C4, C3)
    assert abs(a0_atan2) > np.radians(80)                  # atan2 puts alpha0 near +-90 deg
    C1, C2 = e["fourier_C1"].value, e["fourier_C2"].value
    kx_swapped = (C1 * np.cos(a0_atan2) + C2 * np.sin(a0_atan2)) / G
    assert abs(kx_swapped - t["kx"]) > 0.5 * abs(t["kx"])


def test_seq_alpha0_not_observable_when_kxy_zero():
    t = dict(SEQ, kxy=0.0)
    rows = seq_rows(np.arange(0, 360, 15), t)
    rng = np.random.default_rng(0)
    for r in rows:
        r["u"] += rng.normal(0, 1e-7)
    e = acc.sequential_rotations(rows, gravity=G)
    assert "alpha0_not_observable" in e.flags
    assert "not_significant" in e["head_zero_error"].flags
    assert "depends_on_nonsignificant" in e["scale_factor_x"].flags
    assert e["scale_factor_rot"].value == pytest.approx(np.hypot(t["kx"], t["ky"]), abs=4 * e["scale_factor_rot"].u)
    assert "scale_factor_rot" in e.extra["reduced"]


def test_seq_degenerate_angle_sets():
    for angles in ((0, 90, 180, 270), (45, 135, 225, 315)):
        rows = seq_rows(angles)
        with pytest.raises(ProcedureError, match="distinct head angles"):
            acc.sequential_rotations(rows, gravity=G)
        A, names = estimator("accel.sequential_rotations").design(rows, gravity=G)
        rep = stats.observability(A, names)
        assert set(rep["unobservable"]) == {"vibropendulous_x", "head_zero_error"}
    rows = seq_rows((0, 90, 180, 270, 0, 90, 180, 270, 360))
    with pytest.raises(ProcedureError, match="distinct head angles"):
        acc.sequential_rotations(rows, gravity=G)
    rows = seq_rows((0, 90, 180, 270, 45))   # five distinct angles but sin/cos 2a still fine?
    e = acc.sequential_rotations(rows, gravity=G)
    assert e["vibropendulous_x"].value == pytest.approx(SEQ["kxy"], rel=1e-9)
    with pytest.raises(ProcedureError, match="angle"):
        acc.sequential_rotations([{"u": 1.0, "u_u": 1e-3}] * 6)


def test_seq_reduced_model_and_drift():
    t = dict(SEQ, kxy=0.0)
    e = acc.sequential_rotations(seq_rows(np.arange(0, 360, 30), t), gravity=G, harmonics=1,
                                 alpha0_known=t["a0"])
    assert e["scale_factor_x"].value == pytest.approx(t["kx"], rel=1e-9)
    assert e["cross_coupling_xy"].value == pytest.approx(t["ky"], rel=1e-9)
    rows = seq_rows(np.arange(0, 361, 15))
    rows[-1]["u"] += 1e-5
    e = acc.sequential_rotations(rows, gravity=G)
    assert "drift" in e.flags and e.extra["drift_difference"] == pytest.approx(1e-5, rel=1e-6)
