"""Magnitude limits on the elaborated steps (E259): what no run could carry out.

Each value is finite by the time it reaches a step (E112 for literals, E259 in the evaluator);
here the derived quantities are bounded: step durations finite and not negative, positive
soak and record parameters, a bounded number of samples per record, a bounded plan length.
Documented in grammar/README.md ("Limits").
"""

from __future__ import annotations

import math
from typing import Callable, Iterable

from .. import plan as P
from ..rigfile import RigFile
from ..source import Span
from .soak_model import device_of

MAX_PLAN_SECONDS = 10 * 365.25 * 86400.0  # a plan longer than ten years is a typo
MAX_RECORD_SAMPLES = 1e9  # per record: beyond it the raw data cannot be held


def _span(step) -> Span:
    w = step.where
    return Span(w.line, w.column, w.line, w.column + 1)


def _sample_rate(rig: RigFile, bindings: dict, role: str) -> float | None:
    dev = device_of(rig, bindings.get(role))
    fs = dev.envelope.get("sample_rate") if dev is not None else None
    return fs if isinstance(fs, float) and fs > 0 else None


def _problem(step, rig: RigFile, bindings: dict) -> str | None:
    if isinstance(step, P.Record):
        if not 0.0 < step.seconds < math.inf:
            return f"a record needs a positive, finite duration (got {step.seconds:g} s)"
        if step.interval is not None and not 0.0 < step.interval < math.inf:
            return f"'every' needs a positive, finite interval (got {step.interval:g} s)"
        rate = 1.0 / step.interval if step.interval else _sample_rate(rig, bindings, step.role)
        if rate is not None and step.seconds * rate > MAX_RECORD_SAMPLES:
            return (f"this record takes {step.seconds * rate:.3g} samples; at most "
                    f"{MAX_RECORD_SAMPLES:.0e} fit in one record (split it, or sample slower)")
    if isinstance(step, P.SoakUntilStable):
        for name, v in (("tolerance", step.tolerance), ("window", step.window),
                        ("timeout", step.timeout)):
            if not 0.0 < v < math.inf:
                return f"a soak needs a positive, finite {name} (got {v:g})"
    if isinstance(step, P.WaitUntil) and not 0.0 < step.timeout < math.inf:
        return f"'wait until' needs a positive, finite timeout (got {step.timeout:g} s)"
    if not 0.0 <= step.duration < math.inf:
        return (f"this step is estimated to take {step.duration:g} s; a duration must be finite "
                "and not negative")
    return None


def check_step_limits(steps: Iterable, rig: RigFile, bindings: dict,
                      sink_of: Callable[[object], object]) -> None:
    """Report each step beyond a limit, and the step at which the plan exceeds its length."""
    total = 0.0
    for step in steps:
        problem = _problem(step, rig, bindings)
        if problem:
            sink_of(step).error("E259", problem, _span(step))
            continue
        total += step.duration
        if total > MAX_PLAN_SECONDS:
            sink_of(step).error("E259", f"the plan runs longer than "
                                        f"{MAX_PLAN_SECONDS / (365.25 * 86400):.0f} years here",
                                _span(step))
            return
