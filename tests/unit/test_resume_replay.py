"""Resume, executor side, on the FakeRig: a run interrupted after step k and resumed from a
ResumeLog of its documents gives the same estimates as an uninterrupted run; replayed steps touch
nothing and emit nothing; the state physics needs is re-established first (restore:* steps)."""

from __future__ import annotations

import pytest

from inertest_dsl import documents as D
from inertest_dsl.check import check_source
from inertest_dsl.errors import RunAborted
from inertest_dsl.executor import Executor, Operator
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from rigs.fake import FakeRig
from tests.fake_methods import fake_rig_header

METHOD = fake_rig_header("resume") + """
setup {
  prompt "Mount the AK-10"
  mount dut on head: z along spindle, y along zero_mark
}

sequence {
  for T in [25 degC, 40 degC] {
    chamber.temperature T ramp 3 K/min
    chamber.soak until stable within 0.01 K over 2 min timeout 2 h
    cal[T] = accel.tumble_2pos(head: head, meter: meter, dwell: 2 s, settle: 1 s,
                               remount: false)
  }
  tc = thermal.accel_linear(cal, nominal: 25 degC)
}

teardown {
  head.move 0 deg
  chamber.temperature 25 degC
}
"""
OPTIONS = {"ch1": {"tau": 10.0}, "ak10": {"sigma": 0.0}}


@pytest.fixture(scope="module")
def plan(virtual_rig_path):
    res = check_source(SourceText("r.itm", METHOD), load_rig(virtual_rig_path))
    assert res.plan is not None, res.sink.render()
    return res.plan


def _rig(plan):
    return FakeRig.from_plan(plan, seed=3, options={k: dict(v) for k, v in OPTIONS.items()})


def _run(plan, rig, **kw):
    docs: list = []
    r = Executor(plan, rig, Operator(), [docs.append], **kw).run()
    return r, docs


def _interrupted(plan, k):
    """Run until step k is done, then stop (as a kill or a crash would)."""
    def progress(n, total, step, ex):
        if n == k + 1:
            raise RunAborted("interrupted")

    return _run(plan, _rig(plan), progress=progress)


def resume_log(docs, k) -> D.ResumeLog:
    """What a journal would hand back: steps 1..k done, their rows, the clock at step k."""
    start = docs[0]
    done = [d for d in docs if d.kind == "step_done" and d.status == "done" and d.n <= k]
    assert [d.n for d in done] == list(range(1, k + 1))
    return D.ResumeLog(run_id=start.run_id, method_sha256=start.method_sha256,
                       rig_sha256=start.rig_sha256, done_steps=k,
                       readings={d.n: d.row for d in docs if d.kind == "reading" and d.n <= k},
                       t_virtual=done[-1].t_stop)


def _estimates(docs):
    return {(d.target, d.index): d.live for d in docs if d.kind == "estimate" and d.live}


def _record_steps(plan):
    return [n for n, s in enumerate(plan.commands(), 1) if s.op == "record"]


@pytest.mark.parametrize("where", ["after setup", "mid call", "after first call",
                                   "mid call after a soak", "before derive"])
def test_interrupted_and_resumed_gives_the_same_estimates(plan, where):
    steps = list(plan.commands())
    rec = _record_steps(plan)
    k = {"after setup": len(plan.setup), "mid call": rec[0], "mid call after a soak": rec[2],
         "after first call": next(n for n, s in enumerate(steps, 1) if s.op == "end_call"),
         "before derive": next(n for n, s in enumerate(steps, 1) if s.op == "derive") - 1}[where]
    full, full_docs = _run(plan, _rig(plan))
    assert full.status == "completed", full.fault
    first, first_docs = _interrupted(plan, k)
    assert first.status == "aborted"
    log = resume_log(first_docs, k)
    rig = _rig(plan)
    resumed, docs = _run(plan, rig, resume=log)
    assert resumed.status == "completed", resumed.fault
    assert docs[0].resumed_from_step == k + 1 and docs[0].run_id == log.run_id
    # nothing emitted for replayed steps; every later step once
    plain = [d.n for d in docs if d.kind == "step_done" and not d.op.startswith("restore:")]
    assert plain == list(range(k + 1, len(steps) + 1))
    assert all(d.n > k for d in docs if d.kind == "reading")
    # the rig saw only the restore and the steps after k: no acquisition for replayed records
    assert len(rig.commands("acquire")) == sum(n > k for n in rec)
    # the union of both parts' estimates equals the uninterrupted run's
    got = {**{key: e for key, e in _estimates(first_docs).items()}, **_estimates(docs)}
    want = _estimates(full_docs)
    assert set(got) == set(want)
    for key, e in want.items():
        for name, p in e.parameters.items():
            q = got[key].parameters[name]
            assert q.value == pytest.approx(p.value, rel=1e-7, abs=1e-12), (key, name)
            assert q.u == pytest.approx(p.u, rel=1e-3, abs=1e-15), (key, name)


def test_restore_re_establishes_mount_setpoint_soak_and_position(plan):
    steps = list(plan.commands())
    k = _record_steps(plan)[2]  # the first record at 40 degC: after its soak
    _, first_docs = _interrupted(plan, k)
    rig = _rig(plan)
    asked = []
    op = Operator(interactive=True, assume_yes=False, ask=lambda q: asked.append(q) or "y")
    docs: list = []
    r = Executor(plan, rig, op, [docs.append], resume=resume_log(first_docs, k)).run()
    assert r.status == "completed", r.fault
    restore = [d for d in docs if d.kind == "step_done" and d.op.startswith("restore:")]
    assert [d.op for d in restore] == ["restore:mount", "restore:temperature", "restore:soak",
                                       "restore:move"]
    assert all(d.n == k and d.status == "done" for d in restore)
    assert any("Resuming the run" in q and "[y/n]" in q for q in asked)  # the mount re-confirmed
    assert not any("Mount the AK-10" in q for q in asked)  # the setup prompt is not asked again
    # the rig: mount, the 40 degC setpoint, then the head back at the last angle, then step k+1
    log = [(c, a) for c, _, a in rig.log]
    assert log[0][0] == "mount"
    assert log[1] == ("temperature", {"setpoint": pytest.approx(313.15), "ramp": pytest.approx(3 / 60)})
    last_move = [s for s in steps[:k] if s.op == "move"][-1]
    move = next(a for c, a in log if c == "move")
    assert move["angle"] == pytest.approx(last_move.angle)
    assert abs(rig.chambers["ch1"].T_out - 313.15) < 0.01  # soaked again before recording


def test_resume_without_a_reading_is_an_abort(plan):
    k = _record_steps(plan)[1]
    _, first_docs = _interrupted(plan, k)
    log = resume_log(first_docs, k).model_copy(update={"readings": {}})
    rig = _rig(plan)
    r, _ = _run(plan, rig, resume=log)
    assert r.status == "aborted" and "journal has no reading for step" in r.fault
    assert rig.safe_state_calls == 1 and not rig.commands("acquire")


def _cut(docs, k):
    """The journal of a run killed while step k + 1 ran: everything up to step k's StepDone."""
    if k == 0:
        return docs[:1]  # the RunStart alone: killed inside the very first step
    i = max(i for i, d in enumerate(docs) if d.kind == "step_done" and d.n == k)
    return docs[:i + 1]


@pytest.mark.parametrize("where", ["first step", "after the last sequence step",
                                   "inside the teardown"])
def test_a_journal_cut_in_the_teardown_or_first_step_resumes_to_the_same_estimates(plan, where):
    """The journal -> ResumeLog -> executor path for the cuts at the ends of the run: a run
    stopped in its teardown had completed its sequence, so its resume restores nothing, runs the
    whole teardown again, and the record says the run was stopped in the teardown."""
    from inertest_dsl.cli_resume import resume_log as journal_resume_log
    from inertest_dsl.record_build import RunState, sequence_steps

    n_seq, total = sequence_steps(plan), len(list(plan.commands()))
    assert total - n_seq >= 2  # the cut "inside the teardown" is after its first step
    k = {"first step": 0, "after the last sequence step": n_seq,
         "inside the teardown": n_seq + 1}[where]
    full, full_docs = _run(plan, _rig(plan))
    assert full.status == "completed", full.fault
    cut = _cut(full_docs, k)
    state = RunState()
    for d in cut:
        state.add(d)
    assert state.done_steps() == k
    log = journal_resume_log(state, n_seq)
    assert log.done_steps == min(k, n_seq)  # a teardown is never continued half-way
    rig = _rig(plan)
    resumed, docs = _run(plan, rig, resume=log)
    assert resumed.status == "completed", resumed.fault
    assert docs[0].resumed_from_step == min(k, n_seq) + 1
    steps = [d for d in docs if d.kind == "step_done"]
    if k >= n_seq:  # nothing to re-establish: the teardown sets its own state, from its start
        assert not any(d.op.startswith("restore:") for d in steps)
        assert [d.n for d in steps] == list(range(n_seq + 1, total + 1))
        assert {d.section for d in steps} == {"teardown"}
        assert not rig.commands("acquire")
    else:
        assert [d.n for d in steps] == list(range(1, total + 1))
    assert rig.safe_state_calls == 1
    got = {**_estimates(cut), **_estimates(docs)}
    want = _estimates(full_docs)
    assert set(got) == set(want)
    for key, e in want.items():
        for name, p in e.parameters.items():
            assert got[key].parameters[name].value == pytest.approx(p.value, rel=1e-9, abs=1e-15)
    for d in docs:
        state.add(d)
    assert state.status == "completed" and state.done_steps() == total
    (cut_at,) = state.interruptions(plan)
    assert cut_at["after_step"] == k and cut_at["resumed_from_step"] == min(k, n_seq) + 1
    assert cut_at["during"] == ("setup" if k == 0 else "teardown")
