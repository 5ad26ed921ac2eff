"""Ctrl-C pauses at the next safe point; the operator resumes or aborts."""

from __future__ import annotations

from pathlib import Path

from inertest_dsl.check import check_source
from inertest_dsl.executor import Executor, Operator
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from rigs.fmu.rig import FmuRig

REPO = Path(__file__).resolve().parents[2]
METHOD = """
method "pause drill"
version 1.0.0
purpose "pause and resume"
dut accelerometer { model "AK-10" serial required }
rig { head : dividing_head(axes: 1)  meter : voltmeter }
setup { mount dut on head: z along spindle, y along zero_mark }
sequence {
  head.move 90 deg
  record meter for 1 s as position(angle: 90 deg)
  head.move 270 deg
  record meter for 1 s as position(angle: 270 deg)
}
teardown { head.move 0 deg }
"""


def _run(answer: str):
    rig = load_rig(REPO / "examples/rigs/virtual.toml")
    plan = check_source(SourceText("m.itm", METHOD), rig).plan
    fmu = FmuRig(rig, seed=3)
    asked = []
    op = Operator(interactive=True, assume_yes=False,
                  ask=lambda q: asked.append(q) or (answer if "paused" in q else "y"))
    ex = Executor(plan, fmu, op)
    calls = {"n": 0}

    def progress(n, total, step, _ex):
        if step.op == "record" and calls["n"] == 0:
            calls["n"] += 1
            ex.request_pause()  # what the SIGINT handler does

    ex.progress = progress
    try:
        return ex.run(), asked
    finally:
        fmu.close()


def test_resume_continues_the_run():
    result, asked = _run("r")
    assert result.status == "completed"
    assert any("paused before" in q for q in asked)
    assert len(result.readings) == 2
    assert any(p["text"].startswith("pause:") and p["answer"] == "resume" for p in result.prompts)


def test_abort_runs_teardown():
    result, asked = _run("a")
    assert result.status == "aborted" and "operator aborted" in result.fault
    assert result.steps[-1]["section"] == "teardown"
    assert len(result.readings) == 1


def test_no_console_input_aborts_cleanly():
    import pytest

    from inertest_dsl.errors import RunAborted

    def eof(_q):
        raise EOFError

    op = Operator(interactive=True, assume_yes=False, ask=eof)
    with pytest.raises(RunAborted, match="no operator"):
        op.answer("Mount A", True)
    assert op.pause("move") == "abort"
