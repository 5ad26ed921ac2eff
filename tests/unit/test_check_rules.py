"""One test per checker rule: code, line and the key words of the message (what, value, limit)."""

from __future__ import annotations

from pathlib import Path

import pytest

from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

ROOT = Path(__file__).resolve().parents[2]
VIRTUAL = load_rig(ROOT / "examples" / "rigs" / "virtual.toml")
LAB = load_rig(ROOT / "grammar" / "samples" / "lab.toml")

HEAD = '''method "rule"
version 1.0.0
purpose "one rule"
dut accelerometer {
  model "AK-10"
  serial required
}
'''
ROLES = '''rig {
  head    : dividing_head(axes: 1, spindle: horizontal)
  chamber : climatic_chamber
  meter   : voltmeter
}
'''
N_HEAD = HEAD.count("\n") + ROLES.count("\n")  # lines before the body


def run(body: str, rig=VIRTUAL, roles: str = ROLES, head: str = HEAD, name: str = "m.itm"):
    src = SourceText(name, head + roles + body)
    return check_source(src, rig)


def diag(body: str, code: str, line: int | None, *words: str, absolute: bool = False, **kw):
    """The first diagnostic ``code``; ``line`` counts from the first line of ``body`` (1-based),
    or of the whole text with ``absolute``."""
    res = run(body, **kw)
    found = [d for d in res.sink.items if d.code == code]
    assert found, f"no {code}:\n{res.sink.render()}"
    d = found[0]
    if line is not None:
        head_lines = 0 if absolute else (kw.get("head", HEAD).count("\n")
                                         + kw.get("roles", ROLES).count("\n"))
        assert d.span.line == head_lines + line, d.render()
    for w in words:
        assert w in d.message, f"{w!r} not in {d.message!r}"
    if code.startswith("E"):
        assert not res.ok and res.plan is None
    return d


def seq(*lines: str) -> str:
    """A sequence section; its statements are on body lines 2, 3, ..."""
    return "sequence {\n" + "".join(f"  {ln}\n" for ln in lines) + "}\n"


# ------------------------------------------------------------------ clean baseline
def test_baseline_is_clean():
    res = run(seq("head.move 90 deg at 10 deg/s", "wait 10 s",
                  "record meter for 60 s as position(angle: 90 deg)"))
    assert res.ok, res.sink.render()
    assert res.sink.items == []


# ------------------------------------------------------------------ names, types, units
def test_E200_unknown_name_with_hint():
    d = diag("parameters {\n  dwell : time = 60 s\n}\n" + seq("wait dwel"), "E200", 5,
             "unknown name 'dwel'", "did you mean 'dwell'")
    assert d.span.column == 8


def test_E200_field_of_a_quantity():
    diag("parameters {\n  dwell : time = 60 s\n}\n" + seq("wait dwell.x"), "E200", 5,
         "no field 'x'")


def test_E201_dimension_mismatch_names_both_dimensions():
    diag("parameters {\n  dwell : time = 60 deg/s\n}\n" + seq("wait dwell"), "E201", 2,
         "parameter 'dwell'", "a time", "an angular rate", "60 deg/s")


def test_E201_operand_of_a_command():
    diag(seq("head.move 10 s"), "E201", 2, "the angle", "an angle", "a time", "10 s")


def test_E201_adding_different_dimensions():
    diag(seq("wait 10 s + 5 deg"), "E201", 2, "cannot combine", "a time", "an angle", "'+'")


def test_E201_unknown_type():
    diag("parameters {\n  x : duration = 60 s\n}\n" + seq("wait 1 s"), "E201", 2,
         "unknown type 'duration'")


def test_E202_bare_number_where_a_time_is_expected():
    diag(seq("wait 10"), "E202", 2, "missing unit", "the wait", "a time", "10 has no unit")


def test_E202_parameter_without_unit():
    diag("parameters {\n  settle : time = 10\n}\n" + seq("wait settle"), "E202", 2,
         "parameter 'settle'", "a time")


# ------------------------------------------------------------------ envelope
def test_E204_rate_over_the_envelope_names_limit_and_rig_line():
    d = diag(seq("head.move 90 deg at 500 deg/s"), "E204", 2, "rate 500 deg/s",
             "rate limit 30 deg/s", "role 'head'", "device 'odg5'",
             f"{VIRTUAL.path}:{VIRTUAL.line_of('devices', 'odg5', 'rate')}")
    assert VIRTUAL.line_of("devices", "odg5", "rate") == 18
    assert d.span.column == 23  # the caret is on the rate operand


def test_E204_rate_mode_over_the_envelope():
    diag(seq("table.rate 600 deg/s"), "E204", 2, "rate 600 deg/s", "500 deg/s", "'table'",
         roles="rig {\n  table : rate_table(axes: 1)\n  meter : voltmeter\n}\n")


def test_E205_angle_outside_the_range():
    diag(seq("head.move 800 deg"), "E205", 2, "angle 800 deg", "[-720 deg, 720 deg]",
         "role 'head'", "device 'odg5'")


def test_E205_loop_value_outside_the_range():
    diag(seq("for a in 0 deg to 1080 deg step 360 deg {", "  head.move a", "}"), "E205", 3,
         "angle 1080 deg")


def test_E206_centrifuge_acceleration():
    diag(seq("centrifuge.spin 60 g"), "E206", 2, "centripetal acceleration", "50 g",
         "role 'centrifuge'", rig=LAB, roles="rig {\n  centrifuge : centrifuge\n}\n")


def test_E207_chamber_temperature():
    diag(seq("chamber.temperature 150 degC"), "E207", 2, "temperature 150 degC",
         "[-70 degC, 100 degC]", "role 'chamber'", "device 'ch1'")


def test_E208_chamber_ramp():
    diag(seq("chamber.temperature 70 degC ramp 10 K/min"), "E208", 2, "ramp 10 K/min",
         "ramp limit 3 K/min", "device 'ch1'")


def test_E209_shaker_frequency():
    diag(seq("shaker.sine 5 kHz at 1 g pk"), "E209", 2, "frequency", "5000 Hz",
         rig=LAB, roles="rig {\n  shaker : shaker\n}\n")


def test_E209_rms_amplitude_is_converted_to_peak():
    res = run(seq("shaker.sine 100 Hz at 80 g rms"), rig=LAB, roles="rig {\n  shaker : shaker\n}\n")
    d = next(d for d in res.sink.errors if d.code == "E209")
    assert "acceleration amplitude 113.137 g" in d.message and "100 g" in d.message
    ok = run(seq("shaker.sine 100 Hz at 80 g pk"), rig=LAB, roles="rig {\n  shaker : shaker\n}\n")
    assert ok.ok, ok.sink.render()


# ------------------------------------------------------------------ procedures and calls
def test_E210_unknown_procedure_with_hint():
    diag(seq("x = accel.tumble_3pos(head: head)"), "E210", 2, "unknown procedure",
         "accel.tumble_3pos", "did you mean 'accel.tumble_2pos'")


def test_E210_call_inside_an_expression():
    diag(seq("wait accel.tumble_2pos(head: head, meter: meter)"), "E210", 2,
         "can only stand on its own")


def test_E211_unknown_parameter_with_hint():
    d = diag(seq("cal = accel.tumble_2pos(head: head, meter: meter, dwel: 30 s)"), "E211", 2,
             "no parameter 'dwel'", "did you mean 'dwell'")
    assert d.span.column == 53


def test_E212_missing_argument():
    diag(seq("cal = accel.tumble_2pos(meter: meter)"), "E212", 2, "needs parameter 'head'",
         "rotary_axis")


def test_E212_method_parameter_without_default():
    diag("parameters {\n  dwell : time\n}\n" + seq("wait 1 s"), "E212", 2,
         "parameter 'dwell' needs a default")


def test_E213_positional_after_named():
    res = run(seq("cal = accel.tumble_2pos(head: head, meter)"))
    assert [d.code for d in res.sink.errors] == ["E213"]
    diag(seq("cal = accel.tumble_2pos(head: head, meter)"), "E213", 2, "positional argument")


def test_E213_too_many_positional():
    diag(seq("r = accel.tumble_2pos(head, meter, 1 s, 2 s, 3 deg/s, true, 7)"), "E213", 2,
         "takes 6 parameters")


def test_E214_argument_twice():
    diag(seq("cal = accel.tumble_2pos(head: head, meter: meter, dwell: 1 s, dwell: 2 s)"),
         "E214", 2, "parameter 'dwell' given twice")


def test_E215_wrong_role_kind_for_a_parameter():
    diag(seq("cal = accel.tumble_2pos(head: chamber, meter: meter)"), "E215", 2,
         "parameter 'head'", "rotary_axis", "role 'chamber'", "climatic_chamber")


def test_E215_value_where_a_role_is_needed():
    diag(seq("cal = accel.tumble_2pos(head: 10 deg, meter: meter)"), "E215", 2,
         "parameter 'head' needs a rotary_axis role")


def test_E201_argument_of_the_wrong_dimension():
    diag(seq("cal = accel.tumble_2pos(head: head, meter: meter, dwell: 10 deg)"), "E201", 2,
         "parameter 'dwell'", "a time", "an angle")


# ------------------------------------------------------------------ roles and commands
def test_E220_unknown_role():
    diag(seq("table.move 90 deg"), "E220", 2, "unknown role 'table'")


def test_E220_a_value_is_not_a_role():
    diag("parameters {\n  x : time = 1 s\n}\n" + seq("x.move 90 deg"), "E220", 5,
         "'x' is a time, not a rig role")


def test_E221_command_the_role_lacks():
    diag(seq("chamber.move 10 deg"), "E221", 2, "role 'chamber'", "climatic_chamber",
         "no command 'move'")


def test_E221_record_from_a_positioner():
    diag(seq("record head for 1 s as zero"), "E221", 2, "cannot record")


def test_E222_unknown_axis():
    diag(seq("head.axis(outer).move 10 deg"), "E222", 2, "no axis 'outer'", "main")


# ------------------------------------------------------------------ binding
def test_E230_role_not_bound():
    diag(seq("wait 1 s"), "E230", 12, "role 'shaker'", "not bound", str(VIRTUAL.path),
         absolute=True, roles=ROLES.replace("}\n", "  shaker  : shaker\n}\n"))


def test_E231_wrong_device_kind():
    diag(seq("wait 1 s"), "E231", 10, "role 'chamber' needs a centrifuge", "device 'ch1'",
         "climatic_chamber", absolute=True, roles=ROLES.replace("chamber : climatic_chamber",
                                                 "chamber : centrifuge"))


def test_E232_axes():
    diag(seq("wait 1 s"), "E232", 9, "needs 2 axes", "device 'odg5' has 1",
         absolute=True, roles=ROLES.replace("axes: 1", "axes: 2"))


def test_E232_spindle():
    diag(seq("wait 1 s"), "E232", 9, "needs a vertical spindle", "horizontal",
         absolute=True, roles=ROLES.replace("spindle: horizontal", "spindle: vertical"))


def test_E233_unknown_role_kind():
    diag(seq("wait 1 s"), "E233", 9, "unknown role kind 'teleporter'",
         absolute=True, roles="rig {\n  beam : teleporter\n}\n")


def test_E234_spin_in_g_needs_a_radius():
    no_radius = LAB.model_copy(update={"devices": {**LAB.devices, "cf1": LAB.devices["cf1"]
                                                   .model_copy(update={"envelope": {}})}})
    diag(seq("centrifuge.spin 10 g"), "E234", 2, "needs the radius", rig=no_radius,
         roles="rig {\n  centrifuge : centrifuge\n}\n")


# ------------------------------------------------------------------ criteria
CAL = seq("cal = accel.tumble_2pos(head: head, meter: meter)")


def crit(*lines: str) -> str:
    return CAL + "criteria {\n" + "".join(f"  {ln}\n" for ln in lines) + "}\n"


def test_E240_unknown_output_with_hint():
    diag(crit("cal.bias_y within 2.5 V ± 50 mV"), "E240", 5, "no output 'bias_y'",
         "did you mean 'bias_x'")


def test_E240_criterion_on_a_name_never_assigned():
    diag(crit("tc.bias_x within 2.5 V ± 50 mV"), "E240", 5, "'tc'", "no statement assigns")


def test_E240_criterion_not_on_a_result_field():
    diag(crit("cal within 2.5 V ± 50 mV"), "E240", 5, "names a result field")


def test_E241_index_never_computed():
    body = seq("for T in [25 degC, 70 degC] {", "  chamber.temperature T",
               "  cal[T] = accel.tumble_2pos(head: head, meter: meter)", "}")
    body += "criteria {\n  cal[-40 degC].bias_x within 2.5 V ± 50 mV\n}\n"
    diag(body, "E241", 8, "'cal[-40 degC]' is never computed", "25 degC", "70 degC")


def test_E241_indexed_results_need_an_index():
    body = seq("for T in [25 degC] {", "  cal[T] = accel.tumble_2pos(head: head, meter: meter)",
               "}") + "criteria {\n  cal.bias_x within 2.5 V ± 50 mV\n}\n"
    diag(body, "E241", 7, "one result per index")


def test_E241_index_on_a_plain_result():
    diag(crit("cal[25 degC].bias_x within 2.5 V ± 50 mV"), "E241", 5, "'cal' is not indexed")


def test_E242_limit_of_the_wrong_dimension():
    diag(crit("cal.scale_factor_x within 1 V ± 1 %"), "E242", 5, "limit 1 V",
         "wrong dimension", "V/(m/s^2)")


def test_E242_marginal_band_unit():
    diag(crit("cal.scale_factor_x within 1 V/g ± 1 % marginal 0.001 V/g"), "E242", 5,
         "marginal band must be in %")


def test_E243_between_upside_down():
    diag(crit("cal.bias_x between 2.6 V and 2.4 V"), "E243", 5, "lower limit is above")


# ------------------------------------------------------------------ loops and if
def test_E250_for_over_a_single_value():
    diag(seq("for a in 90 deg {", "  head.move a", "}"), "E250", 2, "needs a list or a range",
         "angle")


def test_E250_range_without_step():
    diag(seq("for a in 0 deg to 90 deg {", "  head.move a", "}"), "E250", 2, "needs 'step'")


def test_E250_range_never_reaches():
    diag(seq("for a in 0 deg to 90 deg step -10 deg {", "  head.move a", "}"), "E250", 2,
         "never reaches 90 deg")


def test_E251_if_on_a_non_condition():
    diag(seq("if 10 s {", "  wait 1 s", "}"), "E251", 2, "'if' needs a condition", "time")


def test_E252_list_index_out_of_range():
    diag("parameters {\n  a : list[angle] = [0 deg, 90 deg]\n}\n" + seq("head.move a[2]"),
         "E252", 5, "index 2 is out of range", "list of 2")


def test_E253_division_by_zero():
    diag(seq("wait 10 s / 0"), "E253", 2, "division by zero")


def test_E254_too_many_steps():
    diag(seq("for i in 1 to 300000 {", "  wait 1 s", "}"), "E254", 2, "300000 values")


def test_E255_negative_wait():
    diag(seq("wait -5 s"), "E255", 2, "negative wait")


def test_E256_unknown_predicate():
    diag(seq("wait until head.happy timeout 10 s"), "E256", 2, "unknown predicate 'happy'",
         "settled")


def test_W257_parallel_runs_in_order():
    # parallel runs its branches together since E340-E343; W257 is left for what cannot
    d = diag(seq("parallel {", "  wait 1 s", '  prompt "now"', "}"), "W257", 2, "in order",
             "operator step")
    assert d.severity == "warning"


# ------------------------------------------------------------------ structure
def test_E260_method_needs_a_title_and_version():
    res = run(seq("wait 1 s"), head=HEAD.replace('method "rule"\n', "").replace(
        "version 1.0.0\n", ""))
    msgs = {d.message for d in res.sink.errors if d.code == "E260"}
    assert any("title" in m for m in msgs) and any("version" in m for m in msgs)
    assert all(d.span.line == 1 for d in res.sink.errors if d.code == "E260")


def test_E261_section_twice():
    diag(seq("wait 1 s") + seq("wait 2 s"), "E261", 4, "'sequence' appears twice",
         f"line {N_HEAD + 1}")


def test_E262_method_needs_dut_rig_sequence():
    res = run("setup {\n  wait 1 s\n}\n", roles="")
    msgs = {d.message for d in res.sink.errors if d.code == "E262"}
    assert msgs == {"a method needs a 'rig' section", "a method needs a 'sequence' section"}


def test_W263_W264_documentation_warnings():
    res = run(seq("wait 1 s"), head='method "x"\nversion 1.0.0\ndut accelerometer {\n}\n')
    assert res.ok
    assert sorted(d.code for d in res.sink.warnings) == ["W263", "W264", "W264"]


# ------------------------------------------------------------------ mount, orient, amplitude
MOUNT = "setup {\n  mount dut on head: z along spindle, y along zero_mark\n}\n"


def test_E270_orient_without_mount():
    diag(seq("orient dut x up"), "E270", 2, "'dut' is not mounted")


def test_E270_orientation_unreachable():
    # body z lies along the horizontal spindle: no head angle puts z up
    diag(MOUNT + seq("orient dut z up"), "E270", 5, "unreachable", "role 'head'")


def test_E271_mount_pairs_not_orthogonal():
    diag("setup {\n  mount dut on head: z along spindle, z along zero_mark\n}\n" + seq("wait 1 s"),
         "E271", 2, "orthogonal")


def test_E271_unknown_body_axis_and_direction():
    diag("setup {\n  mount dut on head: w along spindle, y along zero_mark\n}\n"
         + seq("wait 1 s"), "E271", 2, "unknown body axis 'w'")
    diag("setup {\n  mount dut on head: z along spindle, y along sideways\n}\n"
         + seq("wait 1 s"), "E271", 2, "unknown direction 'sideways'")


def test_E272_amplitude_without_qualifier():
    d = diag(seq("shaker.sine 100 Hz at 1 g for 30 s"), "E272", 2, "pk, pkpk or rms",
             rig=LAB, roles="rig {\n  shaker : shaker\n}\n")
    assert d.span.column == 25


def test_E280_unobservable_parameters_are_named():
    body = seq("r = accel.sequential_rotations(head: head, meter: meter,",
               "                               start: 0 deg, stop: 270 deg, delta: 90 deg)")
    d = diag(body, "E280", 2, "accel.sequential_rotations", "rank 4 of 5", "vibropendulous_x",
             "head_zero_error", "unobservable")
    assert "bias_x" not in d.message.split("unobservable:")[1]


def test_E280_full_turn_is_observable():
    res = run(seq("r = accel.sequential_rotations(head: head, meter: meter, delta: 30 deg)"))
    assert res.ok, res.sink.render()
    (info,) = res.observability.values()
    assert info["rank"] == info["columns"] == 5 and info["unobservable"] == []


def test_E290_use_outside_the_root():
    d = diag('use "../../etc/x.itm"\n' + seq("wait 1 s"), "E290", 1, "outside the method's root",
             name=str(ROOT / "examples" / "methods" / "m.itm"))
    assert d.severity == "error"


def test_E290_unknown_library():
    diag("use numpy\n" + seq("wait 1 s"), "E290", 1, "unknown library 'numpy'")


# ------------------------------------------------------------------ units in values
@pytest.mark.parametrize("text, code", [("wait 60 deg/s", "E201"), ("wait 1 g", "E201"),
                                        ("head.move 90 deg at 10 deg", "E201"),
                                        ("chamber.temperature 25 K/min", "E201"),
                                        ("chamber.temperature 25", "E202")])
def test_dimension_errors_by_operand(text, code):
    diag(seq(text), code, 2)


def test_acoustic_level_in_dB_and_dB_SPL():
    for lvl in ("150 dB", "150 dB_SPL"):
        res = run(seq(f"horn.level {lvl}"), rig=LAB, roles="rig {\n  horn : acoustic\n}\n")
        assert res.ok, res.sink.render()
    diag(seq("horn.level 170 dB"), "E209", 2, "sound level", rig=LAB,
         roles="rig {\n  horn : acoustic\n}\n")


LIBRARY_ROLE_NAMED_LIKE_ANOTHER_KIND = '''procedure t.turn(supply: rotary_axis, meter: channel, dwell: time = 1 s)
  estimator accel.tumble_2pos
  outputs { bias_x: "V", scale_factor_x: "V/(m/s^2)", bias_in_x: "m/s^2" }
{
  for angle in [270 deg, 90 deg] {
    supply.move angle at 10 deg/s
    record meter for dwell as position(angle: angle)
  }
}
'''


def test_library_check_binds_by_kind_not_by_a_rig_role_of_the_same_name():
    """The virtual rig's role ``supply`` is a power supply; a library procedure's parameter
    ``supply: rotary_axis`` must bind to a dividing head, not fail with E231 on ps1."""
    res = check_source(SourceText("lib.itm", LIBRARY_ROLE_NAMED_LIKE_ANOTHER_KIND), VIRTUAL)
    codes = [d.code for d in res.sink.items]
    assert res.sink.ok(), codes
    assert res.plan is not None
    moves = [s for s in res.plan.sequence if s.op == "move"]
    assert moves and {b.device for b in res.plan.roles if b.role == "supply"} == {"odg5"}
