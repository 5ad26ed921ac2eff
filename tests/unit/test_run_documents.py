"""The executor's typed documents on the FakeRig: order, run id, what subscribers receive, a
failing subscriber, per-step transactions, any exception ending in teardown + safe state, an
estimator failure that keeps the data, and the open handler registry."""

from __future__ import annotations

import dataclasses
from typing import Literal

import numpy as np
import pytest

from inertest_dsl import documents as D
from inertest_dsl import plan as P
from inertest_dsl.api import run_method
from inertest_dsl.check import check_source
from inertest_dsl.dispatch import register_handler
from inertest_dsl.executor import Executor, Operator
from inertest_dsl.records import RecordDoc, ResultsDoc
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from rigs.fake import FakeRig
from tests.fake_methods import fake_rig_header

METHOD = fake_rig_header("documents") + """
setup {
  prompt "Mount the AK-10"
  mount dut on head: z along spindle, y along zero_mark
}

sequence {
  cal = accel.tumble_2pos(head: head, meter: meter, dwell: 2 s, settle: 1 s, remount: false)
  chamber.temperature 30 degC ramp 2 K/min
}

teardown {
  head.move 0 deg
}

criteria {
  cal.bias_x abs <= 20 V
}
"""


@pytest.fixture(scope="module")
def plan(virtual_rig_path):
    res = check_source(SourceText("d.itm", METHOD), load_rig(virtual_rig_path))
    assert res.plan is not None, res.sink.render()
    return res.plan


def _run(plan, subscribers=(), rig=None, **kw):
    rig = rig or FakeRig.from_plan(plan, seed=1)
    docs: list = []
    ex = Executor(plan, rig, Operator(), [docs.append, *subscribers], run_id="RID-1", **kw)
    return ex.run(), docs, rig


def test_document_stream_order_and_run_id(plan):
    r, docs, _ = _run(plan, dut={"serial": "S1"}, seed=7, operator_name="ann")
    kinds = [d.kind for d in docs]
    assert kinds[0] == "run_start" and kinds[-1] == "run_stop"
    assert all(d.run_id == "RID-1" for d in docs)
    n_steps = len(list(plan.commands()))
    steps = [d for d in docs if isinstance(d, D.StepDone)]
    assert [s.n for s in steps] == list(range(1, n_steps + 1))
    assert [s.op for s in steps] == [s.op for s in plan.commands()]
    assert kinds.count("reading") == sum(s.op == "record" for s in plan.commands()) == 2
    first_verdict = kinds.index("verdict")
    assert all(k in ("verdict", "run_stop") for k in kinds[first_verdict:])
    start = docs[0]
    assert start.dut == {"serial": "S1"} and start.seed == 7 and start.operator == "ann"
    assert start.n_steps == n_steps and start.method_sha256 == plan.method_sha256
    # every document is JSON-serialisable and validates back as the same kind
    from pydantic import TypeAdapter

    ta = TypeAdapter(D.Document)
    for d in docs:
        assert ta.validate_json(d.model_dump_json()).kind == d.kind


def test_run_result_is_built_from_the_documents(plan):
    r, docs, _ = _run(plan)
    steps = [d for d in docs if d.kind == "step_done"]
    assert r.steps == [s.model_dump(exclude={"run_id", "kind", "transactions"}) for s in steps]
    assert [rd.row for rd in r.readings] == [d.row for d in docs if d.kind == "reading"]
    est_docs = [d for d in docs if d.kind == "estimate"]
    assert [t for t, _, _ in r.estimate_log] == [d.target for d in est_docs] == ["cal"]
    assert r.estimates["cal"] is est_docs[0].live
    stop = docs[-1]
    assert (r.status, r.outcome, r.fault, r.run_id) == (stop.status, stop.outcome, stop.fault,
                                                        "RID-1")
    assert [v.outcome for v in r.verdicts] == [d.criterion.outcome for d in docs
                                               if d.kind == "verdict"] == ["PASS"]


def test_a_failing_subscriber_does_not_stop_the_run(plan):
    calls = []

    def broken(doc):
        calls.append(doc.kind)
        raise RuntimeError("disk full")

    r, docs, rig = _run(plan, subscribers=(broken,))
    assert r.status == "completed" and r.outcome == "PASS"
    assert "subscriber" in r.fault and "RuntimeError: disk full" in r.fault
    assert r.fault.count("disk full") == 1  # logged once, not once per document
    assert len(calls) == len(docs)  # it was still called with every document
    assert rig.safe_state_calls == 1


class TracingRig(FakeRig):
    """A FakeRig that keeps a transaction per command, like a driver rig."""

    def _command(self, kind, device, **args):
        super()._command(kind, device, **args)
        self.trace = getattr(self, "trace", [])
        self.trace.append({"device": device, "command": kind, "t_start": self.clock.now()})

    def transactions(self):
        return list(getattr(self, "trace", []))


def test_step_done_carries_the_transactions_of_its_step(plan):
    rig = TracingRig.from_plan(plan, seed=1)
    r, docs, _ = _run(plan, rig=rig)
    steps = [d for d in docs if d.kind == "step_done"]
    got = [t for s in steps for t in s.transactions] + docs[-1].transactions
    assert got == rig.transactions()
    moves = [s for s in steps if s.op == "move"]
    assert all([t["command"] for t in s.transactions] == ["move"] for s in moves)
    assert [t["command"] for t in docs[-1].transactions] == ["safe_state"]


@pytest.mark.parametrize("exc", [Exception("could not connect: timeout"), OSError(5, "I/O error"),
                                 ZeroDivisionError("float division by zero")])
def test_any_exception_in_a_step_ends_in_teardown_safe_state_and_a_fault(plan, exc):
    rig = FakeRig.from_plan(plan, seed=1)
    pos = rig.positioners["odg5"]
    original = pos.move_to
    n = {"k": 0}

    def move_to(angle, rate=None, axis=0):
        n["k"] += 1
        if n["k"] == 2:
            raise exc
        return original(angle, rate, axis)

    pos.move_to = move_to
    r, docs, _ = _run(plan, rig=rig)
    assert r.status == "failed"
    assert r.fault.startswith(type(exc).__name__) and str(exc) in r.fault
    failed = [s for s in r.steps if s["status"] == "failed"]
    assert len(failed) == 1 and failed[0]["op"] == "move" and type(exc).__name__ in failed[0]["error"]
    assert [s["status"] for s in r.steps if s["section"] == "teardown"] == ["done"]
    assert rig.safe_state_calls == 1 and docs[-1].kind == "run_stop"


def test_any_exception_in_safe_state_and_teardown_is_recorded(plan):
    rig = FakeRig.from_plan(plan, seed=1)
    rig.positioners["odg5"].move_to = lambda *a, **k: (_ for _ in ()).throw(OSError("bus gone"))

    def safe_state():
        rig.safe_state_calls += 1
        raise Exception("could not connect")

    rig.safe_state = safe_state
    r, _, _ = _run(plan, rig=rig)
    assert r.status == "failed"
    assert "teardown: OSError: bus gone" in r.fault
    assert "safe state: Exception: could not connect" in r.fault
    assert rig.safe_state_calls == 1


def test_an_estimator_failure_keeps_the_data(plan, tmp_path, monkeypatch):
    from inertest_dsl import estimates

    spec = estimates.estimator("accel.tumble_2pos")  # loads the registry

    def boom(rows, **kw):
        raise ValueError("singular matrix")

    monkeypatch.setitem(estimates._REGISTRY, "accel.tumble_2pos",
                        dataclasses.replace(spec, func=boom))
    rig = FakeRig.from_plan(plan, seed=1)
    docs: list = []
    r = run_method(plan, rig, dut={"serial": "E1"}, out=tmp_path, callbacks=(docs.append,))
    assert r.status == "completed"  # the sequence went on
    est = [d for d in docs if d.kind == "estimate"]
    assert len(est) == 1 and est[0].estimate is None and "ValueError: singular matrix" in est[0].error
    assert "estimate cal (accel.tumble_2pos): ValueError: singular matrix" in r.fault
    assert len(r.readings) == 2 and r.outcome == "ERROR"  # its criterion cannot pass
    rec = RecordDoc.model_validate_json((r.folder / "record.json").read_text())
    res = ResultsDoc.model_validate_json((r.folder / "results.json").read_text())
    assert rec.raw_data is not None and (r.folder / rec.raw_data.path).stat().st_size > 0
    assert "singular matrix" in rec.fault and res.criteria[0].outcome == "ERROR"


class Beep(P._Step):
    """A step class from a third party: not in the plan's union."""

    op: Literal["beep"] = "beep"
    role: str
    times: int = 1


def test_a_third_party_step_class_dispatches_through_register_handler(plan):
    heard = []

    @register_handler(Beep)
    def _beep(ex, step):
        heard.append((step.role, step.times, ex.rig.clock.now()))
        ex.rig.clock.wait(0.5 * step.times)

    where = plan.sequence[0].where
    extra = Beep(where=where, role="meter", times=3)
    p2 = plan.model_copy(update={"sequence": [*plan.sequence, extra]})
    r, docs, _ = _run(p2)
    assert r.status == "completed", r.fault
    beep = next(d for d in docs if d.kind == "step_done" and d.op == "beep")
    assert heard and heard[0][:2] == ("meter", 3)
    assert beep.status == "done" and beep.t_stop - beep.t_start == pytest.approx(1.5)


def test_an_unhandled_step_class_fails_that_step(plan):
    class Unknown(P._Step):
        op: Literal["unknown"] = "unknown"

    p2 = plan.model_copy(update={"sequence": [Unknown(where=plan.sequence[0].where),
                                              *plan.sequence]})
    r, _, rig = _run(p2)
    assert r.status == "aborted" and "no handler for step 'unknown'" in r.fault
    assert rig.safe_state_calls == 1


def test_a_signal_during_a_document_waits_until_every_subscriber_has_it(plan):
    rig = FakeRig.from_plan(plan, seed=1)
    after: list = []
    holder = {}

    def signalled(doc):  # what a SIGTERM handler does when it lands inside a subscriber
        if doc.kind == "step_done" and doc.n == 2:
            holder["ex"].interrupt("SIGTERM received")

    ex = Executor(plan, rig, Operator(), [signalled, after.append])
    holder["ex"] = ex
    r = ex.run()
    assert r.status == "aborted" and r.fault.startswith("RunInterrupted: SIGTERM received")
    steps = [d.n for d in after if d.kind == "step_done" and d.section != "teardown"]
    assert steps == [1, 2]  # the later subscriber got step 2, and step 3 never ran
    assert [d.section for d in after if d.kind == "step_done"][-1] == "teardown"
    assert rig.safe_state_calls == 1


class Swallow(P._Step):
    """A step during which a signal's raise is lost (as in a finaliser or an isinstance hook,
    where Python only prints "Exception ignored in ...")."""

    op: Literal["swallow"] = "swallow"


def test_a_signal_whose_raise_is_lost_still_stops_the_run(plan):
    @register_handler(Swallow)
    def _swallow(ex, step):
        try:
            ex.interrupt("SIGINT received")
        except KeyboardInterrupt:
            pass
        ex.rig.clock.wait(0.5)

    where = plan.sequence[0].where
    p2 = plan.model_copy(update={"sequence": [Swallow(where=where), *plan.sequence]})
    r, docs, rig = _run(p2)
    assert r.status == "aborted" and r.fault.startswith("RunInterrupted: SIGINT received")
    done = [d.op for d in docs if d.kind == "step_done" and d.section == "sequence"]
    assert done == ["swallow"]  # the sequence's own steps never ran
    assert rig.safe_state_calls == 1


def test_a_signal_during_teardown_is_noted_not_obeyed(plan):
    rig = FakeRig.from_plan(plan, seed=1)
    holder = {}

    def late(doc):
        if doc.kind == "step_done" and doc.section == "teardown":
            holder["ex"].interrupt("SIGHUP received")

    ex = Executor(plan, rig, Operator(), [late])
    holder["ex"] = ex
    r = ex.run()
    assert r.status == "completed" and "SIGHUP received during teardown" in r.fault
    assert rig.safe_state_calls == 1
