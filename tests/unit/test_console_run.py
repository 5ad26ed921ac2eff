"""Console of a run: prompts keep their brackets under rich markup, criteria are shown in the
criterion's unit, the progress moves inside a long step and says how long is left."""

from __future__ import annotations

import io
from types import SimpleNamespace

import pytest
from rich.console import Console

from inertest_dsl import documents as D
from inertest_dsl.console import ConsoleSummary, PlanProgress, console_ask, in_unit
from inertest_dsl.operator import Operator


def _console(answer: str = "r"):
    buf = io.StringIO()
    con = Console(file=buf, force_terminal=False, width=120)
    con.input = lambda prompt="", **kw: (con.print(prompt, end=""), answer)[1]  # no stdin
    return con, buf


def test_pause_and_mount_questions_keep_their_brackets():
    con, buf = _console("r")
    op = Operator(interactive=True, assume_yes=False, ask=console_ask(con))
    assert op.pause("move at m.itm:3") == "resume"
    assert "[r]esume or [a]bort?" in buf.getvalue()
    con, buf = _console("y")
    op = Operator(interactive=True, assume_yes=False, ask=console_ask(con))
    assert op.answer("Mount S_z on the head", True) == "y"
    assert "Mount S_z on the head [y/n]" in buf.getvalue()
    con, buf = _console("")
    Operator(interactive=True, assume_yes=False, ask=console_ask(con)).answer("Close the door",
                                                                             False)
    assert "Close the door [Enter]" in buf.getvalue()


def test_unescaped_markup_would_eat_them():  # the failure the escaping prevents
    con, buf = _console()
    con.print("[r]esume or [a]bort? [y/n]", end="")
    assert buf.getvalue() == "esume or bort? "


def test_criterion_value_and_U_in_the_criterion_unit():
    assert in_unit(5.2013e-3, 2 * 1.3e-6, "mV") == ("5.2013 mV", "0.0026 mV")
    assert in_unit(1.0013625 / 9.80665, 6.2e-6 / 9.80665, "V/g")[0] == "1.0013625 V/g"
    assert in_unit(0.5, None, "") == ("0.5", "-")


def _crit(value, u, unit, text):
    return D.VerdictDone(run_id="r", criterion=D.CriterionDoc(
        text=text, target="acc", parameter="bias_x", value=value, u=u, limits=[-0.02, 0.02],
        decision="simple", k=2.0, outcome="PASS", unit=unit))


def test_summary_table_shows_criteria_in_their_unit():
    buf = io.StringIO()
    s = ConsoleSummary(quiet=True, console=Console(file=buf, width=150))
    s(_crit(5.2013e-3, 1.3e-6, "mV", "acc.bias_x abs <= 20 mV"))
    s(D.RunStop(run_id="r", status="completed", outcome="PASS", t_virtual=1.0, wall=1.0,
                stop_utc=0.0))
    out = buf.getvalue()
    assert "5.2013 mV" in out and "0.0026 mV" in out and "overall PASS" in out


def test_progress_moves_inside_a_long_step_and_says_what_is_left():
    plan = SimpleNamespace(duration=7200.0 + 600.0)
    record = SimpleNamespace(t_start=600.0, duration=7200.0)
    p = PlanProgress(plan)
    p.start_step(2, 2, record, t_now=600.0)
    assert p.position(600.0) == pytest.approx(600.0)
    assert p.position(600.0 + 3600.0) == pytest.approx(4200.0)  # half way through the record
    assert p.position(1e6) == pytest.approx(7800.0)  # capped at the plan's end
    text = p.text(600.0 + 3600.0)
    assert "plan 1.17/2.17 h" in text and "~60 min left" in text


def test_the_bar_follows_the_rig_clock_between_steps():
    from inertest_dsl.console import ProgressDisplay

    plan = SimpleNamespace(duration=7800.0)
    record = SimpleNamespace(t_start=600.0, duration=7200.0, section="sequence", op="record")
    clock = {"t": 600.0}
    ex = SimpleNamespace(now=lambda: clock["t"])
    buf = io.StringIO()
    d = ProgressDisplay(plan, console=Console(file=buf, width=160, force_terminal=True))
    with d:
        d.callback(2, 2, record, ex)
        task = d.progress.tasks[0]
        assert task.completed == pytest.approx(600.0)
        clock["t"] = 600.0 + 3600.0  # an hour into the 2-h record: no callback, only a refresh
        d.progress.refresh()
        assert task.completed == pytest.approx(4200.0)
        assert "~60 min left" in task.fields["info"]


def _summary_of(rig) -> dict[str, list[str]]:
    """The estimates table printed at RunStop, as cells per parameter row."""
    from inertest_dsl.estimates import Estimate, ParameterEstimate

    est = Estimate("accel.tumble_4pos", {
        "bias_x": ParameterEstimate("bias_x", 2.4e-3, 1.0e-5, "V"),
        "scale_factor_x": ParameterEstimate("scale_factor_x", 0.1020, 1.0e-5, "V/(m/s^2)")},
        extra={"T_dut": 233.15})
    buf = io.StringIO()
    s = ConsoleSummary(console=Console(file=buf, width=150))
    s.bind_rig(rig)
    s(D.EstimateDone(run_id="r", target="acc", procedure=est.procedure, live=est))
    s(D.RunStop(run_id="r", status="completed", outcome="NONE", t_virtual=1.0, wall=1.0,
                stop_utc=0.0))
    out = buf.getvalue()
    assert "injected truth" in out and "|Δ|/u" in out
    rows = [[c.strip() for c in line.split("│")[1:-1]] for line in out.splitlines()
            if line.startswith("│")]
    return {r[1]: r for r in rows}


def test_summary_shows_the_truth_the_rig_labels_at_the_estimates_temperature():
    asked = []

    class LabellingRig:
        def expected_value(self, procedure, parameter, T_dut=None):
            asked.append((procedure, parameter, T_dut))
            return 2.38e-3 if parameter == "bias_x" else None

    rows = _summary_of(LabellingRig())
    assert asked == [("accel.tumble_4pos", "bias_x", 233.15),
                     ("accel.tumble_4pos", "scale_factor_x", 233.15)]
    assert rows["bias_x"][5:] == ["0.002380", "2.00"]  # |2.400 - 2.380| mV / 0.010 mV
    assert rows["scale_factor_x"][5:] == ["", ""]  # the rig labels no truth for it


def test_summary_does_not_guess_truth_from_model_parameter_names():
    rig = SimpleNamespace(simulated=True, truth={"dut": {"k1": 0.1, "K0": 0.024}},
                          equipment=lambda: [], transactions=lambda since=0: [])
    rows = _summary_of(rig)  # truth recorded, but not labelled: nothing to compare with
    assert rows["bias_x"][5:] == ["", ""] and rows["scale_factor_x"][5:] == ["", ""]
