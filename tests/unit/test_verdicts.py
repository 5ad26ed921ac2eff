"""Validators, marginal bands and the simple / guard-band decision rules (inertest_dsl.verdicts)."""

from __future__ import annotations

import math

import pytest

from inertest_dsl.plan import CriterionSpec, Where
from inertest_dsl.verdicts import Verdict, evaluate, overall, validators

W = Where(file="t.itm", line=1, column=1)


def spec(validator, marginal=None, **args):
    return CriterionSpec(where=W, text="c", target="cal", parameter="p", validator=validator,
                         args=args, marginal=marginal)


def out(c, v, u=0.0, rule="simple", k=2.0):
    return evaluate(c, v, u, rule, k).outcome


def test_registry():
    assert validators() == ["abs_le", "between", "ge", "le", "within", "within_percent"]


def test_within():
    c = spec("within", nominal=2.5, tolerance=0.05)
    assert out(c, 2.5) == "PASS" and out(c, 2.55) == "PASS" and out(c, 2.45) == "PASS"
    assert out(c, 2.5500001) == "FAIL" and out(c, 2.449) == "FAIL"
    m = spec("within", marginal=0.04, nominal=2.5, tolerance=0.05)
    assert out(m, 2.53) == "PASS" and out(m, 2.545) == "MARGINAL" and out(m, 2.455) == "MARGINAL"
    assert out(m, 2.56) == "FAIL"
    v = evaluate(m, 2.545, 0.0, "simple", 2.0)
    assert v.limits == pytest.approx((2.45, 2.55)) and v.pass_band == pytest.approx((2.46, 2.54))


def test_within_percent():
    c = spec("within_percent", nominal=0.1, fraction=0.005, marginal=0.004)
    assert out(c, 0.1003) == "PASS" and out(c, 0.10045) == "MARGINAL" and out(c, 0.10051) == "FAIL"
    assert out(c, 0.09955) == "MARGINAL" and out(c, 0.0994) == "FAIL"
    neg = spec("within_percent", nominal=-0.1, fraction=0.01)
    assert out(neg, -0.1009) == "PASS" and out(neg, -0.1011) == "FAIL"


def test_abs_le_between_le_ge():
    a = spec("abs_le", limit=2e-4, marginal=1.5e-4)
    assert out(a, -1e-4) == "PASS" and out(a, 1.8e-4) == "MARGINAL" and out(a, -2.1e-4) == "FAIL"
    b = spec("between", low=1.0, high=2.0, marginal=0.1)
    assert out(b, 1.5) == "PASS" and out(b, 1.05) == "MARGINAL" and out(b, 1.95) == "MARGINAL"
    assert out(b, 0.99) == "FAIL" and out(b, 2.01) == "FAIL"
    le = spec("le", limit=5.0, marginal=4.0)
    assert out(le, -1e9) == "PASS" and out(le, 4.5) == "MARGINAL" and out(le, 5.1) == "FAIL"
    assert evaluate(le, 1.0, 0, "simple", 2).limits == (-math.inf, 5.0)
    ge = spec("ge", limit=5.0, marginal=6.0)
    assert out(ge, 7.0) == "PASS" and out(ge, 5.5) == "MARGINAL" and out(ge, 4.9) == "FAIL"
    assert out(spec("ge", limit=5.0), 5.0) == "PASS"


def test_guard_band_with_k():
    c = spec("within", nominal=1.0, tolerance=0.01)
    # value inside; value +- k u inside -> PASS
    assert out(c, 1.005, 0.002, "guard_band", 2.0) == "PASS"
    # inside, but not by k u: indeterminate (MARGINAL) under the guard band, PASS under simple
    assert out(c, 1.008, 0.002, "guard_band", 2.0) == "MARGINAL"
    assert out(c, 1.008, 0.002, "simple", 2.0) == "PASS"
    # k matters
    assert out(c, 1.008, 0.002, "guard_band", 0.5) == "PASS"
    assert out(c, 1.008, 0.002, "guard_band", 3.0) == "MARGINAL"
    # outside -> FAIL either way
    assert out(c, 1.011, 0.002, "guard_band", 2.0) == "FAIL"
    assert out(c, 1.011, 0.0001, "simple", 2.0) == "FAIL"
    # with a marginal band: value +- k u inside the pass band -> PASS, inside the limits -> MARGINAL
    m = spec("within", marginal=0.008, nominal=1.0, tolerance=0.01)
    assert out(m, 1.004, 0.001, "guard_band", 2.0) == "PASS"
    assert out(m, 1.007, 0.001, "guard_band", 2.0) == "MARGINAL"
    v = evaluate(m, 1.007, 0.001, "guard_band", 2.0)
    assert v.rule == "guard_band" and v.k == 2.0 and v.u == 0.001
    # u = None is treated as 0
    assert out(c, 1.009, None, "guard_band", 2.0) == "PASS"


def test_error_for_missing_or_unknown():
    c = spec("within", nominal=1.0, tolerance=0.01)
    v = evaluate(c, None, None, "simple", 2.0)
    assert v.outcome == "ERROR" and v.reason == "the result was not computed"
    assert evaluate(c, math.nan, 0.1, "guard_band", 2.0).outcome == "ERROR"
    bad = CriterionSpec.model_construct(where=W, text="c", target="cal", parameter="p",
                                        validator="nope", args={}, marginal=None)
    v = evaluate(bad, 1.0, 0.0, "simple", 2.0)
    assert v.outcome == "ERROR" and "unknown validator" in v.reason


def _v(o):
    return Verdict("t", "c", None, "p", 1.0, 0.0, (0, 1), None, "simple", 2.0, o)


def test_overall():
    assert overall([]) == "NONE"
    assert overall([_v("PASS"), _v("PASS")]) == "PASS"
    assert overall([_v("PASS"), _v("MARGINAL")]) == "MARGINAL"
    assert overall([_v("MARGINAL"), _v("FAIL"), _v("PASS")]) == "FAIL"
    assert overall([_v("FAIL"), _v("ERROR")]) == "ERROR"
