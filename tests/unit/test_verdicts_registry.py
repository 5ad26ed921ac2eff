"""The criteria validator registry is open: a registered validator is what a criterion uses,
through the executor too; an unregistered one is an ERROR verdict, not an exception."""

from __future__ import annotations

import math

from inertest_dsl import verdicts
from inertest_dsl.plan import CriterionSpec, Where
from inertest_dsl.verdicts import evaluate

W = Where(file="t.itm", line=1, column=1)


def test_a_registered_validator_decides(monkeypatch):
    monkeypatch.setattr(verdicts, "_VALIDATORS", dict(verdicts._VALIDATORS))

    @verdicts.register_validator("positive")
    def _positive(c):
        return (0.0, math.inf), None

    c = CriterionSpec(where=W, text="p > 0", target="cal", parameter="p", validator="positive",
                      args={})
    assert evaluate(c, 1.0, 0.1, "simple", 2.0).outcome == "PASS"
    assert evaluate(c, -1.0, 0.1, "simple", 2.0).outcome == "FAIL"
    assert evaluate(c, 0.1, 0.1, "guard_band", 2.0).outcome == "MARGINAL"
    # a plan that names it round-trips through JSON (a stored plan, a resumed run)
    assert CriterionSpec.model_validate_json(c.model_dump_json()).validator == "positive"
    assert "positive" in verdicts.validators()


def test_an_unregistered_validator_is_an_error_verdict():
    c = CriterionSpec(where=W, text="?", target="cal", parameter="p", validator="nowhere",
                      args={})
    v = evaluate(c, 1.0, 0.1, "simple", 2.0)
    assert v.outcome == "ERROR" and "unknown validator 'nowhere'" in v.reason
