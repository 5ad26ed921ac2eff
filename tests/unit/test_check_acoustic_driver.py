"""Acoustic statements on a driver-bound sound-level controller: located E365-E367."""

from __future__ import annotations

from pathlib import Path

from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from rigs.dialects import DIALECT_DIR

RIG = """name = "driver acoustic"
[devices.ac1]
kind = "acoustic"
driver = {{ transport = "scpi", dialect = "{dialect}", resource = "TCPIP::10.0.0.8::5025::SOCKET" }}
[devices.ac1.envelope]
{envelope}
[devices.ac1.parameters]
{parameters}

[devices.dmm1]
kind = "voltmeter"
driver = {{ transport = "scpi", dialect = "keysight-344xx", resource = "TCPIP::10.0.0.9::5025::SOCKET" }}

[roles]
horn = "ac1"
meter = "dmm1"
"""

METHOD = """method "driver acoustic"
version 1.0.0
purpose "check"
dut accelerometer { model "AV-20" serial required }
rig { horn : acoustic  meter : voltmeter }
sequence {
  horn.level 140 dB for 1 s
  horn.off
}
"""
ENV = 'level = "150 dB_SPL"\nfrequency = ["45 Hz", "10 kHz"]'


def errors(tmp_path: Path, envelope: str = ENV, parameters: str = "",
           dialect: str = "generic-acoustic"):
    p = tmp_path / "rig.toml"
    p.write_text(RIG.format(envelope=envelope, parameters=parameters, dialect=dialect),
                 encoding="utf-8")
    res = check_source(SourceText("m.itm", METHOD), load_rig(p))
    return [(d.code, d.message, d.span.line, d.span.column) for d in res.sink.items
            if d.severity == "error"]


def test_a_complete_binding_checks_clean(tmp_path) -> None:
    assert errors(tmp_path, parameters='par_f_lo = "100 Hz"\npar_f_hi = "8 kHz"') == []


def test_an_envelope_without_the_driver_limits_is_e365(tmp_path) -> None:
    d = errors(tmp_path, envelope='frequency = ["45 Hz", "10 kHz"]')
    assert [(c, ln, col) for c, _, ln, col in d] == [("E365", 7, 3)] and "level" in d[0][1]


def test_a_band_outside_the_frequency_range_is_e367(tmp_path) -> None:
    d = errors(tmp_path, parameters='par_f_hi = "12 kHz"')
    assert [c for c, *_ in d] == ["E367"] and "[45, 12000] Hz" in d[0][1], d
    d = errors(tmp_path, parameters="par_f_lo = 9000.0\npar_f_hi = 500.0")
    assert [c for c, *_ in d] == ["E367"] and "empty" in d[0][1], d


def test_a_dialect_without_the_level_commands_is_e366(tmp_path) -> None:
    lines = (DIALECT_DIR / "generic-acoustic.toml").read_text().splitlines()
    mine = tmp_path / "my-acoustic.toml"
    mine.write_text("\n".join(ln for ln in lines if not ln.startswith("start ")) + "\n")
    d = errors(tmp_path, dialect=str(mine))
    assert [c for c, *_ in d] == ["E366"] and "missing start" in d[0][1], d


def test_an_fmu_bound_source_is_not_checked_as_a_driver(tmp_path) -> None:
    p = tmp_path / "rig.toml"
    p.write_text(RIG.format(envelope='frequency = ["45 Hz", "10 kHz"]', parameters="",
                            dialect="generic-acoustic").replace(
        'driver = { transport = "scpi", dialect = "generic-acoustic", '
        'resource = "TCPIP::10.0.0.8::5025::SOCKET" }', 'fmu = "acoustic_chamber"'),
        encoding="utf-8")
    res = check_source(SourceText("m.itm", METHOD), load_rig(p))
    assert not [d for d in res.sink.items if d.code.startswith("E36")]
