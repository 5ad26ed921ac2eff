"""Exact gradients of the g-drift and rate-table gyro estimators: every output of
imu.gyro_g_drift_8pos, imu.gyro_g2_drift_11pos (both solutions) and imu.gyro_triad_rates
(the per-series S columns when the bias depends on the mounting; not the per-series biases)
declares its gradient; values are identical to those without it and the covariance equals the one from
central differences."""

from __future__ import annotations

import numpy as np
import pytest

from stdlib_procedures import _result
from stdlib_procedures._rows import OMEGA_E
from stdlib_procedures.imu_gdrift import gyro_g2_drift_11pos, gyro_g_drift_8pos
from stdlib_procedures.imu_gyro import gyro_triad_rates

G, LAT = 9.81, np.radians(50.45)
POS = [("A", a) for a in (0, 90, 180, 270, 45)] + [("B", a) for a in (0, 90, 180, 270, 45)] \
    + [("B", 0, "yes"), ("C", 45)]


def _s(rng):
    return 0.57 * np.eye(3) + rng.uniform(-5e-4, 5e-4, (3, 3))


def _static_rows(rng, S):
    from stdlib_procedures._rows import angular_rate, specific_force

    rows = [{"mounting": p[0], "angle": np.radians(p[1]), **({"closure": p[2]} if len(p) > 2
                                                             else {})} for p in POS]
    f = specific_force(rows, "t", G)
    w = angular_rate(rows, "t", LAT)
    B, Mg, L, N = (rng.uniform(-1e-3, 1e-3, 3), rng.uniform(-1e-4, 1e-4, (3, 3)),
                   rng.uniform(-1e-5, 1e-5, (3, 3)), rng.uniform(-1e-5, 1e-5, (3, 3)))
    q = np.column_stack([f[:, 0] * f[:, 1], f[:, 1] * f[:, 2], f[:, 2] * f[:, 0]])
    U = B + w @ S.T + f @ Mg.T + q @ L.T + f**2 @ N.T + rng.normal(0, 1e-5, (len(rows), 3))
    for r, u in zip(rows, U):
        for j, a in enumerate("xyz"):
            r[f"gyro_{a}"], r[f"gyro_{a}_u"] = float(u[j]), 1e-5 * (1 + 0.3 * rng.random())
    return rows


def _fixed(S, u=1e-6):
    return {(f"scale_factor_{a}" if a == b else f"cross_coupling_{a}{b}"): (S[i, k], u)
            for i, a in enumerate("xyz") for k, b in enumerate("xyz")}


def _without_jac(monkeypatch):
    orig = _result.Builder.out

    def out(self, name, unit, func, flags=(), jac=None):
        return orig(self, name, unit, func, flags,
                    jac=None if not isinstance(func, (int, np.integer)) else jac)

    monkeypatch.setattr(_result.Builder, "out", out)
    monkeypatch.setattr(_result.Builder, "replace_out",
                        lambda self, name, func, jac=None: _REPLACE(self, name, func, None))


_REPLACE = _result.Builder.replace_out


def _compare(run, monkeypatch, numeric_ok: tuple[str, ...] = ()):
    missing: list[str] = []
    orig = _result.Builder.estimate

    def estimate(self, *a, **kw):
        missing.extend(o[0] for o, j in zip(self._outs, self._jacs) if j is None)
        return orig(self, *a, **kw)

    with monkeypatch.context() as m:
        m.setattr(_result.Builder, "estimate", estimate)
        exact = run()
    missing = [n for n in missing if not n.startswith(numeric_ok)]
    assert not missing, missing          # every output declares its gradient
    with monkeypatch.context() as m:
        _without_jac(m)
        numeric = run()
    assert list(exact.parameters) == list(numeric.parameters)
    for n, p in exact.parameters.items():
        assert p.value == numeric[n].value, n
    np.testing.assert_allclose(exact.covariance, numeric.covariance, rtol=2e-5,
                               atol=1e-9 * np.abs(np.diag(exact.covariance)).max())


@pytest.mark.parametrize("solution", ["closed_form", "lsq"])
def test_gdrift_outputs_have_exact_gradients(monkeypatch, solution):
    rng = np.random.default_rng(3)
    S = _s(rng)
    rows = _static_rows(rng, S)
    kw = dict(fixed=_fixed(S), gravity=G, latitude=LAT, solution=solution)
    eight = [r for r in rows if r["mounting"] != "C" and r["angle"] != np.radians(45)]
    _compare(lambda: gyro_g_drift_8pos(eight, **kw), monkeypatch)
    _compare(lambda: gyro_g2_drift_11pos(rows, **kw), monkeypatch)


def test_rate_table_outputs_have_exact_gradients(monkeypatch):
    rng = np.random.default_rng(5)
    S = _s(rng)
    rows = []
    for m, a in enumerate("xyz"):
        for rate in (1.2, -1.2, 3.6, -3.6):
            w = np.zeros(3)
            w[m] = rate + OMEGA_E * np.sin(LAT)
            u = 2e-3 * (m - 1) + S @ w + rng.normal(0, 1e-5, 3)   # the bias depends on m
            rows.append({"axis": a, "rate": rate, **{f"gyro_{c}": float(u[j]) for j, c
                                                     in enumerate("xyz")},
                         **{f"gyro_{c}_u": 1e-5 * (1 + 0.3 * rng.random()) for c in "xyz"}})
    est = gyro_triad_rates(rows, latitude=LAT, rate_scale_u=1e-5)
    assert "bias_depends_on_mounting" in est.flags and est.extra["s_from_series"]
    for i, a in enumerate("xyz"):   # the per-series S columns ignore the offsets
        assert est[f"scale_factor_{a}"].value == pytest.approx(S[i, i], abs=5 * est[
            f"scale_factor_{a}"].u)
    # bias_series_* keep central differences (their u is pinned by the frozen results)
    _compare(lambda: gyro_triad_rates(rows, latitude=LAT, rate_scale_u=1e-5), monkeypatch,
             numeric_ok=("bias_series_",))
