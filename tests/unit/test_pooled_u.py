"""Pooled batch-means u of the rate-gyro estimators (stdlib_procedures._pooled).

Bartlett's test against scipy's, the pooled u and its dof, the fall-back to each step's own u
(Welch-Satterthwaite dof) when the steps' noise differs, the lack-of-fit test, and the t-based
coverage factor k95 every estimate carries.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from inertest_dsl.estimates import ParameterEstimate
from inertest_dsl.reduction import batch_dof, batch_samples, batch_u
from stdlib_procedures._pooled import bartlett_p, lack_of_fit, reading_u
from stdlib_procedures.gyro_hysteresis import rate_hysteresis
from stdlib_procedures.gyro_rate import rate_table

S0, U0, SIGMA = 0.5729578, 2.5, 3e-4
RATES = [0.0] + [s * math.radians(r) for r in (90, 180, 270, 360) for s in (1, -1)] + [0.0]


def _rows(rng, sigma=SIGMA, n=200, c2=0.0, loud=()):
    """Dwell rows of a linear (or c2-curved) gyro from samples reduced as the executor does."""
    rows = []
    for i, w in enumerate(RATES):
        s = sigma * (10.0 if i in loud else 1.0)
        x = U0 + S0 * w + c2 * w**2 + rng.normal(0.0, s, n)
        rows.append({"rate": w, "omega_x": w, "mounting": "up", "t": float(i), "n": n,
                     "u": float(x.mean()), "u_u": batch_u(x)})
    return rows


def test_bartlett_matches_scipy():
    rng = np.random.default_rng(1)
    samples = [rng.normal(0, s, k) for s, k in ((1.0, 12), (1.3, 20), (0.8, 15), (1.1, 30))]
    v = np.array([np.var(x, ddof=1) for x in samples])
    nu = np.array([x.size - 1 for x in samples], float)
    assert bartlett_p(v, nu) == pytest.approx(sps.bartlett(*samples).pvalue, rel=1e-10)


def test_pooled_u_rests_on_the_dof_of_all_steps():
    rows = _rows(np.random.default_rng(3))
    U = reading_u(rows, np.array([r["u_u"] for r in rows]))
    assert U.pooled and U.dof == len(rows) * batch_dof(200) == 90
    # one per-sample variance: u_i^2 m_i equal across the steps
    v = U.u**2 * np.array([batch_samples(r["n"]) for r in rows])
    assert np.ptp(v) < 1e-12 * v.max()
    assert v[0] == pytest.approx(SIGMA**2, rel=0.3)
    # without sample counts the u are of unknown origin: no pooling
    assert reading_u([{k: x for k, x in r.items() if k != "n"} for r in rows],
                     U.u) is None


def test_rate_table_outputs_carry_the_pooled_dof_and_k95():
    est = rate_table(_rows(np.random.default_rng(3)))
    for n in ("bias", "scale_factor", "scale_factor_plus", "poly_c2", "pair_scale_factor_1"):
        assert est[n].dof == 90, n
        assert est[n].k95 == pytest.approx(sps.t.ppf(0.975, 90))
    assert est.extra["reading_u"]["pooled"] and "lack_of_fit" not in est.flags
    assert est.extra["lack_of_fit"]["line"]["dof"] == 8
    # the old rule stays available: sigma-hat from the residuals on n - p dof
    rel = rate_table(_rows(np.random.default_rng(3)), weights="relative")
    assert rel["scale_factor"].dof == 8


def test_different_step_noise_keeps_each_steps_u():
    rows = _rows(np.random.default_rng(4), loud=(1, 2, 3, 4))
    est = rate_table(rows)
    assert not est.extra["reading_u"]["pooled"]
    assert any("noise differs" in w for w in est.warnings)
    # Welch-Satterthwaite over the steps' 9-dof u: more than one step's, less than all
    d = est["scale_factor"].dof
    assert 9 < d < 90, d
    assert est["scale_factor"].u == pytest.approx(
        rate_table(rows, weights="absolute")["scale_factor"].u, rel=1e-12)


def test_lack_of_fit_is_flagged_and_scales_u():
    rows = _rows(np.random.default_rng(5), c2=2e-4)
    est = rate_table(rows)
    lof = est.extra["lack_of_fit"]
    assert lof["line"]["lack_of_fit"] and lof["line"]["p"] < 0.01
    assert "lack_of_fit" in est.flags
    assert any("does not fit within the noise" in w for w in est.warnings)
    # the line's outputs fall back to the reduced chi-square on n - p dof; the polynomial fits
    assert est["scale_factor"].dof == 8
    assert not lof["polynomial"]["lack_of_fit"] and est["poly_c2"].dof == 90
    ok = rate_table(_rows(np.random.default_rng(5)))
    assert est["scale_factor"].u > 3 * ok["scale_factor"].u


def test_lack_of_fit_p_value():
    # chi^2 / nu against F(nu, dof_u) (u on finite dof), chi^2(nu) for exact u
    assert lack_of_fit(8.0, 8, 90.0) == pytest.approx(sps.f.sf(1.0, 8, 90))
    assert lack_of_fit(8.0, 8, None) == pytest.approx(sps.chi2.sf(8.0, 8))
    assert lack_of_fit(1.0, 0, 90.0) is None


def test_hysteresis_outputs_carry_the_pooled_dof():
    rng = np.random.default_rng(6)
    rows = []
    for branch, levels in (("up", (-2, -1, 0, 1, 2)), ("down", (2, 1, 0, -1, -2))):
        for k in levels:
            w = math.radians(30.0 * k)
            x = U0 + S0 * w + (1 if branch == "up" else -1) * 1e-4 + rng.normal(0, SIGMA, 200)
            rows.append({"rate": w, "omega_x": w, "branch": branch, "n": 200,
                         "u": float(x.mean()), "u_u": batch_u(x)})
    est = rate_hysteresis(rows)
    assert est["scale_factor"].dof == est["hysteresis_mean"].dof == 90
    assert est["hysteresis_mean"].value == pytest.approx(2e-4 / S0, rel=0.2)


def test_k95_of_unknown_dof_is_normal():
    assert ParameterEstimate("x", 1.0, 0.1).k95 == pytest.approx(1.959964, abs=1e-6)
    assert ParameterEstimate("x", 1.0, 0.1, dof=9.0).k95 == pytest.approx(2.262157, abs=1e-6)
