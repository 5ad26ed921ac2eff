"""The ``inertest check`` / ``plan`` command line through ``inertest_dsl.cli.main``."""

from __future__ import annotations

import hashlib
import json
import math
import re
from pathlib import Path

import pytest

from inertest_dsl.check import check_file
from inertest_dsl.check.timing import move_time
from inertest_dsl.cli import main
from inertest_dsl.plan import Plan
from inertest_dsl.rigfile import load_rig

ROOT = Path(__file__).resolve().parents[2]
RIG = ROOT / "examples" / "rigs" / "virtual.toml"
BROKEN = ROOT / "examples" / "methods" / "broken.itm"
GOOD = sorted(p for p in (ROOT / "examples" / "methods").glob("*.itm") if p != BROKEN) + \
    sorted((ROOT / "stdlib_procedures" / "plans").glob("*.itm"))


@pytest.mark.parametrize("path", GOOD, ids=lambda p: p.name)
def test_examples_and_stdlib_check_and_plan(path, capsys):
    assert main(["check", str(path), "--rig", str(RIG)]) == 0
    out = capsys.readouterr()
    assert out.out.startswith(f"{path}: ok ("), out
    assert "error" not in out.err
    assert main(["plan", str(path), "--rig", str(RIG)]) == 0
    out = capsys.readouterr().out
    assert "total duration about" in out


@pytest.mark.parametrize("path", GOOD, ids=lambda p: p.name)
def test_examples_check_without_a_rig(path, capsys):
    assert main(["check", str(path)]) == 0


# broken.itm: the code expected on each line marked BAD
BROKEN_CODES = {15: ["E230"], 19: ["E201"], 20: ["E202"], 24: ["E204"], 25: ["E207", "E208"],
                26: ["E200"], 27: ["E221"], 28: ["E211"], 29: ["E210"], 33: ["E240"],
                34: ["E242"]}


def test_broken_example_reports_every_mistake_at_once(capsys):
    assert main(["check", str(BROKEN), "--rig", str(RIG)]) == 1
    err = capsys.readouterr().err
    heads = re.findall(rf"^{re.escape(str(BROKEN))}:(\d+):(\d+): error (E\d+): ", err, re.M)
    got: dict[int, list[str]] = {}
    for line, _col, code in heads:
        got.setdefault(int(line), []).append(code)
    assert got == BROKEN_CODES
    bad_lines = {i + 1 for i, ln in enumerate(BROKEN.read_text("utf-8").splitlines())
                 if "# BAD" in ln}
    assert bad_lines == set(BROKEN_CODES)
    assert err.rstrip().endswith(f"{BROKEN}: 12 error(s), 0 warning(s)")
    # each diagnostic shows the source line and a caret under the offending text
    assert err.count("^") >= 12 and "head.move 90 deg at 500 deg/s" in err


def test_broken_example_messages_name_value_and_limit():
    res = check_file(BROKEN, RIG)
    msg = {d.code: d.message for d in res.sink.errors}
    assert "rate 500 deg/s exceeds the rate limit 30 deg/s of role 'head'" in msg["E204"]
    assert f"{RIG}:18" in msg["E204"]
    assert "150 degC" in msg["E207"] and "100 degC" in msg["E207"]
    assert "10 K/min" in msg["E208"] and "3 K/min" in msg["E208"]
    assert "a time" in msg["E201"] and "an angular rate" in msg["E201"]
    assert res.plan is None


def test_broken_plan_has_no_plan(capsys):
    assert main(["plan", str(BROKEN), "--rig", str(RIG)]) == 1
    assert "no plan: the method has errors" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [[], ["check"], ["plan", str(GOOD[0])], ["frobnicate"],
                                  ["check", str(GOOD[0]), "--bogus"], ["schema", "nothing"]])
def test_usage_errors_exit_2(argv, capsys):
    assert main(argv) == 2
    assert "usage:" in capsys.readouterr().err


@pytest.mark.parametrize("cmd", ["check", "plan"])
def test_missing_method_file_is_one_line(cmd, tmp_path, capsys):
    missing = tmp_path / "nope.itm"
    assert main([cmd, str(missing), "--rig", str(RIG)]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if "E001" in ln]
    assert lines == [f"{missing}: error E001: cannot read {missing}: No such file or directory"]


def test_missing_rig_file_is_one_line(tmp_path, capsys):
    assert main(["check", str(GOOD[0]), "--rig", str(tmp_path / "r.toml")]) == 1
    err = capsys.readouterr().err
    assert err.strip() == f"error: {tmp_path / 'r.toml'}: cannot read rig file (No such file or directory)"


def test_plan_json_round_trips_and_hashes_are_stable(capsys):
    path = ROOT / "examples" / "methods" / "ak10_acceptance.itm"
    assert main(["plan", str(path), "--rig", str(RIG), "--json"]) == 0
    first = capsys.readouterr().out
    plan = Plan.model_validate_json(first)
    assert plan.method_sha256 == hashlib.sha256(path.read_bytes()).hexdigest()
    assert plan.rig_sha256 == hashlib.sha256(RIG.read_bytes()).hexdigest()
    assert plan.method_text == path.read_text("utf-8") and plan.version == "1.2.0"
    assert plan.decision == "guard_band" and plan.guard_k == 2.0
    assert json.loads(plan.model_dump_json()) == json.loads(first)
    assert main(["plan", str(path), "--rig", str(RIG), "--json"]) == 0
    assert capsys.readouterr().out == first  # deterministic
    direct = check_file(path, RIG).plan
    assert direct.model_dump() == plan.model_dump()
    assert math.isclose(plan.duration, sum(s.duration for s in plan.commands()))


def test_method_hash_changes_with_the_text(tmp_path):
    src = (ROOT / "examples" / "methods" / "ak10_acceptance.itm").read_text("utf-8")
    a, b = tmp_path / "a.itm", tmp_path / "b.itm"
    a.write_text(src, encoding="utf-8")
    b.write_text(src + "# a comment\n", encoding="utf-8")
    pa, pb = check_file(a, RIG).plan, check_file(b, RIG).plan
    assert pa.method_sha256 != pb.method_sha256 and pa.rig_sha256 == pb.rig_sha256
    assert [s.op for s in pa.commands()] == [s.op for s in pb.commands()]
    assert pa.duration == pb.duration


METHOD = '''method "timing"
version 1.0.0
purpose "durations"
dut accelerometer {
  model "X"
  serial required
}
rig {
  head  : dividing_head(axes: 1, spindle: horizontal)
  meter : voltmeter
}
sequence {
%s
}
'''


def _plan(tmp_path, body: str) -> Plan:
    p = tmp_path / "t.itm"
    p.write_text(METHOD % body, encoding="utf-8")
    res = check_file(p, rig=load_rig(RIG))
    assert res.ok, res.sink.render()
    return res.plan


def test_duration_wait_plus_record(tmp_path):
    plan = _plan(tmp_path, "  wait 10 s\n  record meter for 60 s as zero")
    assert plan.duration == pytest.approx(70.0, abs=1e-9)
    w, r = plan.sequence
    assert (w.t_start, w.duration, r.t_start, r.duration) == (0.0, 10.0, 10.0, 60.0)


@pytest.mark.parametrize("move, expected", [
    # odg5: rate 30 deg/s, accel 60 deg/s^2, settle 2 s; trapezoid beyond 15 deg
    ("head.move 90 deg", 90 / 30 + 30 / 60 + 2),
    ("head.move 90 deg at 10 deg/s", 90 / 10 + 10 / 60 + 2),
    ("head.move 10 deg", 2 * math.sqrt(10 / 60) + 2),  # triangular profile
    ("head.move -180 deg", 180 / 30 + 30 / 60 + 2),
])
def test_move_time_follows_the_trapezoid(tmp_path, move, expected):
    plan = _plan(tmp_path, f"  {move}")
    (step,) = plan.sequence
    assert step.duration == pytest.approx(expected, rel=1e-12)


def test_consecutive_moves_start_from_the_last_angle(tmp_path):
    plan = _plan(tmp_path, "  head.move 90 deg\n  head.move 90 deg\n  head.move 0 deg")
    d = [s.duration for s in plan.sequence]
    assert d[1] == pytest.approx(2.0)  # no motion, settle only
    assert d[2] == pytest.approx(d[0])
    assert plan.sequence[2].t_start == pytest.approx(d[0] + d[1])


def test_move_time_function():
    r, a = math.radians(30), math.radians(60)
    assert move_time(0.0, r, a) == 0.0
    assert move_time(math.radians(15), r, a) == pytest.approx(2 * math.sqrt(0.25), rel=1e-12)
    assert move_time(math.radians(90), r, a) == pytest.approx(3.5, rel=1e-12)
