"""Estimators that scale: the same results as before the change, exact propagation, linear cost.

Reference: ``tests/fixtures/estimator_scaling_ref.json``, frozen from main before the change by
``tests/unit/_scaling_cases.py``. Values must be equal to 1e-12; uncertainties to the accuracy of
the central differences main used (~3e-8 relative), while the exact Jacobians now match the closed
forms to 1e-12, and main's central differences did not.
"""

import json

import numpy as np
import pytest

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import estimator
from stdlib_procedures import _rows, stats
from stdlib_procedures._result import Builder, jacobian
from stdlib_procedures.imu_accel import REPEAT_GROUP_MAX, triad_design

from tests.unit._scaling_cases import G, POS8, REF, accel_rows, cases, summary

REFS = json.loads(REF.read_text())
CASES = cases()


def _tojson(x):
    return json.loads(json.dumps(x, default=lambda o: list(o) if isinstance(o, tuple) else float(o)))


@pytest.mark.parametrize("name", sorted(CASES))
def test_results_equal_those_frozen_from_main(name):
    est, rows, kw = CASES[name]
    new, ref = _tojson(summary(estimator(est).func(rows, **kw))), REFS[name]
    assert new["cov_names"] == ref["cov_names"]
    for k, p in ref["parameters"].items():
        q = new["parameters"][k]
        assert q["value"] == pytest.approx(p["value"], rel=1e-12, abs=1e-300), k
        assert q["u"] == pytest.approx(p["u"], rel=1e-7), k
        assert (q["flags"], q["dof"] is None) == (p["flags"], p["dof"] is None), k
        if p["dof"] is not None:
            assert q["dof"] == pytest.approx(p["dof"], rel=1e-6), k
    C0, C1 = np.array(ref["covariance"]), np.array(new["covariance"])
    assert np.allclose(C1, C0, rtol=1e-7, atol=1e-7 * np.max(np.abs(C0)))
    assert np.allclose(new["residuals"], ref["residuals"], rtol=1e-12, atol=1e-18)
    assert (new["flags"], new["warnings"], new["repeats"]) == (ref["flags"], ref["warnings"], ref["repeats"])
    for j, r in ref["observability"].items():
        o = new["observability"][j]
        assert {k: o[k] for k in ("rank", "unobservable", "not_excited", "alias_groups", "warnings")} \
            == {k: r[k] for k in ("rank", "unobservable", "not_excited", "alias_groups", "warnings")}
        assert o["condition"] == pytest.approx(r["condition"], rel=1e-10)


def _closed_form_8pos(rows, gravity_u):
    """(A^T W A)^-1 per channel, plus the fully correlated u(g) term d c / d g = -p c / g."""
    A, names = triad_design(rows, gravity=G)
    n = len(rows)
    covs, cs = [], []
    for k, j in enumerate("xyz"):
        Aj = A[k * n:(k + 1) * n, 4 * k:4 * k + 4]
        y = np.array([r[f"accel_{j}"] for r in rows])
        w = np.array([1 / r[f"accel_{j}_u"] ** 2 for r in rows])
        N = Aj.T @ (Aj * w[:, None])
        covs.append(np.linalg.inv(N))
        cs.append(np.linalg.solve(N, Aj.T @ (w * y)))
    C = np.zeros((12, 12))
    for k in range(3):
        C[4 * k:4 * k + 4, 4 * k:4 * k + 4] = covs[k]
    dg = np.concatenate([-np.array([0, 1, 1, 1]) * c / G for c in cs])
    return names, C + np.outer(dg, dg) * gravity_u**2


@pytest.mark.parametrize("name", ["8pos", "8pos_repeats_120"])
def test_exact_propagation_equals_the_closed_form(name):
    est, rows, kw = CASES[name]
    e = estimator(est).func(rows, **kw)
    names, C = _closed_form_8pos(rows, kw.get("gravity_u", 0.0))
    ix = [e.cov_names.index(nm) for nm in names]
    new = np.asarray(e.covariance)[np.ix_(ix, ix)]
    old = np.array(REFS[name]["covariance"])[np.ix_(ix, ix)]
    scale = np.sqrt(np.outer(np.diag(C), np.diag(C)))
    err_new = np.max(np.abs(new - C) / scale)
    err_old = np.max(np.abs(old - C) / scale)
    assert err_new < 1e-12
    assert err_old > 10 * err_new          # main's central differences were the less exact
    # the misalignment by the delta method of the ratio, exactly
    a, b = names.index("cross_coupling_xy"), names.index("scale_factor_x")
    cxy, sx = e["cross_coupling_xy"].value, e["scale_factor_x"].value
    g = np.zeros(12)
    g[a], g[b] = 1 / sx, -cxy / sx**2
    assert e["misalignment_xz"].u == pytest.approx(np.sqrt(g @ C @ g), rel=1e-12)


def _old_observability(A, names):
    """main's algorithm: a full SVD of the n x m design (O(n^2) memory)."""
    As, D, excited = stats._scaled(np.asarray(A, float), None)
    s = np.linalg.svd(As, compute_uv=False)
    _, _, Vt = np.linalg.svd(As)
    rank = int(np.sum(s > stats.RANK_RTOL * s[0]))
    V0 = Vt[rank:].T
    return rank, float(s[0] / s[-1]), [names[k] for k in range(A.shape[1]) if np.linalg.norm(V0[k]) > 1e-6]


def test_observability_is_thin_and_unchanged():
    rows = accel_rows(POS8[:4] * 40, 11)                 # one mounting only: rank deficient
    A, names = triad_design(rows, gravity=G)
    A = A[:len(rows), :4]
    rep = stats.observability(A, names[:4])
    assert (rep["rank"], rep["unobservable"]) == _old_observability(A, names[:4])[::2]
    B = np.random.default_rng(0).normal(size=(300, 5))
    r0, c0, _ = _old_observability(B, list("abcde"))
    rep = stats.observability(B, list("abcde"))
    assert rep["rank"] == r0 and rep["condition"] == pytest.approx(c0, rel=1e-12)
    # 10^6 x 4: the full SVD would ask for 7 TiB
    big = np.tile(np.column_stack([np.ones(8), np.eye(8)[:, :3]]), (125_000, 1))
    big[:, 3] = 0.0
    rep = stats.observability(big, ["b", "kx", "ky", "kz"])
    assert rep["rank"] == 3 and rep["not_excited"] == ["kz"] and rep["unobservable"] == ["kz"]


def _old_estimate(b: Builder):
    """main's propagation: dense base covariances, one central-difference Jacobian of all outputs."""
    z = np.asarray(b.z, float)
    cA, cB = b.covA, b.covB
    J = jacobian(b.values, z, np.sqrt(np.clip(np.diag(cA + cB), 0, None)))
    return J @ cA @ J.T, J @ cB @ J.T


def test_block_propagation_matches_the_dense_one():
    rng = np.random.default_rng(5)
    b = Builder("t")
    s1 = b.add_base(rng.normal(size=6), rng.uniform(1, 2, 6) * 1e-4)        # diagonal
    M = rng.normal(size=(3, 3)) * 1e-2
    s2 = b.add_base(rng.normal(size=3) + 3, M @ M.T, np.eye(3) * 1e-6, dof=7)  # dense A and B
    gi = b.add_base([9.8], np.zeros((1, 1)), [[1e-6]]).start
    b.add_covB(rng.normal(size=10), 1e-6)
    P = rng.normal(size=(2, 6))
    b.out("lin0", "1", lambda z: (P @ z[s1])[0], jac=lambda z: [(s1.start, P[0])])
    b.out("ratio", "1", lambda z: (P @ z[s1])[1] / z[gi],
          jac=lambda z: [(s1.start, P[1] / z[gi]), (gi, np.array([-(P @ z[s1])[1] / z[gi] ** 2]))])
    b.out("nonlin", "1", lambda z: np.sin(z[s2][0]) * z[s2][1] + z[s1][2] ** 2)   # no jac
    b.out("index", "1", s2.start + 2)
    e = b.estimate()
    CA, CB = _old_estimate(b)
    C = CA + CB
    assert np.allclose(e.covariance, C, rtol=1e-7, atol=1e-7 * np.max(np.abs(C)))
    # the output without a Jacobian goes the old way: equal to rounding
    assert e["nonlin"].u == pytest.approx(np.sqrt(C[2, 2]), rel=1e-12)


def test_repeats_grouped_by_attitude():
    # POS8 has 6 attitudes (A 0 = B 0 z up, A 180 = B 180 z down): z up read 6 + 101 times
    rows = accel_rows(POS8 * 3 + [POS8[0]] * (REPEAT_GROUP_MAX + 1), 12)
    e = estimator("imu.accel_triad_8pos").func(rows, gravity=G)
    rep = e.extra["repeats"]
    pairs = [r for r in rep if r["kind"] != "scatter"]
    scatter = [r for r in rep if r["kind"] == "scatter"]
    assert len(pairs) == (15 + 4 * 3) * 3 and [r["readings"] for r in pairs] == sorted(r["readings"] for r in pairs)
    assert len(scatter) == 3 and all(r["count"] == REPEAT_GROUP_MAX + 7 for r in scatter)
    assert all(0.5 < r["chi2_reduced"] < r["U"] for r in scatter)
    rows[-1]["accel_y"] += 1.0                                       # one wild reading
    e = estimator("imu.accel_triad_8pos").func(rows, gravity=G)
    assert any("channel y: the 107 readings of one attitude" in w for w in e.warnings)


def test_column_fast_path_keeps_the_per_value_answers():
    rows = [{"a": "1.5", "b": None, "c": float("nan"), "d": True, "e": [1, 2], "f": " 2 "}, {"a": 2,
            "b": 1.0, "c": 1.0, "d": 2, "e": [3, 4], "f": "3"}]
    assert [_rows.has(rows, k) for k in "abcdefg"] == [True, False, True, True, False, True, False]
    assert _rows.col(rows, "a", "p").tolist() == [1.5, 2.0] and _rows.col(rows, "f", "p").tolist() == [2, 3]
    for k, msg in (("b", "reading 1 has None"), ("c", "reading 1 has nan"), ("g", "reading 1 has None")):
        with pytest.raises(ProcedureError, match=msg):
            _rows.col(rows, k, "p")


def test_block_dof_is_welch_satterthwaite_over_independent_fits():
    """Two independent fits (dof 10 and 40) averaged: with block_dof the output's dof is
    u^4 / sum(u_i^4 / nu_i); by default the smallest dof of the base bounds every output."""
    def build(block_dof: bool):
        b = Builder("t", block_dof=block_dof)
        a = b.add_base([1.0, 2.0], np.diag([4e-4, 1e-4]), dof=10).start
        c = b.add_base([1.1, 2.1], np.diag([1e-4, 9e-4]), dof=40).start
        b.add_base([5.0], [1e-6])  # Type A without dof (absolute weights): infinite
        b.out("mean0", "1", lambda z: (z[a] + z[c]) / 2)
        b.out("only_c", "1", c + 1)
        return b.estimate()

    e, d = build(True), build(False)
    u0 = (4e-4 / 4) ** 2 / 10 + (1e-4 / 4) ** 2 / 40
    assert e.parameters["mean0"].dof == pytest.approx(((4e-4 + 1e-4) / 4) ** 2 / u0, rel=1e-6)
    assert e.parameters["only_c"].dof == pytest.approx(40.0, rel=1e-9)
    assert d.parameters["only_c"].dof == pytest.approx(10.0, rel=1e-9)
    assert e.parameters["mean0"].value == d.parameters["mean0"].value
    assert e.parameters["mean0"].u == d.parameters["mean0"].u
