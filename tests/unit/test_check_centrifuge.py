"""Checks of the centrifuge, coil and supply statements against examples/rigs/virtual.toml:
the DUT on the arm (E235 at check time), coil current and supply voltage (E209), arm
directions (E271), and the plan's record of the arm radius."""

from __future__ import annotations

from pathlib import Path

import pytest

from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

RIG = load_rig(Path(__file__).resolve().parents[2] / "examples/rigs/virtual.toml")

HEAD = """method "centrifuge checks"
version 1.0.0
purpose "checks"
dut accelerometer {{
  model "AK-50"
  serial required
}}
rig {{
  arm : centrifuge
  hgmeter : voltmeter
  head : dividing_head(axes: 1, spindle: horizontal)
  meter : voltmeter
  coils : helmholtz
  supply : power_supply
}}
sequence {{
{body}
}}
"""


def _check(body: str):
    res = check_source(SourceText("m.itm", HEAD.format(body=body)), RIG)
    return res, [d for d in res.sink.items if d.severity == "error"]


def test_dut_on_the_arm_gets_its_kinematics_and_the_radius_is_in_the_plan():
    res, errors = _check("  mount dut on arm: x along inward, z along spin\n"
                         "  arm.spin 20 g\n  record hgmeter for 2 s as level()\n  arm.stop")
    assert not errors, res.sink.render()
    rec = next(s for s in res.plan.sequence if s.op == "record")
    assert rec.nominal["f_x"] == pytest.approx(20 * 9.80665, rel=1e-12)
    assert rec.nominal["f_z"] == pytest.approx(RIG.site.gravity, rel=1e-12)
    assert res.plan.role("arm").radius == pytest.approx(1.0)


def test_over_range_is_found_at_check_time():
    """52 g on the arm is within the machine (60 g) but beyond the DUT's 50 g input range."""
    res, errors = _check("  mount dut on arm: x along inward, z along spin\n"
                         "  arm.spin 52 g\n  record hgmeter for 2 s as level()\n  arm.stop")
    assert [d.code for d in errors] == ["E235"], res.sink.render()
    assert "input range" in errors[0].message
    _, errors = _check("  mount dut on arm: x along inward, z along spin\n  arm.spin 61 g")
    assert [d.code for d in errors] == ["E206"]


def test_unknown_arm_direction_is_located():
    res, errors = _check("  mount dut on arm: x along spindle, z along spin")
    assert [d.code for d in errors] == ["E271"]
    assert "inward" in errors[0].message and errors[0].span.line == 17


@pytest.mark.parametrize("body, what", [
    ("  coils.field 2.5 mT along x", "field"),
    ("  supply.voltage 19 V", "supply voltage"),
    ("  supply.voltage -1 V", "supply voltage"),
])
def test_coil_field_and_supply_voltage_envelope(body, what):
    res, errors = _check(body)
    assert {d.code for d in errors} == {"E209"}, res.sink.render()
    assert errors[0].message.startswith(what)


def test_coil_current_of_the_weakest_pair(tmp_path):
    text = (Path(__file__).resolve().parents[2] / "examples/rigs/virtual.toml").read_text()
    p = tmp_path / "rig.toml"
    p.write_text(text.replace('current = "20 A"', 'current = "12 A"'), encoding="utf-8")
    res = check_source(SourceText("m.itm", HEAD.format(body="  coils.field 1.5 mT along x")),
                       load_rig(p))
    errors = [d for d in res.sink.items if d.severity == "error"]
    assert [d.code for d in errors] == ["E209"], res.sink.render()
    assert "coil current of 15 A" in errors[0].message and "12 A" in errors[0].message


def test_supply_and_field_steps_are_planned():
    res, errors = _check("  supply.voltage 16 V\n  coils.field 1 mT along -y\n  coils.off\n"
                         "  supply.off")
    assert not errors, res.sink.render()
    ex = [(s.kind, s.params) for s in res.plan.sequence if s.op == "excite"]
    assert ex[0] == ("voltage", {"voltage": 16.0})
    assert ex[1][0] == "field" and ex[1][1]["axis"] == [0.0, -1.0, 0.0]
    assert [k for k, _ in ex[2:]] == ["off", "off"]
