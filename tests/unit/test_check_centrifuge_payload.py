"""E320: a spin above the arm's capacity with the payload of the driver binding is refused at
check time (located), before anything is sent; without payload and capacity only E206 applies."""

from __future__ import annotations

from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText

RIG = """
name = "payload"
[devices.cf1]
kind = "centrifuge"
driver = {{ transport = "scpi", dialect = "acutrol-centrifuge", resource = "TCPIP::127.0.0.1::1::SOCKET"{extra} }}
[devices.cf1.envelope]
radius = "1.0 m"
rate = "600 rpm"
acceleration = "60 g"
[devices.ak50]
kind = "accelerometer"
channels = ["u"]
driver = {{ transport = "scpi", dialect = "keysight-344xx", resource = "TCPIP::127.0.0.1::1::SOCKET" }}
[roles]
arm = "cf1"
hgmeter = "ak50.u"
"""

METHOD = """method "payload"
version 1.0.0
purpose "spin levels against the capacity"
dut accelerometer { model "AK-50" serial required }
rig { arm : centrifuge  hgmeter : voltmeter }
sequence {
  arm.spin 45 g
  arm.spin LEVEL
  arm.stop
}
"""


def _check(tmp_path, extra: str, level: str):
    p = tmp_path / "rig.toml"
    p.write_text(RIG.format(extra=extra), encoding="utf-8")
    return check_source(SourceText("m.itm", METHOD.replace("LEVEL", level)), load_rig(p))


def _errors(res):
    return [(d.code, d.span.line, d.span.column) for d in res.sink.items if d.severity == "error"]


def test_spin_above_capacity_per_payload_is_E320_located(tmp_path):
    res = _check(tmp_path, ', payload = "2 kg", capacity = "100 g*kg"', "55 g")
    assert _errors(res) == [("E320", 8, 3)], res.sink.render()
    text = res.sink.render()
    assert "capacity 100 g*kg with the 2 kg payload (50 g)" in text and "rig.toml:5" in text
    assert res.plan is None


def test_within_capacity_or_without_payload_passes(tmp_path):
    assert _check(tmp_path, ', payload = "2 kg", capacity = "100 g*kg"', "50 g").ok
    assert _check(tmp_path, "", "55 g").ok                      # only the 60 g rating applies
    res = _check(tmp_path, "", "61 g")
    assert [e[0] for e in _errors(res)] == ["E206"]


def test_stage_move_on_a_driver_bound_centrifuge_is_E321_located(tmp_path):
    """The stage index of the FMU rig's arm has no driver command: refused before anything is
    sent, not half-way through the run."""
    p = tmp_path / "rig.toml"
    p.write_text(RIG.format(extra=""), encoding="utf-8")
    text = METHOD.replace("  arm.spin LEVEL\n", "  arm.move 45 deg\n")
    res = check_source(SourceText("m.itm", text), load_rig(p))
    assert _errors(res) == [("E321", 8, 3)], res.sink.render()
    assert "no stage command" in res.sink.render() and res.plan is None
