"""A temperature difference written in degC is a difference (conventions §3.4)."""

from __future__ import annotations

from pathlib import Path

from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

RIG = Path(__file__).resolve().parents[2] / "examples/rigs/virtual.toml"

METHOD = """
method "differences"
version 1.0.0
purpose "temperature differences"
dut accelerometer { model "AK-10" serial required }
rig { head : dividing_head(axes: 1)  chamber : climatic_chamber  meter : voltmeter }
sequence {
  tc = thermal.accel_linear(chamber: chamber, head: head, meter: meter, T_test: 40 degC,
                            tolerance: 0.3 degC, T_u: 0.2 degC)
}
"""


def test_degc_differences_become_kelvin_differences():
    res = check_source(SourceText("m.itm", METHOD), load_rig(RIG))
    assert res.ok, res.sink.render()
    call = next(s for s in res.plan.sequence if s.op == "begin_call")
    assert abs(call.params["T_u"] - 0.2) < 1e-12
    assert abs(call.params["tolerance"] - 0.3) < 1e-12
    soak = next(s for s in res.plan.sequence if s.op == "soak")
    assert abs(soak.tolerance - 0.3) < 1e-12


def test_a_time_is_not_a_temperature_difference():
    res = check_source(SourceText("m.itm", METHOD.replace("T_u: 0.2 degC", "T_u: 2 s")),
                       load_rig(RIG))
    assert "E201" in res.sink.codes()
    assert any("temperature difference" in d.message for d in res.sink.errors)
