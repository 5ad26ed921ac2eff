"""``parallel`` and ``during`` on the check side: branches in the plan, their time line, the
conflicts E340/E341, the during rules E342/E343, and W257 where the block runs in order."""

from __future__ import annotations

from pathlib import Path

import pytest

from inertest_dsl import plan as P
from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

ROOT = Path(__file__).resolve().parents[2]
VIRTUAL = load_rig(ROOT / "examples" / "rigs" / "virtual.toml")
HEAD = '''method "parallel"
version 1.0.0
purpose "combined loads"
dut gyro {
  model "RG-1"
  serial "1"
}
rig {
  table     : rate_table
  table2    : rate_table
  chamber   : climatic_chamber
  coils     : helmholtz
  arm       : centrifuge
  rate_gyro : channel
  hgmeter   : channel
}
setup {
  mount dut on table: x along spindle, y along north
}
'''
BODY0 = HEAD.count("\n") + 2  # line of the first sequence statement


def check(*lines: str):
    text = HEAD + "sequence {\n" + "".join(f"  {ln}\n" for ln in lines) + "}\n"
    return check_source(SourceText("p.itm", text), VIRTUAL)


def codes(res) -> list[str]:
    return [d.code for d in res.sink.items]


def only(res, code: str):
    found = [d for d in res.sink.items if d.code == code]
    assert found, res.sink.render()
    return found[0]


def test_branches_start_together_and_the_block_ends_with_the_last():
    res = check("parallel {", "  table.rate 100 deg/s", "  chamber.temperature 40 degC",
                "  during coils.field 0.5 mT along x {", "    wait 30 s", "  }", "}", "wait 1 s")
    assert res.plan is not None and "W257" not in codes(res), res.sink.render()
    seq = res.plan.sequence
    assert [s.op for s in seq] == ["parallel", "rate", "temperature", "excite", "wait", "excite",
                                   "join", "wait"]
    begin, rate, temp, field, _, _, join, wait = seq
    assert begin.branches == [1, 1, 3]
    assert rate.t_start == temp.t_start == field.t_start == begin.t_start
    assert join.t_start == pytest.approx(max(rate.t_start + rate.duration, field.t_start + 30.0))
    assert wait.t_start == join.t_start
    assert res.plan.duration == pytest.approx(join.t_start + 1.0)


def test_a_branch_is_a_statement_its_steps_in_order():
    res = check("parallel {", "  during coils.field 0.5 mT along x {", "    wait 20 s", "  }",
                "  for r in [10 deg/s, 20 deg/s] {", "    table.rate r for 5 s", "  }", "}")
    assert res.plan is not None, res.sink.render()
    seq = res.plan.sequence
    assert seq[0].branches == [3, 2]  # field, wait, off | rate, rate
    assert seq[2].t_start == seq[1].t_start + seq[1].duration  # in order within a branch
    assert seq[4].t_start == seq[0].t_start  # the second branch starts with the block


def test_one_branch_or_none_is_a_plain_block():
    plain = check("table.rate 10 deg/s", "wait 2 s")
    one = check("parallel {", "  table.rate 10 deg/s", "}", "wait 2 s")
    assert one.plan is not None and not one.sink.items
    assert [s.op for s in one.plan.sequence] == [s.op for s in plain.plan.sequence]
    assert one.plan.duration == plain.plan.duration


def test_E340_two_branches_one_device():
    d = only(check("parallel {", "  table.rate 10 deg/s", "  table.stop", "}"), "E340")
    assert d.span.line == BODY0 + 2 and "line %d" % (BODY0 + 1) in d.message
    assert "'table'" in d.message and "rt1" in d.message


def test_E340_waiting_on_a_device_another_branch_commands():
    d = only(check("parallel {", "  table2.rate 10 deg/s", "  wait until table2.rate_stable timeout 30 s",
                   "}"), "E340")
    assert "table2" in d.message


def test_E341_record_while_the_carrier_moves():
    d = only(check("parallel {", "  table.rate 50 deg/s", "  record rate_gyro for 10 s as r",
                   "}"), "E341")
    assert d.span.line == BODY0 + 2 and "carries the DUT" in d.message
    # the same record beside a chamber ramp and a field is fine
    res = check("parallel {", "  chamber.temperature 30 degC", "  coils.field 0.2 mT along z",
                "  record rate_gyro for 10 s as r", "}")
    assert res.plan is not None, res.sink.render()


@pytest.mark.parametrize("inner,why", [
    ('prompt "look"', "operator step"),
    ("x = gyro.rate_table(table: table, gyro: rate_gyro)", "calls a procedure"),
    ("record rate_gyro for 5 s as r", "both record"),
])
def test_W257_blocks_that_run_in_order_plan_as_a_plain_block(inner, why):
    other = "record rate_gyro for 5 s as q" if "both" in why else "chamber.temperature 30 degC"
    res = check("parallel {", f"  {other}", f"  {inner}", "}")
    d = only(res, "W257")
    assert d.severity == "warning" and why in d.message and d.span.line == BODY0
    ops = [s.op for s in res.plan.sequence] if res.plan else []
    assert "parallel" not in ops and "join" not in ops


def test_W257_nested_parallel_runs_in_order_inside_its_branch():
    res = check("parallel {", "  parallel {", "    coils.field 0.1 mT along x",
                "    chamber.temperature 30 degC", "  }", "  table2.rate 10 deg/s", "}")
    d = only(res, "W257")
    assert d.span.line == BODY0 + 1 and "inside a branch" in d.message
    assert res.plan.sequence[0].branches == [2, 1]


def test_E342_during_body_commands_its_device():
    d = only(check("during coils.field 0.5 mT along x {", "  coils.field 0.1 mT along y", "}"),
             "E342")
    assert d.span.line == BODY0 and "coils" in d.message


def test_E343_during_needs_a_held_load():
    d = only(check("during table2.move 90 deg {", "  wait 1 s", "}"), "E343")
    assert d.span.line == BODY0 and "holds a load" in d.message


def test_during_a_rate_or_spin_ends_with_the_axis_stopped():
    res = check("during table2.rate 100 deg/s {", "  during coils.field 0.5 mT along x {",
                "    wait 10 s", "  }", "}")
    assert res.plan is not None, res.sink.render()
    ops = [(s.op, getattr(s, "role", None), getattr(s, "kind", None)) for s in res.plan.sequence]
    assert ops == [("rate", "table2", None), ("excite", "coils", "field"), ("wait", None, None),
                   ("excite", "coils", "off"), ("stop", "table2", None)]
    assert isinstance(res.plan.sequence[-1], P.StopAxis)
