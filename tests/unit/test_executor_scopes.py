"""Run results are scoped: a procedure's inner ``cal[T]`` and the method's own ``cal`` are two
results (the run used to abort with a TypeError when both were bound), on the check side too."""

from __future__ import annotations

import pytest

from inertest_dsl.check import check_source
from inertest_dsl.estimates import Estimate
from inertest_dsl.executor import Executor, Operator
from inertest_dsl.rigfile import load_rig
from inertest_dsl.scopes import ScopedResults
from inertest_dsl.source import SourceText
from rigs.fake import FakeRig
from tests.fake_methods import fake_rig_header

OWN = "  cal = accel.tumble_2pos(head: head, meter: meter, dwell: 2 s, settle: 1 s)\n"
THERMAL = ("  tc = thermal.accel_linear(chamber: chamber, head: head, meter: meter, "
           "T_test: 45 degC, dwell: 2 s, settle: 1 s, window: 1 min)\n")


def _method(body: str) -> str:
    return fake_rig_header("scopes") + """
setup {
  mount dut on head: z along spindle, y along zero_mark
}
sequence {
""" + body + """}
criteria {
  cal.bias_x abs <= 100 V
  tc.bias_tempco_x abs <= 100 V/K
}
"""


@pytest.mark.parametrize("body", [OWN + THERMAL, THERMAL + OWN], ids=["own-first", "inner-first"])
def test_method_cal_and_inner_cal_T_are_separate_results(virtual_rig_path, body):
    res = check_source(SourceText("t.itm", _method(body)), load_rig(virtual_rig_path))
    assert res.plan is not None, res.sink.render()  # no E241 from the inner cal[T]
    r = Executor(res.plan, FakeRig.from_plan(res.plan, seed=1), Operator()).run()
    assert r.status == "completed" and r.fault is None, r.fault
    own = r.estimates["cal"]
    assert isinstance(own, Estimate) and own.procedure == "accel.tumble_2pos"
    assert r.estimates["tc"].procedure == "thermal.accel_linear"
    inner = [i for t, i, _ in r.estimate_log if t == "cal" and i is not None]
    assert len(inner) == 3  # T_H, T_test, T_H again: bound in the thermal call's own scope
    assert [v.outcome for v in r.verdicts] == ["PASS", "PASS"]
    assert "bias_x" in res.plan.outputs["cal"]


def test_scoped_results_flat_view_and_lookup():
    s, flat = ScopedResults(), {}
    s.bind(flat, 7, "cal", 298.15, "inner-25")
    assert flat == {"cal": {298.15: "inner-25"}}  # an inner name the method does not use shows
    s.bind(flat, None, "cal", None, "own")
    s.bind(flat, 7, "cal", 318.15, "inner-45")  # no TypeError, and the method keeps its name
    assert flat == {"cal": "own"}
    assert s.lookup("cal", [7, None]) == {298.15: "inner-25", 318.15: "inner-45"}
    assert s.lookup("cal", [None]) == "own" and s.lookup("nope", [7, None]) is None
    assert s.of(7, "cal") == [(298.15, "inner-25"), (318.15, "inner-45")]
