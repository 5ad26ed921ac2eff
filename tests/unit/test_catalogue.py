"""The device catalogue is the one list of device kinds: the rig loader, the checker, the fake
rig and the dialect validator read it; the command table covers every catalogue verb; the
driver binding's old ``kind`` key still loads, with a located warning."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from inertest_dsl import catalogue as C
from inertest_dsl.check import check_source
from inertest_dsl.check.commands import COMMANDS, STEP_RULES
from inertest_dsl.rigfile import RigFileWarning, load_rig, rig_schema
from inertest_dsl.source import SourceText
from inertest_dsl.units import split_quantity, temperature_difference

ROOT = Path(__file__).resolve().parents[2]


def test_every_kind_refers_to_known_verbs_envelope_keys_and_param_types():
    for k in C.KINDS.values():
        assert set(k.verbs) <= set(C.VERBS), k.name
        assert set(k.envelope) <= set(C.ENVELOPE_KEYS), k.name
        assert set(k.param_types) <= set(C.PARAM_TYPES), k.name
        assert k.family in C.SAFE_ORDER
        assert k.dialect_class in (None, *C.DIALECT_CLASSES)
        assert all(r in C.role_kinds() for r in k.serves), k.name
    for alias, target in C.ALIASES.items():
        assert C.kind(alias) is C.KINDS[target]


def test_command_table_covers_every_verb_and_step_class():
    assert set(COMMANDS) == set(C.VERBS)
    for cmd in COMMANDS.values():
        assert cmd.step in STEP_RULES and cmd.timing is not None
        assert tuple(o.name for o in cmd.operands) == tuple(o.name for o in C.VERBS[cmd.verb].operands)


def test_rig_loader_and_dialect_validator_take_their_lists_from_the_catalogue():
    from rigs.dialects import DialectSpec

    kinds = rig_schema()["$defs"]["Device"]["properties"]["kind"]["enum"]
    assert tuple(kinds) == C.DEVICE_KINDS
    assert DialectSpec.model_fields["kind"].annotation.__args__ == C.DIALECT_CLASSES
    assert DialectSpec.model_fields["transport"].annotation.__args__ == C.TRANSPORTS


def test_fake_rig_stands_in_by_family():
    from rigs.fake import fake_device_class

    assert fake_device_class("rate_table") == "positioner"
    assert fake_device_class("centrifuge") == "positioner"
    assert fake_device_class("climatic_chamber") == "chamber"
    assert fake_device_class("chamber") == "chamber"
    assert fake_device_class("imu") == "channel"
    assert fake_device_class("channel") == "channel"


METHOD = """method "m"
version 1.0.0
purpose "p"
dut accelerometer { model "x" serial required }
rig {
  head  : dividing_head
  meter : voltmeter
}
sequence {
  head.{verb}
  record meter for 1 s as p
}
"""


@pytest.mark.parametrize("verb, ok", [("move 90 deg", True), ("stop", True),
                                      ("rate 10 deg/s", False), ("spin 100 rpm", False)])
def test_verbs_of_a_role_come_from_its_kind(verb, ok):
    res = check_source(SourceText("m.itm", METHOD.replace("{verb}", verb)), None)
    codes = [d.code for d in res.sink.errors]
    assert (codes == []) if ok else ("E221" in codes), codes


def test_old_driver_kind_key_loads_with_a_located_warning(tmp_path):
    rig = tmp_path / "old.toml"
    rig.write_text('[devices.t]\nkind = "rotary_table"\n'
                   'driver = { kind = "scpi", dialect = "acutrol", resource = "x" }\n')
    with pytest.warns(RigFileWarning, match=r"devices\.t\.driver: 'kind' is the old name"):
        loaded = load_rig(rig)
    assert loaded.devices["t"].driver.transport == "scpi"
    new = tmp_path / "new.toml"
    new.write_text('[devices.t]\nkind = "rotary_table"\n'
                   'driver = { transport = "scpi", dialect = "acutrol", resource = "x" }\n')
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_rig(new).devices["t"].driver.transport == "scpi"


def test_unknown_transport_is_a_one_line_error(tmp_path):
    from inertest_dsl.errors import ConfigError

    rig = tmp_path / "bad.toml"
    rig.write_text('[devices.t]\nkind = "rotary_table"\n'
                   'driver = { transport = "serial", dialect = "acutrol", resource = "x" }\n')
    with pytest.raises(ConfigError, match=r"bad\.toml:3: devices\.t\.driver\.transport"):
        load_rig(rig)


@pytest.mark.parametrize("path", sorted((ROOT / "examples" / "rigs").glob("*.toml")))
def test_shipped_rig_files_load_without_warnings(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_rig(path)


def test_one_quantity_reader_and_one_degc_difference_rule():
    assert split_quantity(" -3.5e2 deg/s ") == (-350.0, "deg/s")
    assert split_quantity("7") == (7.0, "")
    assert split_quantity("deg") is None
    assert temperature_difference(273.45, "degC") == pytest.approx(0.3)
    assert temperature_difference(0.3, "K") == 0.3
    from rigs.drivers import quantity

    assert quantity("400 deg/s") == pytest.approx(400 * 3.141592653589793 / 180)
    assert quantity("1.2.3 deg") is None  # used to raise ValueError from float()
