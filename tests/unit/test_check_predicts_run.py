"""The check must predict the run: what would fail (or silently lose data) at run time is a
located check error, and one mistake gives one error."""

from __future__ import annotations

from pathlib import Path

from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

ROOT = Path(__file__).resolve().parents[2]
VIRTUAL_PATH = ROOT / "examples" / "rigs" / "virtual.toml"
VIRTUAL = load_rig(VIRTUAL_PATH)

HEAD = '''method "predict"
version 1.0.0
purpose "the check predicts the run"
dut accelerometer {
  model "AK-10"
  serial required
}
rig {
  head    : dividing_head(axes: 1, spindle: horizontal)
  chamber : climatic_chamber
  meter   : voltmeter
}
'''
N = HEAD.count("\n")


def check(body: str, rig=VIRTUAL, head: str = HEAD):
    return check_source(SourceText("m.itm", head + body), rig)


def errors(res, code: str | None = None):
    return [d for d in res.sink.errors if code is None or d.code == code]


def rig_with(tmp_path, old: str, new: str):
    text = VIRTUAL_PATH.read_text("utf-8").replace("../../", str(ROOT) + "/")
    assert old in text
    path = tmp_path / "rig.toml"
    path.write_text(text.replace(old, new), "utf-8")
    return load_rig(path)


# ------------------------------------------------------------------ estimators (E217, E218)
def test_E217_unregistered_estimator_is_an_error_at_the_call():
    res = check('''procedure local.p(head: rotary_axis, meter: channel)
  estimator accel.tumble_2po
  outputs { bias_x: "V" }
{
  head.move 0 deg
  record meter for 1 s as position(angle: 0 deg)
}
sequence {
  cal = local.p(head: head, meter: meter)
}
''')
    (d,) = errors(res)
    assert d.code == "E217" and d.span.line == N + 9
    assert "'accel.tumble_2po'" in d.message and "did you mean 'accel.tumble_2pos'" in d.message
    assert any("declared at m.itm:" in n for n in d.notes)
    assert res.plan is None and not any(w.code == "W216" for w in res.sink.warnings)


def test_E218_outputs_without_an_estimator():
    res = check('''procedure local.p(head: rotary_axis, meter: channel)
  outputs { mean_u: "V" }
{
  record meter for 1 s as zero
}
sequence {
  r = local.p(head: head, meter: meter)
}
criteria {
  r.mean_u abs <= 5 V
}
''')
    assert [d.code for d in errors(res)] == ["E218"]
    assert "declares outputs (mean_u) but no estimator" in errors(res)[0].message


# ------------------------------------------------------------------ the DUT's envelope (E235, E236)
IMU_HEAD = HEAD.replace("dut accelerometer", "dut imu").replace(
    '''  head    : dividing_head(axes: 1, spindle: horizontal)
  chamber : climatic_chamber
  meter   : voltmeter''', '''  table : rate_table
  imu   : imu''')


def test_E235_rate_beyond_the_dut_rate_range_at_the_record():
    body = '''setup {
  mount dut on table: z along spindle, x along north
}
sequence {
  table.rate %s
  record imu for 10 s as r
  table.stop
}
'''
    res = check(body % "450 deg/s", head=IMU_HEAD)
    (d,) = errors(res)
    assert d.code == "E235" and d.span.line == IMU_HEAD.count("\n") + 6
    line = next(i + 1 for i, ln in enumerate(VIRTUAL_PATH.read_text().splitlines())
                if ln.startswith('rate_range = "400 deg/s"'))
    assert "450" in d.message and "rate range 400 deg/s" in d.message
    assert f"virtual.toml:{line}" in d.message
    assert check(body % "300 deg/s", head=IMU_HEAD).ok


def test_E235_gravity_beyond_a_small_input_range(tmp_path):
    rig = rig_with(tmp_path, 'input_range = "30 g"\nsample_rate = "100 Hz"',
                   'input_range = "0.5 g"\nsample_rate = "100 Hz"')
    res = check('''setup {
  mount dut on head: z along spindle, y along zero_mark
}
sequence {
  head.move 90 deg
  record meter for 1 s as position(angle: 90 deg)
}
''', rig=rig)
    (d,) = errors(res)
    assert d.code == "E235" and "input range 0.5 g" in d.message and "role 'meter'" in d.message


def test_E236_zero_sample_rate_is_a_check_error_not_a_crash(tmp_path):
    rig = rig_with(tmp_path, 'input_range = "30 g"\nsample_rate = "100 Hz"',
                   'input_range = "30 g"\nsample_rate = "0 Hz"')
    res = check('sequence {\n  record meter for 1 s as zero\n}\n', rig=rig)
    (d,) = errors(res)
    assert d.code == "E236" and d.span.line == N + 2
    assert "sample_rate 0 Hz" in d.message and "rig.toml:" in d.message


# ------------------------------------------------------------------ call sites and cascades
def test_envelope_violation_in_a_stdlib_plan_is_reported_at_the_users_call():
    res = check('''sequence {
  tc = thermal.accel_linear(chamber: chamber, head: head, meter: meter, T_test: 150 degC)
}
''')
    found = errors(res, "E207")
    assert found and {d.source.name for d in found} == {"m.itm"}
    d = found[0]
    assert d.span.line == N + 2 and "150 degC" in d.message
    assert any(n.startswith("in procedure 'thermal.accel_linear' at ") and "thermal.itm:" in n
               for n in d.notes), d.notes


def test_unknown_procedure_gives_one_error_not_E240():
    res = check('''sequence {
  x = accel.tumble_3pos(head: head, meter: meter)
}
criteria {
  x.bias_x within 2.5 V ± 50 mV
}
''')
    assert [d.code for d in errors(res)] == ["E210"]


def test_E210_lists_the_nearest_known_procedures():
    res = check('sequence {\n  x = accel.tumble(head: head, meter: meter)\n}\n')
    (d,) = errors(res)
    assert "did you mean 'accel.tumble_2pos'" in d.message and "nearest known:" in d.message


def test_unbound_role_gives_one_error_not_one_per_statement():
    head = HEAD.replace("  meter   : voltmeter\n", "  meter   : voltmeter\n  fuge    : centrifuge\n")
    res = check("sequence {\n" + "".join(f"  fuge.spin {g} g\n" for g in range(1, 7)) + "}\n",
                head=head)
    assert [d.code for d in errors(res)] == ["E230"]


def test_E219_an_index_assigned_twice_at_the_method_level():
    res = check('''sequence {
  for T in [25 degC, 25 degC, 25 degC] {
    chamber.temperature T
    cal[T] = accel.tumble_2pos(head: head, meter: meter, remount: false)
  }
}
''')
    (d,) = errors(res)
    assert d.code == "E219" and d.span.line == N + 4
    assert "'cal[25 degC]' is assigned on more than one pass of this loop" in d.message
    twice = check('''sequence {
  cal[25 degC] = accel.tumble_2pos(head: head, meter: meter, remount: false)
  cal[25 degC] = accel.tumble_2pos(head: head, meter: meter, remount: false)
}
''')
    (d,) = errors(twice)
    assert d.code == "E219" and f"first at line {N + 2}" in d.message
    ok = check('''sequence {
  for T in [25 degC, 40 degC] {
    chamber.temperature T
    cal[T] = accel.tumble_2pos(head: head, meter: meter, remount: false)
  }
}
''')
    assert ok.ok, ok.sink.render()
