"""Servo statement and crossing records: checks, located diagnostics, plan steps (E300-E306)."""

from __future__ import annotations

import math

import pytest

from inertest_dsl import plan as P
from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

RIG = """
name = "servo rig"
[site]
latitude = "50.45 deg"
gravity = "9.8107 m/s^2"
[devices.tt2]
kind = "table_2axis"
axes = 2
fmu = "positioner"
[devices.tt2.envelope]
angle = ["-1e6 deg", "1e6 deg"]
rate = "{rate}"
accel = "50 deg/s^2"
{servo}
{reader}
[devices.rt1]
kind = "rate_table"
fmu = "positioner"
[devices.fg1]
kind = "floated_gyro"
fmu = "floated_gyro"
channels = ["i_tm", "omega_ind", "u_po"]
[roles]
table = "tt2"
plain = "rt1"
gyro = "fg1"
"""
SERVO = '[devices.tt2.servo]\naxis = "inner"\nsources = ["fg1.u_po"]'
READER = '[devices.tt2.crossing_reader]\naxis = "inner"\nsteps = ["1 deg", "10 deg"]'


def rig(tmp_path, servo=SERVO, reader=READER, rate="100 deg/s", driver=False):
    text = RIG.format(servo=servo, reader=reader, rate=rate)
    if driver:
        text = text.replace('fmu = "positioner"\n[devices.tt2.envelope]',
                            'driver = { transport = "scpi", dialect = "acutrol", resource = '
                            '"TCPIP::127.0.0.1::5025::SOCKET" }\n[devices.tt2.envelope]', 1)
    p = tmp_path / "rig.toml"
    p.write_text(text)
    return load_rig(p)


def method(body: str) -> str:
    return ('method "servo"\nversion 1.0.0\npurpose "p"\ndut gyro { model "FG" serial required }\n'
            "rig {\n  table : table_2axis\n  plain : rate_table\n  gyro : channel\n}\n"
            f"sequence {{\n{body}\n}}\n")


POLAR = ("  mount dut on table: y along spindle, x along east\n"
         "  orient dut {y: polar_south, x: east}\n")


def check(tmp_path, body, **kw):
    return check_source(SourceText("m.itm", method(body)), rig(tmp_path, **kw))


def errors(res):
    return [(d.code, d.span.line, d.span.column) for d in res.sink.items if d.severity == "error"]


def test_servo_and_crossings_build_steps(tmp_path):
    res = check(tmp_path, POLAR + "  table.servo from gyro.u_po\n"
                "  record crossings of table every 10 deg over 360 deg as servo(position: \"S\")\n"
                "  table.stop")
    assert errors(res) == [], res.sink.render()
    steps = res.plan.sequence
    servo = next(s for s in steps if isinstance(s, P.ServoAxis))
    rec = next(s for s in steps if isinstance(s, P.RecordCrossings))
    U = 7.2921150e-5
    assert servo.axis == 1 and servo.source == "gyro"
    assert servo.rate == pytest.approx(U, rel=1e-12)  # IA along -p: the table turns at +U
    assert rec.step == pytest.approx(math.radians(10)) and rec.angle == pytest.approx(2 * math.pi)
    # 360 deg plus the way to the first mark, at the predicted rate
    assert rec.duration == pytest.approx((2 * math.pi + math.radians(10)) / U, rel=1e-9)
    assert rec.tags == {"position": "S"}
    assert {"C0_11", "t_e", "sense", "rate", "start"} <= set(rec.nominal)


REC = "  record crossings of table every {step} over {span}{timeout} as servo(position: \"S\")"


def rec(step="10 deg", span="360 deg", timeout=""):
    return REC.format(step=step, span=span, timeout=timeout)


SERVO_ON = POLAR + "  table.servo from gyro.u_po\n"


@pytest.mark.parametrize("body,code,marker", [
    (POLAR + "  table.axis(outer).servo from gyro.u_po", "E300", "table.axis(outer)"),
    (POLAR + "  table.servo from gyro.omega_ind", "E301", "table.servo"),
    ("  mount dut on table: x along spindle, y along east\n  orient dut {x: polar_south, y: east}\n"
     "  table.servo from gyro.u_po", "E302", "table.servo"),
    ("  mount dut on table: y along spindle, x along east\n"
     "  orient dut {y: equatorial_up, x: east}\n  table.servo from gyro.u_po", "E302",
     "table.servo"),
    (SERVO_ON + rec(step="5 deg"), "E304", "5 deg"),
    (SERVO_ON + rec(span="35 deg"), "E304", "35 deg"),
    (POLAR + rec(), "E305", "record crossings"),
    (SERVO_ON + "  table.stop\n" + rec(), "E305", "record crossings"),
    (SERVO_ON + rec(timeout=" timeout 2 h"), "E305", "2 h"),
    (POLAR + "  plain.servo from gyro.u_po", "E300", "plain.servo"),
    (POLAR + "  record crossings of plain every 10 deg over 360 deg as s(position: \"S\")",
     "E303", "record crossings"),
    (POLAR + "  table.servo from nothing.u_po", "E220", "table.servo"),
    (SERVO_ON + rec(step="10 s"), "E201", "10 s"),
    ("  table.servo from gyro.u_po", "E270", "table.servo"),
])
def test_located_diagnostics(tmp_path, body, code, marker):
    text = method(body)
    line = next(i for i, ln in enumerate(text.splitlines(), 1)
                if marker in ln and (marker != "table.servo" or "servo from" in ln))
    col = text.splitlines()[line - 1].index(marker) + 1
    res = check(tmp_path, body)
    assert (code, line, col) in errors(res), res.sink.render()
    assert res.plan is None


def test_rate_envelope(tmp_path):
    res = check(tmp_path, POLAR + "  table.servo from gyro.u_po", rate="1 deg/h")
    assert ("E204", 13, 3) in errors(res), res.sink.render()
    assert "servo rate" in res.sink.render()


def test_servo_on_a_driver_bound_table_is_refused_at_check_time(tmp_path):
    res = check(tmp_path, POLAR + "  table.servo from gyro.u_po\n"
                "  record crossings of table every 10 deg over 360 deg as servo(position: \"S\")",
                driver=True)
    errs = errors(res)
    assert ("E306", 13, 3) in errs and ("E306", 14, 3) in errs, res.sink.render()
    assert "not supported by this dialect" in res.sink.render()


def test_rig_file_declarations_are_validated(tmp_path):
    from inertest_dsl.errors import ConfigError

    for bad, what in [('[devices.tt2.servo]\naxis = "middle"', "servo.axis"),
                      ('[devices.tt2.servo]\nlock_tol = "3 s"', "voltage"),
                      ('[devices.tt2.crossing_reader]\nsteps = []', "steps")]:
        with pytest.raises(ConfigError, match=what):
            rig(tmp_path, servo=bad, reader="")


def test_observability_of_servo_schemes(tmp_path):
    """One polar position cannot separate w0 from kI, kO from kIO, kS from kIS (E280)."""
    proc = ('procedure t.one(servo_table: servo_table, gyro: channel)\n'
            '  estimator gyro.servo_polar\n{\n'
            '  mount dut on servo_table: y along spindle, x along east\n'
            '  orient dut {y: polar_south, x: east}\n'
            '  servo_table.servo from gyro.u_po\n'
            '  record crossings of servo_table every 10 deg over 360 deg as servo(position: "S")\n'
            '}\n')
    text = method("  r = t.one(servo_table: table, gyro: gyro)").replace("sequence {",
                                                                        proc + "sequence {")
    res = check_source(SourceText("m.itm", text), rig(tmp_path))
    msgs = [d.message for d in res.sink.items if d.code == "E280"]
    assert msgs and "rank 5 of 8" in msgs[0], res.sink.render()


def test_crossing_tags_are_checked_like_record_tags(tmp_path):
    res = check(tmp_path, POLAR + "  table.servo from gyro.u_po\n"
                "  record crossings of table every 10 deg over 360 deg as servo(\"S\", "
                "note: [1, 2], flag: true)\n"
                "  table.stop")
    got = [(d.code, d.message) for d in res.sink.items if d.severity == "error"]
    assert ("E211", "record tags are named: 'as servo(position: \"S\")'") in got
    assert any(c == "E201" and "tag 'note' must be a quantity or a string, got" in m
               for c, m in got), got
    assert not any("'flag'" in m for _, m in got), got  # a boolean tag is kept, as in `record`
