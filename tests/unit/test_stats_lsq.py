"""stats.lsq_line, stats.lsq_matrix / lsq_rows, stats.lsq_poly, stats.observability."""

import numpy as np
import pytest

from inertest_dsl.errors import ProcedureError
from stdlib_procedures import stats


def test_lsq_line_hand_case_and_intermediates():
    x = [0.0, 1.0, 2.0, 3.0]
    y = [1.0, 3.1, 4.9, 7.0]
    r = stats.lsq_line(x, y, intermediates=True)
    # by hand: s1 = 6, s2 = 14, s3 = 16, s4 = 0 + 3.1 + 9.8 + 21 = 33.9
    assert (r["s1"], r["s2"], r["s3"]) == (6.0, 14.0, 16.0)
    assert r["s4"] == pytest.approx(33.9)
    assert r["Delta"] == 20.0
    assert r["Delta0"] == pytest.approx(16 * 14 - 6 * 33.9)
    assert r["a1"] == pytest.approx((4 * 33.9 - 6 * 16) / 20, rel=1e-12)
    assert r["a0"] == pytest.approx(r["Delta0"] / r["Delta"], rel=1e-12)
    res = np.array(y) - r["a0"] - r["a1"] * np.array(x)
    s2 = np.sum(res**2) / 2
    assert r["u_a1"] == pytest.approx(np.sqrt(s2 * 4 / 20))
    assert r["u_a0"] == pytest.approx(np.sqrt(s2 * 14 / 20))
    assert r["cov"][0, 1] == pytest.approx(-s2 * 6 / 20)
    assert r["dof"] == 2


def test_lsq_line_vs_polyfit_and_exact():
    rng = np.random.default_rng(3)
    x = rng.uniform(-5, 5, 30)
    y = 2.5 - 0.7 * x + rng.normal(0, 0.1, 30)
    r = stats.lsq_line(x, y)
    p, cov = np.polyfit(x, y, 1, cov="unscaled")
    assert r["a1"] == pytest.approx(p[0], rel=1e-12)
    assert r["a0"] == pytest.approx(p[1], rel=1e-12)
    s2 = np.sum(r["residuals"] ** 2) / 28
    assert r["u_a1"] == pytest.approx(np.sqrt(cov[0, 0] * s2), rel=1e-9)
    assert r["u_a0"] == pytest.approx(np.sqrt(cov[1, 1] * s2), rel=1e-9)
    # exact line and large offset (centred form)
    xe = 1e6 + np.arange(5.0)
    r = stats.lsq_line(xe, 3 + 2 * xe)
    assert r["a1"] == pytest.approx(2, rel=1e-12)
    assert stats.lsq_line([0, 1], [1, 3])["dof"] == 0
    with pytest.raises(ProcedureError, match="all x are equal"):
        stats.lsq_line([1, 1, 1], [1, 2, 3])


def test_lsq_line_monte_carlo_scatter():
    rng = np.random.default_rng(9)
    x = np.linspace(0, 10, 12)
    a1s, u1 = [], []
    for _ in range(1000):
        r = stats.lsq_line(x, 1 + 0.5 * x + rng.normal(0, 0.2, x.size))
        a1s.append(r["a1"])
        u1.append(r["u_a1"])
    assert np.std(a1s) == pytest.approx(np.sqrt(np.mean(np.square(u1))), rel=0.1)


def test_lsq_matrix_exact_weighted_and_row_form():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(20, 4)) * [1, 1e3, 1e-3, 10]
    a = np.array([1.0, -2e-3, 5e2, 0.3])
    r = stats.lsq_matrix(X, X @ a)
    assert np.allclose(r.a, a, rtol=1e-12, atol=0)
    assert r.rank == 4 and r.dof == 16
    # absolute weights: cov = (X^T W X)^-1, Birge ratio
    u = rng.uniform(0.5, 2, 20)
    y = X @ a + rng.normal(size=20) * u
    ra = stats.lsq_matrix(X, y, weights=1 / u**2, absolute=True)
    W = np.diag(1 / u**2)
    assert np.allclose(ra.cov, np.linalg.inv(X.T @ W @ X), rtol=1e-9)
    assert ra.birge == pytest.approx(np.sqrt(ra.chi2 / 16))
    rr = stats.lsq_matrix(X, y, weights=1 / u**2)
    assert np.allclose(rr.cov, ra.cov * rr.sigma_hat**2)
    # row form equals column form per channel
    Y = np.vstack([X @ a, X @ (2 * a) + 1e-3 * rng.normal(size=20)])
    A, results = stats.lsq_rows(Y, X.T)
    for k in range(2):
        assert np.allclose(A[k], stats.lsq_matrix(X, Y[k]).a, rtol=1e-12)
    A2 = Y @ X @ np.linalg.inv(X.T @ X)   # eq. П3.14
    assert np.allclose(A, A2, rtol=1e-8)


def test_lsq_matrix_rank_deficiency_names_null_space():
    rng = np.random.default_rng(2)
    X = rng.normal(size=(10, 3))
    X = np.column_stack([X, X[:, 0] + 2 * X[:, 1]])
    names = ["a", "b", "c", "d"]
    with pytest.raises(stats.RankDeficientError) as ei:
        stats.lsq_matrix(X, rng.normal(size=10), names=names)
    rep = ei.value.report
    assert rep["rank"] == 3 and set(rep["unobservable"]) == {"a", "b", "d"}
    assert "unobservable a, b, d" in str(ei.value)
    (rel,) = rep["null_space"]
    v = np.zeros(4)
    for nm, c in rel:
        v[names.index(nm)] = c
    assert np.linalg.norm(X @ v) <= 1e-10 * np.linalg.norm(X)
    assert rep["alias_groups"] == [["a", "b", "d"]]
    r = stats.lsq_matrix(X, rng.normal(size=10), names=names, allow_rank_deficient=True)
    assert r.rank == 3


def test_lsq_matrix_guards():
    with pytest.raises(ProcedureError, match="n >= m"):
        stats.lsq_matrix(np.ones((2, 3)), np.ones(2))
    with pytest.raises(ProcedureError, match="non-finite"):
        stats.lsq_matrix(np.array([[1.0], [np.nan]]), np.ones(2))
    r = stats.lsq_matrix(np.eye(3), np.ones(3))
    assert r.dof == 0 and np.all(np.isnan(r.cov))
    r = stats.lsq_matrix(np.eye(3), np.ones(3), weights=np.ones(3), absolute=True)
    assert np.allclose(r.cov, np.eye(3))


def test_observability_condition_and_zero_column():
    A = np.column_stack([np.ones(4), np.arange(4.0), np.zeros(4)])
    rep = stats.observability(A, ["c", "s", "z"])
    assert rep["not_excited"] == ["z"] and rep["unobservable"] == ["z"] and rep["rank"] == 2
    # condition number of the column-normalised matrix is scale-invariant
    B = np.column_stack([np.ones(5), np.arange(5.0)])
    c1 = stats.observability(B)["condition"]
    c2 = stats.observability(B * [1e-6, 1e6])["condition"]
    assert c1 == pytest.approx(c2, rel=1e-9)
    s = np.linalg.svd(B / np.linalg.norm(B, axis=0), compute_uv=False)
    assert c1 == pytest.approx(s[0] / s[-1])
    # sequential rotations at 0/90/180/270 deg: sin 2a column is zero
    a = np.radians([0, 90, 180, 270])
    F = np.column_stack([np.ones(4), np.sin(a), np.cos(a), np.sin(2 * a), np.cos(2 * a)])
    assert "s2" in stats.observability(F, ["c0", "s1", "c1", "s2", "c2"])["unobservable"]


def test_lsq_poly():
    x = np.linspace(0, 10, 15)
    c = np.array([1.0, -0.5, 0.02, 3e-3, -1e-4])
    y = np.polyval(c[::-1], x)
    for cs in (True, False):
        r = stats.lsq_poly(x, y, 4, center_scale=cs)
        assert np.allclose(r["coeffs"], c, rtol=1e-10, atol=0)
    rng = np.random.default_rng(4)
    yn = y + rng.normal(0, 1e-3, x.size)
    r1 = stats.lsq_poly(x, yn, 2, center_scale=True)
    r2 = stats.lsq_poly(x, yn, 2, center_scale=False)
    assert np.allclose(r1["coeffs"], r2["coeffs"], rtol=1e-9)
    assert np.allclose(r1["cov"], r2["cov"], rtol=1e-6)
    assert np.allclose(r1["coeffs"][::-1], np.polyfit(x, yn, 2), rtol=1e-9)
    with pytest.raises(ProcedureError, match="degree 3"):
        stats.lsq_poly([1, 2, 3], [1, 2, 3], 3)
    assert "few degrees of freedom" in stats.lsq_poly(x[:6], y[:6], 4)["warnings"]
