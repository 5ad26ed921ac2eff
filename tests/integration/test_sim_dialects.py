"""Dialect files: every shipped dialect validates; bad ones fail in one line naming file and key."""

from __future__ import annotations

import re

import tomllib
from pathlib import Path

import pytest

from inertest_dsl.errors import ConfigError
from rigs.dialects import DIALECT_DIR, available, load_dialect, resolve_dialect, template_regex, validate_dialect
from rigs.dialects.registers import decode, encode
from rigs.dialects import RegisterSpec

SHIPPED = available()


def test_the_promised_dialects_ship() -> None:
    for name in ("acutrol", "aerosmith", "watlow-f4", "watlow-f4t", "espec", "thermotron", "csz",
                 "keysight-344xx"):
        assert name in SHIPPED


@pytest.mark.parametrize("name", SHIPPED)
def test_dialect_validates_and_declares_provenance(name: str) -> None:
    d = load_dialect(name)
    assert d.source and isinstance(d.verified, bool)
    assert d.name == name


@pytest.mark.parametrize("name", SHIPPED)
def test_every_template_is_matched_by_its_simulator_regex(name: str) -> None:
    d = load_dialect(name)
    fields = {"value": -12.5, "axis": 1, "loop": 1, "mode": next(iter(d.modes.values()), "OFF"), "n": 7,
              "text": "PINK"}
    for verb, cmd in d.commands.items():
        for tpl in cmd.sends:
            line = tpl.format(**fields)
            m = template_regex(tpl).match(line)
            assert m, (verb, tpl, line)
            spec = re.search(r"\{value(:[^}]*)?\}", tpl)
            if spec:  # the value as the template formats it (a count is sent as an integer)
                sent = ("{value" + (spec.group(1) or "") + "}").format(value=fields["value"])
                assert float(m.group("value")) == pytest.approx(float(sent))


def test_aliases_resolve() -> None:
    assert load_dialect("watlow_f4t_modbus").name == "watlow-f4t"
    assert load_dialect("keysight_344xx").name == "keysight-344xx"
    assert load_dialect("espec_ascii").name == "espec"


def test_unknown_key_is_one_line_error_naming_file_and_key(tmp_path: Path) -> None:
    text = (DIALECT_DIR / "acutrol.toml").read_text().replace("[settle]", "[settle]\nhodl_s = 1")
    bad = tmp_path / "mine.toml"
    bad.write_text(text)
    with pytest.raises(ConfigError) as exc:
        load_dialect(bad)
    msg = str(exc.value)
    assert "mine.toml" in msg and "settle.hodl_s" in msg and "\n" not in msg


def test_unknown_verb_and_unknown_template_field_are_rejected() -> None:
    data = tomllib.loads((DIALECT_DIR / "espec.toml").read_text())
    data["commands"]["set_tempreature"] = {"send": "TEMP, S{value:.1f}"}
    with pytest.raises(ConfigError, match="set_tempreature"):
        validate_dialect(data, "espec.toml")
    data = tomllib.loads((DIALECT_DIR / "espec.toml").read_text())
    data["commands"]["set_temperature"]["send"] = "TEMP, S{val:.1f}"
    with pytest.raises(ConfigError, match=r"\{val\}"):
        validate_dialect(data, "espec.toml")


def test_rig_file_map_overrides_and_inline_dialects() -> None:
    d = resolve_dialect({"dialect": "acutrol", "map": {"move_to": ":D:P {axis}, {value:.3f}"}}, "lab.toml")
    assert d.commands["move_to"].send == ":D:P {axis}, {value:.3f}" and d.commands["move_to"].unit == "deg"
    inline = tomllib.loads((DIALECT_DIR / "watlow-f4.toml").read_text())
    inline["name"] = "my-f4"
    assert resolve_dialect({"dialect": inline}, "lab.toml").name == "my-f4"
    with pytest.raises(ConfigError, match="lab.toml.*registers.pv.adress"):
        resolve_dialect({"dialect": "watlow-f4", "registers": {"pv": {"adress": 1}}}, "lab.toml")
    with pytest.raises(ConfigError, match="unknown dialect"):
        resolve_dialect({"dialect": "nope"}, "lab.toml")


@pytest.mark.parametrize("spec, value, words", [
    (RegisterSpec(address=100, type="int16", scale=10, unit="degC"), 273.15 + 23.0, [230]),
    (RegisterSpec(address=100, type="int16", scale=10, unit="degC"), 273.15 - 40.0, [(-400) & 0xFFFF]),
    (RegisterSpec(address=2820, type="float32", word_order="little", unit="degC"), 273.15 + 25.0, [0x0000, 0x41C8]),
    (RegisterSpec(address=2820, type="float32", word_order="big", unit="degC"), 273.15 + 25.0, [0x41C8, 0x0000]),
])
def test_register_codec_matches_protocols_examples(spec: RegisterSpec, value: float, words: list[int]) -> None:
    assert encode(spec, value) == words
    assert decode(spec, words) == pytest.approx(value, abs=1e-3)
