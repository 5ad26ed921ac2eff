"""Criteria through a validator registry, marginal bands, simple and guard-banded decisions.

A validator maps (value, u, args) to the acceptance interval(s): the outer *limit* interval and
an inner *pass* interval (the marginal band lies between them). The decision rule then places
the value (simple) or the value ± k·u (guard band, ACC-02) against those intervals.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from .plan import CriterionSpec

Interval = tuple[float, float]
Validator = Callable[[CriterionSpec], tuple[Interval, Interval | None]]
_VALIDATORS: dict[str, Validator] = {}


def register_validator(name: str) -> Callable[[Validator], Validator]:
    """Register ``fn(criterion) -> (limits, pass_band or None)`` as validator ``name``.

    ``CriterionSpec.validator`` names a registered validator; an unregistered name evaluates
    to ``ERROR`` ("unknown validator"), never to an exception.
    """

    def deco(fn: Validator) -> Validator:
        _VALIDATORS[name] = fn
        return fn

    return deco


def validators() -> list[str]:
    return sorted(_VALIDATORS)


@register_validator("within")
def _within(c: CriterionSpec):
    n, tol = c.args["nominal"], c.args["tolerance"]
    inner = (n - c.marginal, n + c.marginal) if c.marginal is not None else None
    return (n - tol, n + tol), inner


@register_validator("within_percent")
def _within_pct(c: CriterionSpec):
    n, frac = c.args["nominal"], c.args["fraction"]
    half = abs(n) * frac
    inner = None
    if c.marginal is not None:
        m = abs(n) * c.marginal
        inner = (n - m, n + m)
    return (n - half, n + half), inner


@register_validator("abs_le")
def _abs_le(c: CriterionSpec):
    lim = c.args["limit"]
    inner = (-c.marginal, c.marginal) if c.marginal is not None else None
    return (-lim, lim), inner


@register_validator("between")
def _between(c: CriterionSpec):
    lo, hi = c.args["low"], c.args["high"]
    inner = (lo + c.marginal, hi - c.marginal) if c.marginal is not None else None
    return (lo, hi), inner


@register_validator("le")
def _le(c: CriterionSpec):
    lim = c.args["limit"]
    inner = (-math.inf, c.marginal) if c.marginal is not None else None
    return (-math.inf, lim), inner


@register_validator("ge")
def _ge(c: CriterionSpec):
    lim = c.args["limit"]
    inner = (c.marginal, math.inf) if c.marginal is not None else None
    return (lim, math.inf), inner


@dataclass(frozen=True)
class Verdict:
    """One evaluated criterion."""

    text: str
    target: str
    index: float | str | None
    parameter: str
    value: float | None
    u: float | None
    limits: Interval
    pass_band: Interval | None
    rule: str
    k: float
    outcome: str  # PASS | MARGINAL | FAIL | ERROR
    reason: str = ""


def _inside(a: float, b: float, iv: Interval) -> bool:
    return iv[0] <= a and b <= iv[1]


def evaluate(c: CriterionSpec, value: float | None, u: float | None, rule: str,
             k: float) -> Verdict:
    """Decide one criterion. ``guard_band``: accept only if value ± k·u lies inside."""
    try:
        limits, inner = _VALIDATORS[c.validator](c)
    except KeyError:
        return Verdict(c.text, c.target, c.index, c.parameter, value, u, (math.nan, math.nan),
                       None, rule, k, "ERROR", f"unknown validator '{c.validator}'")
    if value is None or not math.isfinite(value):
        return Verdict(c.text, c.target, c.index, c.parameter, value, u, limits, inner, rule, k,
                       "ERROR", "the result was not computed")
    half = k * (u or 0.0) if rule == "guard_band" else 0.0
    lo, hi = value - half, value + half
    if _inside(lo, hi, inner if inner is not None else limits):
        outcome = "PASS"
    elif _inside(lo, hi, limits):
        outcome = "MARGINAL"
    elif rule == "guard_band" and _inside(value, value, limits):
        outcome = "MARGINAL"  # ACC-02 'indeterminate': inside, but not by k·u
    else:
        outcome = "FAIL"
    return Verdict(c.text, c.target, c.index, c.parameter, value, u, limits, inner, rule, k,
                   outcome)


def overall(verdicts: list[Verdict]) -> str:
    if not verdicts:
        return "NONE"
    order = {"PASS": 0, "MARGINAL": 1, "FAIL": 2, "ERROR": 3}
    return max((v.outcome for v in verdicts), key=lambda o: order[o])
