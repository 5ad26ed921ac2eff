"""stats.allan_variance, stats.allan_fit, stats.psd_* against references and known processes.

allantools (test extra) is the reference of the overlapping Allan deviation; the five-term fit
must return the coefficients of an exact curve and cover generated processes; the errata of
the data-processing appendices (cluster normalisation, two-sample variance, letter clash, each
extreme decided alone) have regression tests.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from inertest_dsl.api import estimate
from inertest_dsl.errors import ProcedureError
from stdlib_procedures import stats
from stdlib_procedures.allan_fit import allan_fit, model_avar, read_offs
from stdlib_procedures.allan_variance import (AllanTable, _second_difference_sums,
                                              allan_variance, cluster_sizes, integrated,
                                              second_difference_sums_all)
from stdlib_procedures.noise_psd import psd_fit, psd_welch
from stdlib_procedures.noise_sim import simulate

allantools = pytest.importorskip("allantools")
TRUE = dict(Q=1e-4, N=4.9e-4, B=2e-4, K=1.6e-5, R=3e-7)


@pytest.mark.parametrize("taus", ["octave", "decade", "all"])
def test_overlapping_equals_allantools(taus):
    y = np.random.default_rng(1).normal(size=3000) * 1e-3 + 2.5
    t_ref, ad_ref, _, n_ref = allantools.oadev(y, rate=100.0, data_type="freq", taus=taus)
    grid = {"octave": "octave", "decade": "decade", "all": "all"}[taus]
    tab = allan_variance(y, 0.01, grid=grid)
    common, i, j = np.intersect1d(np.round(tab.tau, 9), np.round(t_ref, 9), return_indices=True)
    assert common.size >= 0.9 * t_ref.size
    np.testing.assert_allclose(tab.adev[i], ad_ref[j], rtol=1e-10 if taus != "all" else 1e-7)
    np.testing.assert_array_equal(tab.n_terms[i], n_ref[j])


def test_nonoverlapping_equals_allantools_adev():
    y = np.random.default_rng(2).normal(size=2000)
    t_ref, ad_ref, _, _ = allantools.adev(y, rate=10.0, data_type="freq", taus="octave")
    tab = allan_variance(y, 0.1, estimator="nonoverlapping", grid="octave")
    k = min(tab.tau.size, t_ref.size)
    np.testing.assert_allclose(tab.adev[:k], ad_ref[:k], rtol=1e-10)


def test_all_tau_uses_the_fast_sums():
    rng = np.random.default_rng(3)
    y = np.cumsum(rng.normal(size=4000)) * 0.01 + rng.normal(size=4000) + 1e-3 * np.arange(4000)
    th = integrated(y, 0.01)
    direct = _second_difference_sums(th, np.arange(1, 2001))
    np.testing.assert_allclose(second_difference_sums_all(th, 2000), direct, rtol=1e-7)


def test_hand_computed_clusters():
    # errata 5 and 6: sigma^2 = (x_i - x_{i-1})^2 / 2 per pair; the cluster formula divides by
    # 2 (n_c - 1) over the n_c - 1 differences of successive cluster means
    y = np.array([1.0, 3.0, 2.0, 6.0, 4.0, 4.0, 7.0])
    m1 = allan_variance(y, 1.0, estimator="nonoverlapping", m=[1])
    assert m1.avar[0] == pytest.approx(np.sum(np.diff(y) ** 2) / (2 * 6))
    m2 = allan_variance(y, 1.0, estimator="nonoverlapping", m=[2])  # means 2, 4, 4 (7 dropped)
    assert m2.avar[0] == pytest.approx(((4 - 2) ** 2 + (4 - 4) ** 2) / (2 * (3 - 1)) / 1.0)
    assert m2.n_clusters[0] == 3 and m2.n_terms[0] == 2
    ov = allan_variance(y, 1.0, m=[2])  # overlapping: means 2, 2.5, 4, 5, 4, 5.5
    means = np.convolve(y, [0.5, 0.5], "valid")
    want = np.mean((means[2:] - means[:-2]) ** 2) / 2
    assert ov.avar[0] == pytest.approx(want)
    assert allan_variance(y, 1.0, m=[1]).avar[0] == pytest.approx(m1.avar[0])  # M = 1: equal


def test_ramp_and_white_self_checks():
    tau0, R = 0.5, 2e-3
    y = R * tau0 * np.arange(5000)
    tab = allan_variance(y, tau0, grid="decade")
    np.testing.assert_allclose(tab.avar, R**2 * tab.tau**2 / 2, rtol=1e-9)
    w = np.random.default_rng(4).normal(0, 0.3, 200000)
    tab = allan_variance(w, 1.0)
    ok = tab.n_clusters >= 9
    rel = np.abs(tab.avar[ok] * tab.m[ok] / 0.09 - 1)
    assert np.all(rel < 3 * np.sqrt(2.0 / (tab.n_clusters[ok] - 1)))


def test_guards():
    with pytest.raises(ProcedureError, match="NaN"):
        allan_variance([1.0, np.nan, 2.0], 0.1)
    with pytest.raises(ProcedureError, match="unknown grid"):
        cluster_sizes(100, "weekly")
    assert cluster_sizes(90, "log10")[-1] == 10  # M_max = N / 9
    y = simulate(20000, 0.01, np.random.default_rng(0), N=1e-3)
    t = np.arange(y.size) * 0.01
    t[5000:] += 0.5  # a gap
    with pytest.raises(ProcedureError, match="sampling_gap"):
        estimate("stats.allan_variance", {"t": t, "u": y})


def test_fit_recovers_an_exact_curve():
    tau = np.logspace(-2, 4, 61)
    tab = AllanTable(tau=tau, avar=model_avar(tau, **TRUE), m=np.arange(1, 62),
                     n_clusters=np.full(61, 1000), n_terms=np.full(61, 1000),
                     estimator="overlapping", tau0=0.01, n_samples=10**7)
    f = allan_fit(tab)
    for t, v in TRUE.items():
        assert f.value[t] == pytest.approx(v, rel=1e-6), t
        assert f.status[t] == "dominant"


@pytest.mark.parametrize("term, value", [("Q", 1e-3), ("N", 1e-3), ("K", 1e-4), ("R", 1e-5)])
def test_single_term_read_offs_exact(term, value):
    tau = np.logspace(-1, 3, 41)
    read = read_offs(tau, np.sqrt(model_avar(tau, **{term: value})))
    assert read[term] == pytest.approx(value, rel=1e-9)


def test_fit_coverage_on_generated_processes():
    # 20 records of three terms: the Monte Carlo u of N, K (and Q) covers the truth at k = 2
    tr = dict(Q=2e-4, N=1e-3, K=2e-4)
    rng = np.random.default_rng(11)
    hits, n = {t: 0 for t in tr}, 20
    for i in range(n):
        y = simulate(10000, 0.01, rng, **tr)
        e = estimate("stats.allan_fit", y, sample_rate=100.0, monte_carlo=10, seed=i,
                     terms=["Q", "N", "K"])
        for t, v in tr.items():
            p = e[f"allan_{t}"]
            hits[t] += abs(p.value - v) <= 2 * p.u
    for t in tr:
        assert hits[t] >= 0.8 * n, (t, hits)


def test_short_record_says_what_it_cannot_identify():
    y = simulate(6000, 0.01, np.random.default_rng(5), **TRUE)
    e = estimate("stats.allan_fit", y, sample_rate=100.0)
    assert "dominant" in e["allan_N"].flags
    vague = [t for t in "KR" if {"not_identifiable", "present", "absent"} & set(e[f"allan_{t}"].flags)]
    assert vague == ["K", "R"]
    with pytest.raises(ProcedureError, match="6 usable"):
        estimate("stats.allan_fit", y[:40], sample_rate=100.0)


def test_names_keep_clusters_and_K_apart():
    # erratum 7: the cluster count and the random-walk coefficient are different names
    e = estimate("stats.allan_fit", simulate(5000, 0.01, np.random.default_rng(1), N=1e-3),
                 sample_rate=100.0)
    assert "allan_K" in e.parameters and "n_clusters" in e.extra["allan_dev"][0]
    assert "allan_K" not in e.extra["allan_dev"][0]


def test_psd_white_level_is_two_sided():
    sw, fs = 0.02, 50.0
    y = np.random.default_rng(6).normal(0, sw, 100000)
    w = psd_welch(y, 1 / fs)
    assert w["n_segments"] >= 8
    level = np.mean(w["psd"][5:-5])
    assert level == pytest.approx(sw**2 / fs, rel=3 / math.sqrt(w["n_segments"]))
    fit = psd_fit(w, 1 / fs)
    assert fit["value"]["N"] == pytest.approx(sw / math.sqrt(fs), rel=0.03)


def test_psd_and_allan_agree_on_N_and_K():
    tr = dict(N=1e-3, K=3e-4)
    y = simulate(150000, 0.01, np.random.default_rng(8), **tr)
    p = estimate("stats.psd_fit", y, sample_rate=100.0)
    a = estimate("stats.allan_fit", y, sample_rate=100.0, terms=["N", "K"], monte_carlo=8)
    for t in ("N", "K"):
        pp, aa = p[f"psd_allan_{t}"], a[f"allan_{t}"]
        assert abs(pp.value - aa.value) <= 3 * math.hypot(pp.u, aa.u) + 0.02 * aa.value, t
        assert abs(pp.value - tr[t]) <= 3 * pp.u + 0.03 * tr[t], t


def test_psd_reads_quantisation_at_its_value():
    """Regression: Q was read from the f^2 coefficient as if it were (2 pi)^2 tau0 Q^2 (the
    low-frequency form of the PSD), while the fitted column tends to (2 f)^2: Q came out at half
    its value, far outside its u."""
    tr = dict(Q=1e-4, N=1e-5)
    y = simulate(120000, 0.01, np.random.default_rng(11), **tr)
    q = estimate("stats.psd_fit", y, sample_rate=100.0)["psd_allan_Q"]
    assert abs(q.value - tr["Q"]) <= 3 * q.u and q.u < 0.02 * tr["Q"], q


def test_psd_tone_excluded_and_listed():
    fs, n = 100.0, 2**17
    t = np.arange(n) / fs
    y = np.random.default_rng(9).normal(0, 0.01, n) + 0.05 * np.sin(2 * np.pi * 12.5 * t)
    e = estimate("stats.psd_fit", {"t": t, "u": y})
    assert any(abs(x["f_Hz"] - 12.5) < 0.2 for x in e.extra["tones"])
    assert e["psd_allan_N"].value == pytest.approx(0.01 / math.sqrt(fs), rel=0.05)


# ------------------------------------------------------------------ row-wise stats.* ids

def test_outliers_each_extreme_decided_alone():
    # erratum 3: only the largest value is a gross error; the smallest stays
    x = [10.0, 10.1, 9.9, 10.05, 9.95, 10.02, 13.0]
    e = estimate("stats.outliers_tg", [{"x": v} for v in x])
    assert e["n_rejected"].value == 1 and e.extra["rejected"][0]["value"] == 13.0
    # erratum 1: computed, never printed intermediates: mean and s of the kept values
    kept = np.array(x[:-1])
    assert e["mean"].value == pytest.approx(kept.mean())
    assert e["s"].value == pytest.approx(kept.std(ddof=1))
    core = np.random.default_rng(2).normal(0, 1, 40)
    big = estimate("stats.outliers_3sigma", [{"x": v} for v in np.r_[core, core.mean() + 8.0]])
    assert big["n_rejected"].value == 1


def test_lsq_ids_match_the_library():
    x = np.linspace(0, 10, 12)
    y = 1.5 + 0.3 * x - 0.02 * x**2 + np.random.default_rng(3).normal(0, 0.01, 12)
    rows = [{"x": a, "y": b} for a, b in zip(x, y)]
    line = estimate("stats.lsq_line", rows)
    ref = stats.lsq_line(x, y)
    assert line["a1"].value == pytest.approx(ref["a1"]) and line["a1"].u == pytest.approx(ref["u_a1"])
    poly = estimate("stats.lsq_poly", rows, degree=2)
    assert poly["a2"].value == pytest.approx(-0.02, abs=3 * poly["a2"].u + 1e-4)
    mat = estimate("stats.lsq_matrix", [{"y": b, "x_1": 1.0, "x_2": a, "x_3": a * a}
                                        for a, b in zip(x, y)])
    assert mat["a_3"].value == pytest.approx(poly["a2"].value, rel=1e-8)


def test_a_term_the_record_cannot_show_is_never_called_dominant():
    """30 min at 10 Hz of Q, N, B plus the K and R of a 10-h test: the longest τ points scatter
    enough that K or R passes half the model there; with their Monte Carlo u they are not
    detected, so they are 'present', not 'dominant' (the old rule said dominant in 8 of 12)."""
    from stdlib_procedures.noise_sim import simulate

    true = dict(Q=1e-4, N=4.9e-4, B=2e-4, K=1.6e-5, R=3e-7)
    for seed in range(12):
        y = simulate(18000, 0.1, np.random.default_rng(seed), **true)
        e = estimate("stats.allan_fit", y, sample_rate=10.0, monte_carlo=20, seed=seed)
        for t in "KR":
            p = e[f"allan_{t}"]
            assert p.flags[0] != "dominant", (seed, t, p)
        assert e["allan_N"].flags[0] == "dominant"
