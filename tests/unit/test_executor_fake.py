"""The executor's lifecycle on the pure-Python FakeRig: teardown and safe state after faults,
operator logging, soak and wait-until timeouts, the record of an aborted run, dispatch order."""

from __future__ import annotations

import json
from typing import Annotated, Literal, Union

import numpy as np
import pytest
from pydantic import Field

from inertest_dsl import plan as P
from inertest_dsl.check import check_source
from inertest_dsl.errors import RunAborted
from inertest_dsl.executor import Executor, Operator
from inertest_dsl.records import RecordDoc, write_run
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from rigs.fake import FakeRig
from tests.fake_methods import fake_rig_header

HEADER = fake_rig_header("executor lifecycle")
BASIC = HEADER + """
setup {
  prompt "Mount the AK-10 on the head"
  mount dut on head: z along spindle, y along zero_mark
  confirm "Fixture screws torqued?"
}

sequence {
  for angle in [90 deg, 270 deg, 0 deg] {
    head.move angle
    wait 1 s
    record meter for 2 s as position(angle: angle)
  }
  chamber.temperature 30 degC ramp 2 K/min
}

teardown {
  head.move 0 deg
  chamber.temperature 25 degC
}
"""


@pytest.fixture(scope="module")
def rig_file(virtual_rig_path):
    return load_rig(virtual_rig_path)


def _plan(text, rig_file):
    res = check_source(SourceText("t.itm", text), rig_file)
    assert res.plan is not None, res.sink.render()
    return res.plan


def _run(plan, **kw):
    rig = FakeRig.from_plan(plan, seed=1, **kw)
    return Executor(plan, rig, Operator(), keep_raw=True).run(), rig


def test_completed_run_calls_safe_state_once_and_teardown_once(rig_file):
    plan = _plan(BASIC, rig_file)
    r, rig = _run(plan)
    assert r.status == "completed" and r.fault is None
    assert [s["section"] for s in r.steps].count("teardown") == len(plan.teardown) == 2
    assert rig.safe_state_calls == 1
    assert rig.log[-1][0] == "safe_state"


@pytest.mark.parametrize("kind,n,section", [("mount", 1, "setup"), ("move", 2, "sequence"),
                                            ("acquire", 3, "sequence"), ("temperature", 1, "sequence")])
def test_teardown_and_safe_state_after_a_fault(rig_file, kind, n, section):
    plan = _plan(BASIC, rig_file)
    r, rig = _run(plan, faults={kind: n})
    assert r.status == "aborted"
    assert "RigError" in r.fault and f"injected fault: {kind} #{n}" in r.fault
    failed = [s for s in r.steps if s["status"] == "failed"]
    assert len(failed) == 1 and failed[0]["section"] == section
    td = [s for s in r.steps if s["section"] == "teardown"]
    assert len(td) == len(plan.teardown) and all(s["status"] == "done" for s in td)  # once
    assert rig.safe_state_calls == 1
    # nothing of the sequence after the failed step was sent
    i = r.steps.index(failed[0])
    assert all(s["section"] == "teardown" for s in r.steps[i + 1:])
    assert r.outcome == "ABORTED" and r.verdicts == []


def test_failure_in_teardown_still_calls_safe_state(rig_file):
    plan = _plan(BASIC, rig_file)
    moves = sum(s.op == "move" for s in plan.commands())
    r, rig = _run(plan, faults={"move": moves})  # the teardown's head.move 0 deg
    assert r.status == "aborted"
    assert "teardown: injected fault: move" in r.fault
    assert rig.safe_state_calls == 1
    # the teardown stops at its failed step; nothing is retried
    assert [s["section"] for s in r.steps].count("teardown") == 1


def test_failure_in_safe_state_is_reported(rig_file):
    plan = _plan(BASIC, rig_file)
    r, rig = _run(plan, faults={"safe_state": 1})
    assert r.status == "completed"
    assert "safe state: injected fault" in r.fault


def test_prompts_confirms_and_mounts_are_logged_with_answers(rig_file):
    plan = _plan(BASIC, rig_file)
    r, rig = _run(plan)
    texts = [(p["text"], p["confirm"], p["answer"]) for p in r.prompts]
    assert texts[0] == ("Mount the AK-10 on the head", False, "ok (automatic)")
    assert texts[1][1] is True and texts[1][2] == "yes (automatic)"  # the mount
    assert texts[2] == ("Fixture screws torqued?", True, "yes (automatic)")
    assert len(rig.mounts) == 1 and rig.mounts[0][0] == "head"
    np.testing.assert_allclose(rig.mounts[0][1] @ rig.mounts[0][1].T, np.eye(3), atol=1e-12)


def test_interactive_operator_declines(rig_file):
    plan = _plan(BASIC, rig_file)
    rig = FakeRig.from_plan(plan)
    op = Operator(interactive=True, assume_yes=False, ask=lambda q: "" if "[Enter]" in q else "n")
    r = Executor(plan, rig, op).run()
    assert r.status == "aborted" and "operator declined" in r.fault
    assert rig.safe_state_calls == 1


SOAK = HEADER + """
sequence {
  chamber.temperature 40 degC ramp 2 K/min
  chamber.soak until stable within 0.1 K over 2 min timeout 30 min
  record meter for 2 s as position(angle: 0 deg)
}

teardown {
  chamber.temperature 25 degC
}
"""


def test_soak_completes_on_a_responsive_chamber(rig_file):
    plan = _plan(SOAK, rig_file)
    r, rig = _run(plan, options={"ch1": {"tau": 20.0}})
    assert r.status == "completed", r.fault
    soak = next(iter(r.conditions["soaks"].values()))
    assert abs(soak["T_dut_K"] - 313.15) <= 0.1


def test_soak_timeout_aborts_and_the_record_is_written(rig_file, tmp_path):
    plan = _plan(SOAK, rig_file)
    r, rig = _run(plan, options={"ch1": {"stuck": True}})
    assert r.status == "aborted"
    assert "soak timeout" in r.fault and "not stable within 0.1 K of 40.00 degC" in r.fault
    assert "after 0.50 h" in r.fault and "DUT at 25.00 degC" in r.fault
    assert rig.safe_state_calls == 1
    assert not any(s["op"] == "record" for s in r.steps)
    folder = write_run(r, tmp_path, simulated=True, dut={"serial": "X1"})
    rec = RecordDoc.model_validate_json((folder / "record.json").read_text())
    assert rec.status == "aborted" and "soak timeout" in rec.fault
    res = json.loads((folder / "results.json").read_text())
    assert res["status"] == "aborted" and res["outcome"] == "ABORTED"
    assert rec.raw_data is None  # nothing was recorded


WAIT = HEADER + """
sequence {
  head.move 90 deg
  wait until head.settled timeout 5 s
  record meter for 1 s as position(angle: 90 deg)
}
"""


def test_wait_until(rig_file):
    plan = _plan(WAIT, rig_file)
    r, _ = _run(plan)
    assert r.status == "completed"
    r, rig = _run(plan, options={"odg5": {"settles": False}})
    assert r.status == "aborted"
    assert "wait until head.settled: timeout after 5 s" in r.fault
    w = next(s for s in r.steps if s["op"] == "wait_until")
    assert w["status"] == "failed" and 5.0 <= w["t_stop"] - w["t_start"] <= 5.2
    assert rig.safe_state_calls == 1


def test_every_step_op_has_a_handler(rig_file, monkeypatch):
    ops = {t.model_fields["op"].default for t in P.Step.__args__[0].__args__}
    plan = _plan(BASIC, rig_file)
    ex = Executor(plan, FakeRig.from_plan(plan))
    assert set(ex.handlers) == ops

    class Bogus(P._Step):
        op: Literal["bogus"] = "bogus"

    monkeypatch.setattr(P, "Step", Annotated[Union[tuple(P.Step.__args__[0].__args__) + (Bogus,)],
                                             Field(discriminator="op")])
    with pytest.raises(AssertionError, match="no handler for {'bogus'}"):
        Executor(plan, FakeRig.from_plan(plan))


def test_dispatch_order_equals_plan_order(rig_file):
    plan = _plan(BASIC, rig_file)
    r, rig = _run(plan)
    assert [s["op"] for s in r.steps] == [s.op for s in plan.commands()]
    assert [s["n"] for s in r.steps] == list(range(1, len(r.steps) + 1))
    kind_of = {"move": "move", "temperature": "temperature", "record": "acquire", "mount": "mount"}
    expected = []
    for s in plan.commands():
        if s.op == "move":
            expected.append(("move", pytest.approx(s.angle)))
        elif s.op == "temperature":
            expected.append(("temperature", pytest.approx(s.setpoint)))
        elif s.op in kind_of:
            expected.append((kind_of[s.op], None))
    got = []
    for kind, _, args in rig.commands("move", "temperature", "acquire", "mount"):
        v = args.get("angle", args.get("setpoint"))
        got.append((kind, None if v is None else v))
    assert got == expected
    t = [s["t_start"] for s in r.steps]
    assert t == sorted(t)  # virtual time never runs backwards


def test_kinematics_rows_from_measured_angles(rig_file):
    plan = _plan(BASIC, rig_file)
    r, _ = _run(plan)
    g = plan.site["gravity"]
    for rd in r.readings:  # mount S_z: f^b = g (sin theta, cos theta, 0)
        th = rd.row["angle"]
        np.testing.assert_allclose([rd.row["f_x"], rd.row["f_y"], rd.row["f_z"]],
                                   [g * np.sin(th), g * np.cos(th), 0.0], atol=1e-9)


def test_run_aborted_raised_by_a_handler_is_an_abort(rig_file, monkeypatch):
    plan = _plan(BASIC, rig_file)
    rig = FakeRig.from_plan(plan)
    ex = Executor(plan, rig)

    def boom(step):
        raise RunAborted("operator pressed stop")

    ex.handlers["wait"] = boom
    r = ex.run()
    assert r.status == "aborted" and "operator pressed stop" in r.fault
    assert rig.safe_state_calls == 1
