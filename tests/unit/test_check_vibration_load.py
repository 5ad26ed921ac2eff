"""E235 adds the vibration to the static load: a record during a shaker excitation (vibration on
a rotating table, during a centrifuge run, in a parallel branch) is over the DUT's input range
when the static specific force plus the vibration peak along the shaker axis is; neither alone."""

from __future__ import annotations

import pytest

import rig_sections as R
from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

SHAKER = {"frequency": ["5 Hz", "3 kHz"], "acceleration": "50 g", "force": "50000 N",
          "displacement": "25 mm", "velocity": "2 m/s", "moving_mass": "7.5 kg"}


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    text = R.rig_text("vibration load", [
        R.site(),
        R.device("rt1", "rate_table", spindle="vertical", fmu="positioner", settle="0.1 s",
                 envelope={"angle": ["-1e9 deg", "1e9 deg"], "rate": "500 deg/s",
                           "accel": "200 deg/s^2"}),
        R.centrifuge("cf1", radius=1.0, rate="600 rpm", acceleration="60 g"),
        R.device("shk1", "shaker", fmu="shaker", spindle="vertical", envelope=SHAKER,
                 parameters={"psd_flat": "20 0.01, 2000 0.01"}),
        R.device("slip1", "shaker", fmu="shaker", spindle="horizontal", axis=[1.0, 0.0, 0.0],
                 envelope=SHAKER),
        R.accelerometer("acc1", input_range="10 g")],
        {"table": "rt1", "arm": "cf1", "vib": "shk1", "slip": "slip1", "meter": "acc1"})
    p = tmp_path_factory.mktemp("vibload") / "rig.toml"
    p.write_text(text, encoding="utf-8")
    return load_rig(p)


def check(rig, body: str):
    src = ('method "load"\nversion 1.0.0\npurpose "E235 with vibration"\n'
           'dut accel { model "A" serial required }\n'
           "rig {\n  table : rate_table\n  arm : centrifuge\n  vib : shaker\n  slip : shaker\n"
           "  meter : channel\n}\n"
           f"sequence {{\n{body}\n}}\n")
    res = check_source(SourceText("load.itm", src), rig)
    return res, [d for d in res.sink.items if d.severity == "error"]


TABLE = "  mount dut on table: z along spindle, x along north\n  table.rate 30 deg/s\n"


@pytest.mark.parametrize("peak, flagged", [("9.5 g", True), ("8.5 g", False)])
def test_vertical_vibration_on_a_rotating_table(rig, peak, flagged):
    """z up on a turning table: f_z = g static; a vertical sine of 9.5 g peak makes 10.5 g."""
    res, errors = check(rig, TABLE + f"  during vib.sine 100 Hz at {peak} pk {{\n"
                                     "    record meter for 5 s as r()\n  }\n  table.stop")
    codes = [d.code for d in errors]
    if not flagged:
        assert codes == [], res.sink.render()
        return
    assert codes == ["E235"], res.sink.render()
    d = errors[0]
    text = res.sink.render()
    assert d.span.line == 16  # the record, inside the during block
    assert "with the vibration 10.5004 g (static 1.00041 g plus" in text, text
    assert "peak 9.5 g)) exceeds the input range 10 g of role 'meter' (device 'acc1'" in text
    assert "sine of role 'vib' (line 15" in text, text


def test_static_load_alone_is_within_and_vibration_alone_is_within(rig):
    """Neither the 8 g arm load nor the 3 g slip-table vibration exceeds 10 g alone."""
    base = ("  mount dut on arm: x along inward, z along spin\n  arm.spin 8 g\n"
            "  record meter for 5 s as r()\n  arm.stop\n"
            "  mount dut on table: z along spindle, x along north\n"
            "  during slip.sine 100 Hz at 3 g pk {\n    record meter for 5 s as r()\n  }")
    res, errors = check(rig, base)
    assert errors == [], res.sink.render()


def test_vibration_during_a_centrifuge_run(rig):
    """x inward at 8 g; a horizontal slip-table axis sweeps through x as the arm turns: 11 g."""
    res, errors = check(rig, "  mount dut on arm: x along inward, z along spin\n  arm.spin 8 g\n"
                             "  during slip.sine 100 Hz at 3 g pk {\n"
                             "    record meter for 5 s as r()\n  }\n  arm.stop")
    assert [d.code for d in errors] == ["E235"], res.sink.render()
    assert "with the vibration 11 g (static 8 g plus the sine of role 'slip'" in res.sink.render()
    # the vertical shaker adds along z only: g + 3 g is within
    res, errors = check(rig, "  mount dut on arm: x along inward, z along spin\n  arm.spin 8 g\n"
                             "  during vib.sine 100 Hz at 3 g pk {\n"
                             "    record meter for 5 s as r()\n  }\n  arm.stop")
    assert errors == [], res.sink.render()


def test_parallel_branch_and_a_held_excitation(rig):
    res, errors = check(rig, TABLE + "  parallel {\n    vib.sine 100 Hz at 9.5 g pk for 10 s\n"
                                     "    record meter for 5 s as r()\n  }\n  table.stop")
    assert [d.code for d in errors] == ["E235"], res.sink.render()
    # the record's branch first: the later branch's excitation still counts, once
    res, errors = check(rig, TABLE + "  parallel {\n    record meter for 5 s as r()\n"
                                     "    vib.sine 100 Hz at 9.5 g pk for 10 s\n  }\n"
                                     "  table.stop")
    assert [d.code for d in errors] == ["E235"], res.sink.render()
    assert errors[0].span.line == 16
    # an excitation that ended before the record does not count
    res, errors = check(rig, TABLE + "  vib.sine 100 Hz at 9.5 g pk for 10 s\n"
                                     "  record meter for 5 s as r()\n  table.stop")
    assert errors == [], res.sink.render()
    # one left on does, until it is switched off
    res, errors = check(rig, TABLE + "  vib.sine 100 Hz at 9.5 g pk\n"
                                     "  record meter for 5 s as a()\n  vib.off\n"
                                     "  record meter for 5 s as b()\n  table.stop")
    assert [d.code for d in errors] == ["E235"], res.sink.render()
    assert errors[0].span.line == 16


@pytest.mark.parametrize("rms, flagged", [("3.1 g", True), ("2.9 g", False)])
def test_random_profile_counts_three_sigma(rig, rms, flagged):
    """A random drive peaks at 3 x rms (the clipping): 3.1 g rms and gravity make 10.3 g."""
    res, errors = check(rig, TABLE + f"  parallel {{\n    vib.random profile \"flat\" at {rms} "
                                     "rms for 10 s\n    record meter for 5 s as r()\n  }\n"
                                     "  table.stop")
    assert [d.code for d in errors] == (["E235"] if flagged else []), res.sink.render()


def test_a_confirmed_over_range_record_is_not_flagged(rig):
    """An over-range record by design (tag over_range: "confirmed") stays exempt, also when a
    later parallel branch vibrates during it."""
    for body in ("  during vib.sine 100 Hz at 9.5 g pk {\n"
                 "    record meter for 5 s as r(over_range: \"confirmed\")\n  }\n",
                 "  parallel {\n    record meter for 5 s as r(over_range: \"confirmed\")\n"
                 "    vib.sine 100 Hz at 9.5 g pk for 10 s\n  }\n"):
        res, errors = check(rig, TABLE + body + "  table.stop")
        assert errors == [], res.sink.render()
