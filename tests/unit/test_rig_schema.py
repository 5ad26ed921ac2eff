"""``inertest schema rig`` describes what ``load_rig`` accepts (issue 7 item 18)."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import jsonschema
import pytest

from inertest_dsl.cli import main
from inertest_dsl.errors import ConfigError
from inertest_dsl.rigfile import ENVELOPE_KEYS, THERMAL_KEYS, load_rig, rig_schema

ROOT = Path(__file__).resolve().parents[2]
RIG_FILES = sorted((ROOT / "examples").rglob("*.toml")) + sorted((ROOT / "grammar" / "samples").rglob("*.toml"))


@pytest.fixture(scope="module")
def validator():
    schema = rig_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def test_there_are_rig_files():
    assert {"virtual.toml", "virtual-lab.toml", "lab.toml"} <= {p.name for p in RIG_FILES}


@pytest.mark.parametrize("path", RIG_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_shipped_rig_files_validate(validator, path):
    load_rig(path)  # the loader accepts it ...
    errors = [f"{'.'.join(map(str, e.path))}: {e.message}"
              for e in validator.iter_errors(tomllib.loads(path.read_text("utf-8")))]
    assert errors == []  # ... and so does the published schema


def test_cli_prints_the_same_schema(capsys):
    assert main(["schema", "rig"]) == 0
    assert json.loads(capsys.readouterr().out) == json.loads(json.dumps(rig_schema()))


def test_every_quantity_key_is_a_string_in_the_schema():
    dev = rig_schema()["$defs"]["Device"]["properties"]
    assert set(dev["envelope"]["properties"]) == set(ENVELOPE_KEYS)
    assert set(dev["thermal"]["properties"]) == {k for t in THERMAL_KEYS.values() for k in t}
    assert dev["envelope"]["properties"]["rate"]["type"] == "string"
    assert dev["envelope"]["properties"]["angle"]["items"]["type"] == "string"
    assert rig_schema()["$defs"]["Site"]["properties"]["latitude"]["type"] == "string"


@pytest.mark.parametrize("edit", [
    ('rate = "30 deg/s"', "rate = 30"),           # a bare number where a quantity belongs
    ('latitude = "50.45 deg"', "latitude = 50.45"),
    ('settle = "2 s"', "settle = 2"),
    ('ramp = "3 K/min"', 'ramp = "3 K/min"\nspeed = "1 m/s"'),  # an unknown envelope key
    ('kind = "rate_table"', 'kind = "rate_tabel"'),
])
def test_schema_and_loader_reject_the_same_mistakes(validator, tmp_path, edit):
    text = (ROOT / "examples" / "rigs" / "virtual.toml").read_text("utf-8")
    old, new = edit
    assert old in text
    bad = text.replace(old, new, 1)
    p = tmp_path / "bad.toml"
    p.write_text(bad, encoding="utf-8")
    with pytest.raises(ConfigError):
        load_rig(p)
    assert list(validator.iter_errors(tomllib.loads(bad)))
