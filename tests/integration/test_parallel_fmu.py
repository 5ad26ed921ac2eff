"""``parallel`` on the FMU rig: the branches share virtual time (a table rate change, a chamber
ramp and a field advance together), a record in one branch sees the other branch act during its
window, a failing branch stops the others (teardown and safe state follow), and the dry run is
bitwise reproducible for a seed."""

from __future__ import annotations

import numpy as np
import pytest

from inertest_dsl.check import check_source
from inertest_dsl.executor import Executor
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from rigs.fmu.rig import open_rig

HEAD = '''method "parallel on the FMU rig"
version 1.0.0
purpose "combined loads"
dut gyro {
  model "RG-1"
  serial "1"
}
rig {
  table     : rate_table
  chamber   : climatic_chamber
  coils     : helmholtz
  rate_gyro : channel
}
setup {
  mount dut on table: x along spindle, y along north
}
'''
TOGETHER = '''
  parallel {
    table.rate 100 deg/s
    chamber.temperature 40 degC ramp 2 K/min
    during coils.field 0.5 mT along x {
      wait 30 s
    }
  }
  record rate_gyro for 10 s as rate(rate: 100 deg/s)
'''


@pytest.fixture(scope="module")
def rig_file(virtual_rig_path):
    return load_rig(virtual_rig_path)


def _plan(rig_file, sequence: str, teardown: str = ""):
    text = HEAD + "sequence {" + sequence + "}\n" + (f"teardown {{\n{teardown}\n}}\n" if teardown else "")
    res = check_source(SourceText("p.itm", text), rig_file)
    assert res.plan is not None, res.sink.render()
    return res.plan


def _run(plan, rig_file, seed=3):
    rig = open_rig(rig_file, seed=seed, devices={b.device for b in plan.roles})
    try:
        return Executor(plan, rig).run(), rig
    finally:
        rig.close()


def _steps(r, op):
    return [s for s in r.steps if s["op"] == op]


def test_branches_advance_together_over_the_same_model_time(rig_file):
    r, _ = _run(_plan(rig_file, TOGETHER), rig_file)
    assert r.status == "completed", r.fault
    begin, join = _steps(r, "parallel")[0], _steps(r, "join")[0]
    rate, temp = _steps(r, "rate")[0], _steps(r, "temperature")[0]
    field_on, wait, field_off = _steps(r, "excite")[0], _steps(r, "wait")[0], _steps(r, "excite")[1]
    t0 = begin["t_stop"]
    assert rate["t_start"] == temp["t_start"] == field_on["t_start"] == t0
    assert rate["t_stop"] > t0 and wait["t_start"] == field_on["t_stop"]
    assert join["t_start"] == pytest.approx(field_off["t_stop"])  # the longest branch
    assert join["t_start"] - t0 < 31.0 + (rate["t_stop"] - rate["t_start"])  # not the sum
    assert wait["t_stop"] - wait["t_start"] == pytest.approx(30.0)
    # the chamber ramped meanwhile: its setpoint went out at the start, not after the field
    note = r.conditions["parallel"]["1"]
    assert note["mode"].startswith("concurrent") and note["branches"] == [1, 1, 3]
    # the step documents are numbered by the plan whatever order they ended in
    assert sorted(s["n"] for s in r.steps) == list(range(1, len(r.steps) + 1))


def test_dry_run_with_parallel_is_bitwise_reproducible(rig_file):
    plan = _plan(rig_file, TOGETHER)
    a, _ = _run(plan, rig_file, seed=5)
    b, _ = _run(plan, rig_file, seed=5)
    assert [(s["n"], s["t_start"], s["t_stop"]) for s in a.steps] == \
        [(s["n"], s["t_start"], s["t_stop"]) for s in b.steps]
    assert [x.row for x in a.readings] == [x.row for x in b.readings]
    for x, y in zip(a.readings, b.readings):
        assert all(np.array_equal(x.block.channels[k], y.block.channels[k]) for k in x.block.channels)


def test_a_record_in_one_branch_while_another_changes_the_field(rig_file):
    plan = _plan(rig_file, '''
  parallel {
    record rate_gyro for 20 s as r
    for B in [0.2 mT, 0.4 mT] {
      coils.field B along x
      wait 5 s
    }
  }
  coils.off
''')
    r, _ = _run(plan, rig_file)
    assert r.status == "completed", r.fault
    rec = _steps(r, "record")[0]
    second = _steps(r, "excite")[1]
    assert rec["t_start"] < second["t_start"] < rec["t_stop"]  # the field changed mid-record
    assert rec["t_stop"] - rec["t_start"] == pytest.approx(20.0)
    # the record's step document ended after the other branch's steps: ordered by end time
    order = [s["n"] for s in r.steps]
    assert order.index(rec["n"]) > order.index(second["n"])
    # the same record beside nothing gives the same number of samples
    assert len(r.readings[0].block.t) == 2000


def test_a_failing_branch_stops_the_others_then_teardown_and_safe_state(rig_file):
    plan = _plan(rig_file, '''
  parallel {
    during coils.field 0.5 mT along x {
      wait 1 h
    }
    for T in [40 degC] {
      chamber.temperature T ramp 1 K/min
      chamber.soak until stable within 0.01 K over 10 min timeout 2 min
    }
  }
''', teardown="  coils.off")
    r, rig = _run(plan, rig_file)
    assert r.status == "aborted" and "soak timeout" in r.fault, r.fault
    wait = _steps(r, "wait")[0]
    assert wait["status"] == "failed" and "BranchAborted" in (wait["error"] or "") or \
        "parallel block stopped" in (wait["error"] or "")
    assert wait["t_stop"] - wait["t_start"] < 300.0  # stopped, not waited out
    assert [s["status"] for s in r.steps if s["section"] == "teardown"] == ["done"]
    assert not any(e.active for e in rig.exciters.values())
    assert "join" not in [s["op"] for s in r.steps]
