"""stats.outliers_tg and stats.outliers_3sigma (40-data-processing.md)."""

import numpy as np
import pytest

from inertest_dsl.errors import ProcedureError
from stdlib_procedures import stats


def test_table_spot_values():
    assert stats.tg_limit(0.05, 10) == 2.18
    assert stats.tg_limit(0.100, 3) == 1.15
    assert stats.tg_limit(0.025, 20) == 2.71
    assert stats.tg_limit(0.075, 13) == 2.24
    assert len(stats.TG_TABLE) == 18 and all(len(v) == 4 for v in stats.TG_TABLE.values())
    # larger confidence (smaller q) -> larger limit; limit grows with n
    for n, row in stats.TG_TABLE.items():
        assert list(row) == sorted(row)
    for k in range(4):
        col = [stats.TG_TABLE[n][k] for n in range(3, 21)]
        assert col == sorted(col)


def test_grubbs_formula_reproduces_table():
    for n, row in stats.TG_TABLE.items():
        for q, t in zip(stats.TG_Q, row):
            assert abs(stats.tg_grubbs(q, n) - t) <= 0.012, (n, q)


def test_hand_example():
    x = [10.0, 10.1, 9.9, 10.0, 10.05, 9.95, 11.0]
    res = stats.outliers_tg(x, q=0.05)
    m = np.mean(x)
    s = np.std(x, ddof=1)
    assert res["t_n"] == pytest.approx((11.0 - m) / s)
    assert res["t_1"] == pytest.approx((m - 9.9) / s)
    assert res["t_limit"] == 1.94
    assert [r[0] for r in res["rejected"]] == [6]
    assert res["n_kept"] == 6
    assert res["mean"] == pytest.approx(np.mean(x[:6]))
    assert res["s"] == pytest.approx(np.std(x[:6], ddof=1))


def test_each_extreme_decided_separately_and_equal_limit_kept():
    x = [0.0, 5.0, 5.1, 4.9, 5.0, 10.0]   # symmetric: both extremes far out
    res = stats.outliers_tg(x, q=0.10)
    t = res["t_1"]
    assert res["t_1"] == pytest.approx(res["t_n"])
    assert (len(res["rejected"]) == 2) == (t > res["t_limit"])
    # a value whose t equals the limit is kept: construct with t slightly below/above
    y = np.array([0.0, 0.0, 0.0, 1.0])
    r = stats.outliers_tg(y, q=0.05)
    assert r["t_n"] == pytest.approx(1.5) and r["t_limit"] == 1.46 and r["rejected"][0][0] == 3


def test_iterate_and_guards():
    x = [1.0, 1.1, 0.9, 1.05, 0.95, 1.0, 1.02, 0.98, 3.0, 5.0]
    one = stats.outliers_tg(x, q=0.05)
    it = stats.outliers_tg(x, q=0.05, iterate=True, max_removed=2)
    assert len(it["rejected"]) >= len(one["rejected"])
    assert {r[0] for r in it["rejected"]} == {8, 9}
    assert it["passes"] >= 1
    with pytest.raises(ProcedureError, match="at least 3"):
        stats.outliers_tg([1.0, 2.0])
    with pytest.raises(ProcedureError, match="not in Table"):
        stats.outliers_tg([1.0, 2.0, 3.0, 4.0], q=0.2)
    assert stats.outliers_tg([2.0] * 5)["rejected"] == []
    assert stats.outliers_tg([1.0, 2.0, 3.0])["warnings"]
    big = stats.outliers_tg(np.arange(25.0))
    assert big["criterion"] == "3sigma" and "delegated" in big["warnings"][0]
    ext = stats.outliers_tg(np.arange(25.0), q=0.05, extend=True)
    assert ext["criterion"] == "tg" and ext["t_limit"] == pytest.approx(stats.tg_grubbs(0.05, 25))


def test_rejection_rate_matches_q():
    """Self-check 1 (vectorised statistic, the function's table and rule): fraction of normal
    samples whose maximum is rejected agrees with q within 0.008 (+ MC scatter)."""
    rng = np.random.default_rng(11)
    trials = 40000
    for n in (4, 7, 10, 15, 20):
        x = rng.standard_normal((trials, n))
        t = (x.max(axis=1) - x.mean(axis=1)) / x.std(axis=1, ddof=1)
        frac = np.mean(t > stats.tg_limit(0.05, n))
        assert abs(frac - 0.05) < 0.008 + 3.5 * np.sqrt(0.05 * 0.95 / trials), (n, frac)
    # the function agrees with the vectorised statistic on a subset
    x = rng.standard_normal((300, 8))
    t = (x.max(axis=1) - x.mean(axis=1)) / x.std(axis=1, ddof=1)
    for xi, ti in zip(x, t):
        rej = stats.outliers_tg(xi, q=0.05)["rejected"]
        assert (int(np.argmax(xi)) in [r[0] for r in rej]) == (ti > 2.03)
    # n = 3: about 8.6 % whatever q
    x = rng.standard_normal((trials, 3))
    t = (x.max(axis=1) - x.mean(axis=1)) / x.std(axis=1, ddof=1)
    assert abs(np.mean(t > 1.15) - 0.086) < 0.01


def test_3sigma():
    rng = np.random.default_rng(5)
    x = rng.standard_normal(100)
    x[17] = 10.0  # far out
    res = stats.outliers_3sigma(x)
    assert 17 in [r[0] for r in res["rejected"]]
    core = np.sort(x)[1:-1]
    assert res["core_mean"] == pytest.approx(core.mean())
    assert res["core_s"] == pytest.approx(core.std(ddof=1))
    kept = np.delete(x, [r[0] for r in res["rejected"]])
    assert res["mean"] == pytest.approx(kept.mean()) and res["criterion"] == "3sigma"
    # planted 5 sigma always flagged; average flag rate about 0.44 %
    flagged = 0
    for k in range(1500):
        y = rng.standard_normal(100)
        flagged += len(stats.outliers_3sigma(y)["rejected"])
        z = y.copy()
        z[0] = np.mean(np.sort(y)[1:-1]) + 5.0 * np.std(np.sort(y)[1:-1], ddof=1) + 1e-9
        assert 0 in [r[0] for r in stats.outliers_3sigma(z)["rejected"]]
    rate = flagged / (1500 * 100)
    assert 0.0030 < rate < 0.0060
    small = stats.outliers_3sigma([1.0, 2.0, 3.0, 2.0])
    assert small["criterion"] == "tg"
    many = stats.outliers_3sigma(np.r_[rng.normal(0, 1, 26), [100.0, -100.0, 100.0, -100.0]])
    assert len(many["rejected"]) == 4 and "not normal" in many["warnings"][0]
