"""Shaker statements on a driver-bound vibration controller: located E360-E364 at check time."""

from __future__ import annotations

from pathlib import Path

import pytest

from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from rigs.dialects import DIALECT_DIR

RIG = """name = "driver shaker"
[devices.shk1]
kind = "shaker"
spindle = "vertical"
driver = {{ transport = "scpi", dialect = "{dialect}", resource = "TCPIP::10.0.0.7::5025::SOCKET", profiles = {{ nav = 3, long = 4 }} }}
[devices.shk1.envelope]
frequency = ["5 Hz", "3 kHz"]
acceleration = "50 g"
force = "5000 N"
displacement = "12.5 mm"
velocity = "1.5 m/s"
{mass}
[devices.shk1.parameters]
psd_nav = "20 0.002, 80 0.01, 350 0.01, 2000 0.002"
psd_spare = "20 0.002, 2000 0.002"

[devices.dmm1]
kind = "voltmeter"
driver = {{ transport = "scpi", dialect = "keysight-344xx", resource = "TCPIP::10.0.0.8::5025::SOCKET" }}

[roles]
vib = "shk1"
meter = "dmm1"
"""

METHOD = """method "driver shaker"
version 1.0.0
purpose "check"
dut accelerometer {{ model "AV-20" serial required }}
rig {{ vib : shaker  meter : voltmeter }}
sequence {{
{body}
  vib.off
}}
"""


def _rig(tmp_path: Path, dialect: str = "generic-vcs", mass: str = 'moving_mass = "7.5 kg"'):
    p = tmp_path / "rig.toml"
    p.write_text(RIG.format(dialect=dialect, mass=mass), encoding="utf-8")
    return load_rig(p)


def errors(rig, body: str) -> list[tuple[str, str, int, int]]:
    res = check_source(SourceText("m.itm", METHOD.format(body=body)), rig)
    return [(d.code, d.message, d.span.line, d.span.column) for d in res.sink.items
            if d.severity == "error"]


def _dialect_without(tmp_path: Path, *drop: str) -> str:
    lines = (DIALECT_DIR / "generic-vcs.toml").read_text().splitlines()
    out = tmp_path / "my-vcs.toml"
    out.write_text("\n".join(ln for ln in lines if not ln.startswith(drop)) + "\n")
    return str(out)


def test_a_clean_driver_method_passes(tmp_path):
    assert errors(_rig(tmp_path), "  vib.sine 100 Hz at 5 g pk for 1 s\n"
                                  "  vib.sweep 20 Hz to 200 Hz at 1 g pk rate 2 oct/min\n"
                                  "  vib.random profile \"nav\" at 1 g rms for 2 s\n"
                                  "  vib.shock half_sine 20 g 11 ms") == []


def test_profile_not_stored_in_the_controller(tmp_path):
    d = errors(_rig(tmp_path), '  vib.random profile "spare" for 2 s')
    assert [c for c, *_ in d] == ["E361"], d
    code, msg, line, col = d[0]
    assert "nav, long" in msg and "spare = <test number>" in msg and (line, col) == (7, 3)


def test_profile_without_a_psd_cannot_be_checked(tmp_path):
    d = errors(_rig(tmp_path), '  vib.random profile "long" at 1 g rms for 2 s')
    assert [c for c, *_ in d] == ["E363"] and "psd_long" in d[0][1], d


def test_dialect_without_the_commands_or_the_shape(tmp_path):
    no_shock = _dialect_without(tmp_path, "start_shock")
    d = errors(_rig(tmp_path, dialect=no_shock), "  vib.shock half_sine 20 g 11 ms")
    assert [c for c, *_ in d] == ["E360"] and "start_shock" in d[0][1], d
    no_trap = _dialect_without(tmp_path, "trapezoid")
    d = errors(_rig(tmp_path, dialect=no_trap), "  vib.shock trapezoid 20 g 5 ms")
    assert [c for c, *_ in d] == ["E362"] and "half_sine" in d[0][1], d
    assert d[0][2:] == (7, 3)


def test_envelope_the_driver_needs(tmp_path):
    d = errors(_rig(tmp_path, mass=""), "  vib.sine 100 Hz at 5 g pk for 1 s")
    assert [c for c, *_ in d] == ["E364"] and "moving_mass" in d[0][1], d


@pytest.mark.parametrize("body", ['  vib.random profile "spare" for 2 s',
                                  "  vib.shock half_sine 20 g 11 ms"])
def test_the_fmu_bound_shaker_is_not_concerned(tmp_path, body):
    text = RIG.format(dialect="generic-vcs", mass='moving_mass = "7.5 kg"')
    text = text.replace('driver = { transport = "scpi", dialect = "generic-vcs", resource = '
                        '"TCPIP::10.0.0.7::5025::SOCKET", profiles = { nav = 3, long = 4 } }',
                        'fmu = "shaker"')
    p = tmp_path / "fmu.toml"
    p.write_text(text, encoding="utf-8")
    assert errors(load_rig(p), body) == []
