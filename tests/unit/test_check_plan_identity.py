"""The checker's fast paths produce the plan their plain formulations produce.

``P.trusted`` against pydantic's ``model_construct`` (every plan model), and the whole plan of
bench/check_speed.py's generated method against the one built with the reference pieces
(lark-tree parse, ``model_construct``, the soak model's plain window bookkeeping, every
call's design analysed), plus a
pinned digest of that plan's JSON so that any change to it is seen.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import sys
from collections import deque
from pathlib import Path

import pytest

from inertest_dsl import parse
from inertest_dsl import plan as P
from inertest_dsl.check import check_source
from inertest_dsl.check import observability as O
from inertest_dsl.check import soak_model as S
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))
from check_speed import generate  # noqa: E402

W = P.Where(file="m.itm", line=3, column=5)
STEP_CLASSES = [c for c in vars(P).values()
                if isinstance(c, type) and issubclass(c, P._Step) and c is not P._Step]

# sha256 of the generated 2 000-line method's plan JSON on examples/rigs/virtual.toml (rig path
# and hash blanked). A deliberate change to the plan, the rig's odg5/ch1/dmm1/ak10 devices or
# accel.tumble_2pos updates it: print it with
#   python -c "import tests.unit.test_check_plan_identity as t; print(t.bench_plan_digest())"
BENCH_PLAN_SHA256 = "f041d09e5357edbfef60876da7175fed06a1d10fa1547d27c24aa32fa0a5d54b"


def _same(a, b, dump: bool) -> None:
    assert type(a) is type(b)
    assert list(a.__dict__.items()) == list(b.__dict__.items())
    assert a.model_fields_set == b.model_fields_set
    assert a.__pydantic_extra__ == b.__pydantic_extra__
    assert a.__pydantic_private__ == b.__pydantic_private__
    if dump:
        assert a.model_dump_json() == b.model_dump_json()


@pytest.mark.parametrize("cls", STEP_CLASSES + [P.Where, P.CriterionSpec, P.RoleBinding],
                         ids=lambda c: c.__name__)
def test_trusted_is_model_construct(cls):
    junk = {name: f"v_{name}" for name in cls.model_fields}  # no validation: anything goes
    for values in ({}, {"where": W}, {"where": W, "section": "setup", "call": 3},
                   {"where": W, "bogus": 1}, junk):
        _same(P.trusted(cls, **values), cls.model_construct(**values), dump=False)
    for step in _small_plan().commands():
        if type(step) is cls:
            values = {k: getattr(step, k) for k in step.model_fields_set}
            _same(P.trusted(cls, **values), cls.model_construct(**values), dump=True)
    a, b = P.trusted(cls), P.trusted(cls)
    for name, f in cls.model_fields.items():
        if f.default_factory is not None:  # each instance its own container
            assert getattr(a, name) == getattr(b, name) and getattr(a, name) is not \
                getattr(b, name)


def _reference_soak(self, t, target, tolerance, window, timeout):
    """ChamberState.soak as first written: a trimmed deque, the window checked in full."""
    self.advance(t)
    dt_run = max(min(window / 20.0, 30.0), 1.0)
    dt = max(dt_run, timeout / S.MAX_POLLS)
    need = 3 if dt == dt_run else min(3, 1 + int(window / dt))
    tol_air = max(tolerance, 1.0)
    hist: deque = deque()
    elapsed = 0.0
    while True:
        hist.append((elapsed, self.nodes[-1]))
        while hist and hist[0][0] < elapsed - window:
            hist.popleft()
        if (elapsed >= window and len(hist) >= need
                and abs(self.nodes[0] - target) <= tol_air
                and all(abs(x - target) <= tolerance for _, x in hist)
                and abs(S._slope(hist)) <= S.MAX_SLOPE):
            return elapsed
        if elapsed > timeout:
            return elapsed
        self.advance(self.t + dt)
        elapsed += dt


def _checked(lines: int):
    rig = load_rig(ROOT / "examples" / "rigs" / "virtual.toml")
    res = check_source(SourceText("generated.itm", generate(lines)), rig)
    assert res.ok, res.sink.render()
    return res


def _plan_json(lines: int) -> str:
    return _checked(lines).plan.model_dump_json()


@functools.cache
def _small_plan() -> P.Plan:
    return P.Plan.model_validate_json(_plan_json(300))


def bench_plan_digest() -> str:
    """The digest BENCH_PLAN_SHA256 pins (rig file path and hash blanked)."""
    plan = P.Plan.model_validate_json(_plan_json(2000))
    blank = plan.model_copy(update={"rig_file": "", "rig_sha256": ""})
    return hashlib.sha256(blank.model_dump_json().encode()).hexdigest()


def test_bench_plan_equals_the_reference_formulation(monkeypatch):
    res = _checked(2000)
    fast, fast_obs = res.plan.model_dump_json(), json.dumps(res.observability, sort_keys=True)
    monkeypatch.setattr(P, "trusted", lambda cls, **kw: cls.model_construct(**kw))
    monkeypatch.setattr(S.ChamberState, "soak", _reference_soak)
    monkeypatch.setattr(parse, "parse_method", parse.parse_method_lark)
    monkeypatch.setattr("inertest_dsl.check.parse_method", parse.parse_method_lark)
    monkeypatch.setattr(O, "_design_key", lambda *a: None)  # every call's design analysed
    res = _checked(2000)
    assert res.plan.model_dump_json() == fast
    assert json.dumps(res.observability, sort_keys=True) == fast_obs
    assert len(res.observability) == 123
    soaks = [s for s in P.Plan.model_validate_json(fast).commands() if s.op == "soak"]
    assert soaks and all(math.isfinite(s.duration) and s.duration > s.window for s in soaks)


def test_bench_plan_is_pinned():
    assert bench_plan_digest() == BENCH_PLAN_SHA256, (
        "the plan of bench/check_speed.py's generated method changed (see BENCH_PLAN_SHA256)")
