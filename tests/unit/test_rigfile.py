"""Rig files: a valid rig loads to SI; every mistake is a one-line ConfigError naming the file,
the key and the line; ``inertest schema rig|plan`` print valid JSON Schema."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from inertest_dsl.cli import main
from inertest_dsl.errors import ConfigError
from inertest_dsl.rigfile import load_rig

ROOT = Path(__file__).resolve().parents[2]
VIRTUAL = ROOT / "examples" / "rigs" / "virtual.toml"
BASE = VIRTUAL.read_text("utf-8")


def test_virtual_rig_loads_to_si():
    rig = load_rig(VIRTUAL)
    assert rig.name == "virtual" and rig.path == str(VIRTUAL) and len(rig.sha256) == 64
    assert math.isclose(rig.site.latitude, math.radians(50.45), rel_tol=1e-12)
    assert math.isclose(rig.site.gravity, 9.8107, rel_tol=1e-12)
    assert math.isclose(rig.site.gravity_u, 1e-5, rel_tol=1e-12)
    head = rig.devices["odg5"]
    assert head.kind == "dividing_head" and head.axis_vector() == (0.0, 1.0, 0.0)
    assert head.envelope["angle"] == pytest.approx((-4 * math.pi, 4 * math.pi), rel=1e-12)
    assert math.isclose(head.envelope["rate"], math.radians(30), rel_tol=1e-12)
    assert math.isclose(head.envelope["accel"], math.radians(60), rel_tol=1e-12)
    assert math.isclose(head.settle, 2.0)
    ch = rig.devices["ch1"]
    assert ch.envelope["temperature"] == pytest.approx((203.15, 373.15), rel=1e-12)
    assert math.isclose(ch.envelope["ramp"], 3 / 60, rel_tol=1e-12)
    assert math.isclose(ch.safe_temperature, 298.15)
    assert rig.roles["meter"] == "ak10.u" and rig.bound("meter")[0] == "ak10"
    rate_line = _line(BASE, 'rate = "30 deg/s"')
    assert rig.where("devices", "odg5", "rate") == f"{VIRTUAL}:{rate_line}"


def _line(text: str, needle: str) -> int:
    return next(i + 1 for i, ln in enumerate(text.splitlines()) if needle in ln)


# mutation of virtual.toml -> (text on the offending line, key named, words of the reason)
CASES = {
    "top-level key": (("", "bogus = 1\n"), "bogus = 1", "bogus", "Extra inputs"),
    "device key": (('fmu = "positioner"\nsettle', 'fmu = "positioner"\ncolour = "red"\nsettle'),
                   'colour = "red"', "devices.odg5.colour", "Extra inputs"),
    "device kind": (('kind = "dividing_head"', 'kind = "teleporter"'), 'kind = "teleporter"',
                    "devices.odg5.kind", "dividing_head"),
    "envelope key": (('rate = "30 deg/s"', 'speed = "30 deg/s"'), "speed =",
                     "devices.odg5.envelope.speed", "unknown envelope key"),
    "unknown unit": (('rate = "30 deg/s"', 'rate = "30 dg/s"'), 'rate = "30 dg/s"',
                     "devices.odg5.envelope.rate", "unknown unit 'dg/s'"),
    "malformed unit": (('rate = "30 deg/s"', 'rate = "30 deg/"'), 'rate = "30 deg/"',
                       "devices.odg5.envelope.rate", "unknown unit 'deg/'"),
    "wrong dimension": (('rate = "30 deg/s"', 'rate = "30 s"'), 'rate = "30 s"',
                        "devices.odg5.envelope.rate", "is a time, expected an angular rate"),
    "no unit": (('rate = "30 deg/s"', 'rate = "30"'), 'rate = "30"',
                "devices.odg5.envelope.rate", "has no unit"),
    "bare number": (('rate = "30 deg/s"', "rate = 30"), "rate = 30",
                    "devices.odg5.envelope.rate", "expected a quantity string"),
    "range shape": (('angle = ["-720 deg", "720 deg"]', 'angle = "720 deg"'), 'angle = "720 deg"',
                    "devices.odg5.envelope.angle", "expected [min, max]"),
    "range order": (('angle = ["-720 deg", "720 deg"]', 'angle = ["720 deg", "-720 deg"]'),
                    'angle = ["720 deg", "-720 deg"]', "devices.odg5.envelope.angle",
                    "is above max"),
    "ramp dimension": (('ramp = "3 K/min"', 'ramp = "3 K"'), 'ramp = "3 K"',
                       "devices.ch1.envelope.ramp", "is a temperature, expected a temperature rate"),
    "site latitude": (('latitude = "50.45 deg"', 'latitude = "50.45 m"'), 'latitude = "50.45 m"',
                      "site.latitude", "is a length, expected an angle"),
    "site gravity unit": (('gravity = "9.8107 m/s^2"', 'gravity = "9.8107 furlong"'),
                          'gravity = "9.8107 furlong"', "site.gravity", "unknown unit 'furlong'"),
    "settle": (('settle = "2 s"', 'settle = "2 deg"'), 'settle = "2 deg"', "devices.odg5.settle",
               "is an angle, expected a time"),
    "spindle": (('spindle = "horizontal"', 'spindle = "sideways"'), 'spindle = "sideways"',
                "devices.odg5.spindle", "'horizontal' or 'vertical'"),
    "safe temperature": (('safe_temperature = "25 degC"', 'safe_temperature = "25 V"'),
                         'safe_temperature = "25 V"', "devices.ch1.safe_temperature",
                         "is a voltage, expected a temperature"),
    "role target": (('head = "odg5"', 'head = "odg6"'), 'head = "odg6"', "roles.head",
                    "device 'odg6' is not defined"),
    "prior key": (("k1 = { sd = 2.0e-4 }", "k1 = { sigma = 2.0e-4 }"), "k1 = { sigma",
                  "devices.ak10.priors.k1.sigma", "Extra inputs"),
    "prior shape": (("k1 = { sd = 2.0e-4 }", "k1 = { mean = 0.1 }"), "k1 = { mean",
                    "devices.ak10.priors.k1", "expected { sd = ... }"),
    "prior sd": (("k1 = { sd = 2.0e-4 }", "k1 = { sd = -2.0e-4 }"), "k1 = { sd = -",
                 "devices.ak10.priors.k1.sd", "greater than or equal to 0"),
    "prior range": (("K0 = { sd = 0.05 }", "K0 = { low = 25.0, high = 24.0 }"), "K0 = { low",
                    "devices.ak10.priors.K0", "low 25.0 is not below high 24.0"),
    "prior number": (("K0 = { sd = 0.05 }", 'K0 = { sd = "5 cm/s^2" }'), "K0 = { sd =",
                     "devices.ak10.priors.K0.sd", "valid number"),
    "toml syntax": (("[roles]", "[roles"), "[roles", "not valid TOML", "Expected ']'"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_invalid_rig_gives_one_line_error(case, tmp_path):
    (old, new), line_text, key, words = CASES[case]
    text = new + BASE if old == "" else BASE.replace(old, new, 1)
    assert text != BASE
    path = tmp_path / "rig.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError) as ei:
        load_rig(path)
    msg = str(ei.value)
    assert "\n" not in msg
    line = _line(text, line_text)
    assert msg.startswith(f"{path}:{line}: "), msg
    assert key in msg and words in msg, msg


def test_missing_rig_file(tmp_path):
    with pytest.raises(ConfigError) as ei:
        load_rig(tmp_path / "nope.toml")
    assert str(ei.value).startswith(f"{tmp_path / 'nope.toml'}: cannot read rig file")


def test_cli_reports_a_bad_rig_in_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(BASE.replace('rate = "30 deg/s"', 'rate = "30 s"'), encoding="utf-8")
    code = main(["check", str(ROOT / "examples" / "methods" / "ak10_acceptance.itm"),
                 "--rig", str(bad)])
    err = capsys.readouterr().err.strip()
    assert code == 1
    assert err.count("\n") == 0 and err.startswith(f"error: {bad}:")
    assert "Traceback" not in err


@pytest.mark.parametrize("what, title", [("rig", "inertest rig file"), ("plan", "inertest plan")])
def test_schema_prints_valid_json(what, title, capsys):
    assert main(["schema", what]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["title"] == title and schema["type"] == "object"
    assert "properties" in schema
    if what == "rig":
        assert {"site", "devices", "roles"} <= set(schema["properties"])
        assert not {"path", "sha256", "text"} & set(schema["properties"])
    else:
        assert {"method_sha256", "rig_sha256", "sequence", "criteria"} <= set(schema["properties"])
