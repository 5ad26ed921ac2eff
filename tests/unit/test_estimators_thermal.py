"""thermal.accel_linear, thermal.accel_piecewise, thermal.accel_cubic (derived estimators)."""

import numpy as np
import pytest

from inertest_dsl.errors import ProcedureError
from inertest_dsl.estimates import Estimate, ParameterEstimate, estimator

TH = 298.15


def inner(b, k, ub=1e-5, uk=1e-6, T_dut=None, extra_ch=False):
    P = {"bias_x": ParameterEstimate("bias_x", b, ub, "V"),
         "scale_factor_x": ParameterEstimate("scale_factor_x", k, uk, "V/(m/s^2)"),
         "bias_in_x": ParameterEstimate("bias_in_x", b / k, ub, "m/s^2")}
    if extra_ch:
        P["bias_y"] = ParameterEstimate("bias_y", -b, ub, "V")
        P["scale_factor_y"] = ParameterEstimate("scale_factor_y", 2 * k, uk, "V/(m/s^2)")
    return Estimate("accel.tumble_2pos", P, extra={"T_dut": T_dut} if T_dut is not None else {})


def run(pid, est, **kw):
    return estimator(pid).func(est, **kw)


def test_linear_recovers_truth_and_two_point_u():
    a, beta = 2e-4, 1.5e-5
    pts = {TH: inner(0.01, 0.5), TH + 40: inner(0.01 + a * 40, 0.5 + beta * 40)}
    e = run("thermal.accel_linear", pts, T_u=0.0)
    assert e["bias_tempco_x"].value == pytest.approx(a, rel=1e-9)
    assert e["scale_factor_tempco_x"].value == pytest.approx(beta, rel=1e-9)
    assert e["scale_factor_tempco_rel_x"].value == pytest.approx(beta / 0.5, rel=1e-9)
    assert e["bias_x"].value == pytest.approx(0.01, rel=1e-9)
    assert e["bias_tempco_x"].u == pytest.approx(np.sqrt(2) * 1e-5 / 40, rel=1e-6)
    # temperature term |alpha| u(dT)/|dT| with both temperatures measured
    e2 = run("thermal.accel_linear", pts, T_u=0.5)
    assert e2["bias_tempco_x"].u == pytest.approx(np.hypot(np.sqrt(2) * 1e-5 / 40,
                                                         a * np.sqrt(2) * 0.5 / 40), rel=1e-4)


def test_linear_uses_T_dut_and_repeats_and_hysteresis():
    a = 2e-4
    pts = [((TH, 0), inner(0.01 + a * 0.3, 0.5, T_dut=TH + 0.3)),
           ((TH + 40, 1), inner(0.01 + a * 39.2, 0.5, T_dut=TH + 39.2)),
           ((TH, 2), inner(0.01 + a * -0.2, 0.5, T_dut=TH - 0.2))]
    e = run("thermal.accel_linear", pts, T_u=0.0)
    assert e["bias_tempco_x"].value == pytest.approx(a, rel=1e-9)
    assert "thermal_hysteresis_or_drift" not in e.flags
    pts[2] = ((TH, 2), inner(0.01 + 1e-3, 0.5, T_dut=TH))
    assert "thermal_hysteresis_or_drift" in run("thermal.accel_linear", pts).flags


def test_linear_multichannel_suffixes_and_guards():
    pts = {TH: inner(0.01, 0.5, extra_ch=True), TH - 30: inner(0.01 - 3e-3, 0.49, extra_ch=True)}
    e = run("thermal.accel_linear", pts, T_u=0.0)
    assert e["bias_tempco_x"].value == pytest.approx(1e-4, rel=1e-9)
    assert e["bias_tempco_y"].value == pytest.approx(-1e-4, rel=1e-9)
    assert e["scale_factor_tempco_rel_y"].value == pytest.approx((0.98 - 1.0) / -30 / 1.0, rel=1e-9)
    with pytest.raises(ProcedureError, match=">= 10 K"):
        run("thermal.accel_linear", {TH: inner(0.01, 0.5), TH + 5: inner(0.01, 0.5)})
    with pytest.raises(ProcedureError, match="two or more distinct"):
        run("thermal.accel_linear", {TH + 20: inner(0.01, 0.5)})
    with pytest.raises(ProcedureError, match="Estimate"):
        run("thermal.accel_linear", {TH: 1.0, TH + 20: 2.0})


def pw_points(a1, a2, b1, b2, temps=(TH, TH - 40, TH, TH + 50, TH)):
    out = []
    for i, T in enumerate(temps):
        dT = T - TH
        out.append(((T, i), inner(0.01 + a1 * min(dT, 0) + a2 * max(dT, 0),
                                  0.5 * (1 + b1 * min(dT, 0) + b2 * max(dT, 0)))))
    return out


def test_piecewise_recovers_signed_slopes():
    a1, a2, b1, b2 = 1e-4, 3e-4, -50e-6, 80e-6
    e = run("thermal.accel_piecewise", pw_points(a1, a2, b1, b2), T_u=0.0)
    assert e["bias_tempco_below_x"].value == pytest.approx(a1, rel=1e-9)
    assert e["bias_tempco_above_x"].value == pytest.approx(a2, rel=1e-9)
    assert e["scale_factor_tempco_rel_below_x"].value == pytest.approx(b1, rel=1e-9)
    assert e["scale_factor_tempco_rel_above_x"].value == pytest.approx(b2, rel=1e-9)
    assert e["scale_factor_x"].value == pytest.approx(0.5, rel=1e-9)


def test_piecewise_printed_lower_segment_formula_has_wrong_sign():
    """Erratum eq. 2.83: beta_1 = (k(T1) - k_H) / (dT1 k_H) with dT1 = T_H - T1."""
    b1 = -50e-6
    pts = pw_points(1e-4, 3e-4, b1, 80e-6)
    kH = pts[0][1]["scale_factor_x"].value
    T1, k1 = pts[1][0][0], pts[1][1]["scale_factor_x"].value
    printed = (k1 - kH) / ((TH - T1) * kH)
    assert printed == pytest.approx(-b1, rel=1e-9)     # opposite sign
    e = run("thermal.accel_piecewise", pts, T_u=0.0)
    assert np.sign(e["scale_factor_tempco_rel_below_x"].value) == np.sign(b1) != np.sign(printed)


def test_piecewise_guards_and_segment_nonlinearity():
    with pytest.raises(ProcedureError, match="below and one above"):
        run("thermal.accel_piecewise", pw_points(1e-4, 3e-4, 0, 0, temps=(TH, TH + 20, TH + 40)))
    temps = (TH, TH - 20, TH - 40, TH - 60, TH, TH + 30)
    pts = []
    for i, T in enumerate(temps):
        dT = T - TH
        pts.append(((T, i), inner(0.01 + 1e-4 * dT + 1e-6 * dT**2, 0.5)))
    assert "nonlinear_within_segment" in run("thermal.accel_piecewise", pts, T_u=0.0).flags


def test_cubic_recovers_and_degree_selection():
    c = [0.01, 1e-4, -2e-6, 3e-8]
    temps = TH + np.array([-60, -40, -20, 0, 20, 40, 60.0])
    pts = {T: inner(np.polyval(c[::-1], T - TH), 0.5 + 1e-5 * (T - TH)) for T in temps}
    e = run("thermal.accel_cubic", pts, T_u=0.0)
    for k in range(4):
        assert e[f"tempco_poly_bias_x_{k}"].value == pytest.approx(c[k], rel=1e-9)
    assert e["tempco_poly_scale_factor_x_1"].value == pytest.approx(1e-5, rel=1e-9)
    assert e.extra["validity_range"] == (temps.min(), temps.max())
    rng = np.random.default_rng(3)
    pts = {T: inner(np.polyval(c[::-1], T - TH) + rng.normal(0, 1e-5),
                    0.5 + 1e-5 * (T - TH) + rng.normal(0, 1e-6)) for T in temps}
    e = run("thermal.accel_cubic", pts, T_u=0.0, select_degree=True)
    assert e.extra["degree"]["scale_factor_x"] == 1
    assert "tempco_poly_scale_factor_x_2" not in e.parameters
    assert e.extra["degree"]["bias_x"] == 3
    with pytest.raises(ProcedureError, match="at least 4 distinct"):
        run("thermal.accel_cubic", {T: inner(0.01, 0.5) for T in temps[:3]})
    A, names = estimator("thermal.accel_cubic").design(list(temps))
    assert A.shape == (7, 4) and names[0] == "tempco_poly_bias_x_0"
