"""The spec's self-check for every stdlib estimator: noise-free readings return the truth to
about 1e-12 relative, with and without reading uncertainties, so no numerical effect (a chi2
test on rounding, a unit weight of 1 V, a series split by the sign of the rate) can change the
result. Cases (truths, plans, independent kinematics) are those of the Monte Carlo tests."""

import numpy as np
import pytest

from inertest_dsl.estimates import Estimate, ParameterEstimate, estimator
from tests.verification.test_estimators_synthetic import DERIVED, READINGS

REL = 1e-12


G = 9.80123
# size of the regressor a parameter of this unit multiplies (readings = parameter x regressor)
REGRESSOR = {"V": 1.0, "V/(m/s^2)": G, "V/(m/s^2)^2": G * G, "V/(rad/s)": 1.0}


def _close(pid, est, truth, rel=REL, ymax=0.0):
    """|error| <= rel x max(|truth|, 1e-2 x scale): the scale of a parameter's unit is its
    largest truth in that unit, 1 for angles and ratios, and the readings' size over the
    regressor's (a 3e-6 V/(m/s^2)^2 product term of 1 V readings is resolved to ~1e-18, not
    to 1e-12 of itself)."""
    for nm in truth:
        assert nm in est.parameters, (pid, nm, est.flags, est.warnings)
    scale: dict[str, float] = {}
    for nm, tv in truth.items():
        unit = est[nm].unit
        base = max(1.0 if unit in ("rad", "") else 0.0, ymax / REGRESSOR.get(unit, np.inf))
        scale[unit] = max(scale.get(unit, base), abs(tv))
    for nm, tv in truth.items():
        err = abs(est[nm].value - tv)
        tol = rel * max(abs(tv), 1e-2 * scale[est[nm].unit])
        assert err <= tol, (pid, nm, est[nm].value, tv, err, tol)


def _ymax(rows, noise):
    return max(abs(r[ch]) for r in rows for ch in noise)


@pytest.mark.parametrize("with_u", [True, False], ids=["with_u", "without_u"])
@pytest.mark.parametrize("pid", sorted(READINGS))
def test_noise_free_readings_return_the_truth(pid, with_u):
    rows, noise, truth, kw = READINGS[pid]()
    spec = estimator(pid)
    A, _ = spec.design(rows, **kw)
    if not with_u and A.shape[0] // max(len(noise), 1) <= A.shape[1] // max(len(noise), 1):
        pytest.skip("no residual degrees of freedom without reading uncertainties")
    if with_u:
        rows = [dict(r, **{ch + "_u": s for ch, s in noise.items()}) for r in rows]
    est = spec.func(rows, **kw)
    assert "bias_depends_on_mounting" not in est.flags, est.warnings
    _close(pid, est, truth, ymax=_ymax(rows, noise))


def test_gyro_rates_from_omega_columns_only():
    """15a: only omega_* columns (as the help allows): no specific force demanded, and the
    negative-rate runs are not split into extra (axis-down) series."""
    rows, noise, truth, kw = READINGS["imu.gyro_triad_rates"]()
    from tests.verification.test_estimators_synthetic import LAT, OM

    w_rows = []
    for r in rows:
        ax, rate = r["axis"], r["rate"]
        e = np.zeros(3)
        e["xyz".index(ax)] = 1.0
        # whole revolutions on a vertical table: (rate + Omega_E sin lat) along the up axis
        w = (rate + OM * np.sin(LAT)) * e
        w_rows.append({**{f"omega_{j}": w[i] for i, j in enumerate("xyz")},
                       **{k: v for k, v in r.items() if k.startswith("gyro_")},
                       **{f"gyro_{j}_u": 1e-4 for j in "xyz"}})
    est = estimator("imu.gyro_triad_rates").func(w_rows)
    assert est.extra["series"] == ["x", "y", "z"]
    _close("imu.gyro_triad_rates", est, truth, ymax=_ymax(rows, noise))


def _exact_inner(temps, funcs):
    """Exact inner results (u = 0), as from a noise-free inner procedure."""
    pts = []
    for i, T in enumerate(temps):
        ps = {nm: ParameterEstimate(nm, float(f(T)), 0.0, unit) for nm, (f, unit) in funcs.items()}
        pts.append(((T, i), Estimate("accel.tumble_2pos", ps, extra={"T_dut": T})))
    return pts


TH = 298.15


def test_cubic_degree_selection_keeps_a_true_cubic_with_exact_inner_values():
    """15b: all-zero inner u is not u = 1 V: the cubic term of a true cubic is kept."""
    c = [0.01, 1e-4, -2e-6, 3e-8]
    d = [0.5, 2e-5, 1e-7, -2e-9]
    temps = list(TH + np.array([-60, -35, -10, 0, 15, 40, 65.0]))
    pts = _exact_inner(temps, {"bias_x": (lambda T: np.polyval(c[::-1], T - TH), "V"),
                               "scale_factor_x": (lambda T: np.polyval(d[::-1], T - TH),
                                                  "V/(m/s^2)")})
    est = estimator("thermal.accel_cubic").func(pts, select_degree=True, T_u=0.0)
    assert est.extra["degree"] == {"bias_x": 3, "scale_factor_x": 3}
    truth = {**{f"tempco_poly_bias_x_{k}": c[k] for k in range(4)},
             **{f"tempco_poly_scale_factor_x_{k}": d[k] for k in range(4)}}
    _close("thermal.accel_cubic", est, truth, rel=1e-9)
    # a true quadratic selects degree 2 (the cubic term is rounding)
    pts2 = _exact_inner(temps, {"bias_x": (lambda T: np.polyval(c[2::-1], T - TH), "V"),
                                "scale_factor_x": (lambda T: 0.5 + 0 * T, "V/(m/s^2)")})
    est2 = estimator("thermal.accel_cubic").func(pts2, select_degree=True, T_u=0.0)
    assert est2.extra["degree"]["bias_x"] == 2
    assert est2.extra["degree"]["scale_factor_x"] == 1


@pytest.mark.parametrize("pid", sorted(DERIVED))
def test_noise_free_thermal_returns_the_truth(pid):
    run, truth = DERIVED[pid]()

    class NoNoise:
        def normal(self, loc, scale, size=None):
            return 0.0

    est = run(NoNoise())
    _close(pid, est, truth, rel=1e-9)


def test_gyro_bias_consistency_has_a_numerical_floor():
    """15c: noise-free runs with an axis-down series and no reading u (relative weights): the
    chi2 of rounding must not withhold the common bias (it did for 1 truth in 4)."""
    from tests.synthetic_geometry import EX, EY, EZ, N, U, rodrigues, triad
    from tests.verification.test_estimators_synthetic import LAT, OM

    ref = {"x": triad(EX, EY, U, N), "y": triad(EY, EZ, U, N), "z": triad(EZ, EX, U, N),
           "-x": triad(-EX, EY, U, N)}
    for seed in range(20):
        rng = np.random.default_rng(seed)
        S = np.diag([1.0, 1.2, 0.8]) + rng.uniform(-2e-3, 2e-3, (3, 3))
        Bw = rng.uniform(-1e-3, 1e-3, 3)
        rows = []
        for ax, C in ref.items():
            for r in (-1.0, -0.3, 0.3, 1.0):
                ts = np.arange(16) * 2 * np.pi / abs(r) / 16
                w = np.mean([(rodrigues(U, r * t) @ C).T
                             @ (OM * np.array([0, np.cos(LAT), np.sin(LAT)]) + r * U)
                             for t in ts], axis=0)
                Ug = Bw + S @ w
                rows.append({"axis": ax, "rate": r,
                             **{f"gyro_{j}": Ug[i] for i, j in enumerate("xyz")}})
        est = estimator("imu.gyro_triad_rates").func(rows, latitude=LAT)
        assert "bias_depends_on_mounting" not in est.flags, (seed, est.extra["chi2"])
        for i, j in enumerate("xyz"):
            assert abs(est[f"bias_{j}"].value - Bw[i]) <= 1e-13, (seed, j)
