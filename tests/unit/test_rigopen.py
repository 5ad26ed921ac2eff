"""Rigs are opened through the entry-point group ``inertest.rigs``, like a third party's."""

from __future__ import annotations

import sys
import textwrap

import numpy as np
import pytest

from inertest_dsl.errors import CapabilityError, ConfigError
from inertest_dsl.rig import (Acquirer, Rig, RotaryAxis, Settling, ThermalChamber, predicate,
                              require)
from inertest_dsl.rigfile import load_rig
from inertest_dsl.rigopen import open_rig, resolve_path, rig_factories

RIG = """
name = "fake bench"
[devices.head]
kind = "table_2axis"
axes = 2
fmu = "positioner"
[devices.ch]
kind = "climatic_chamber"
[devices.acc]
kind = "accelerometer"
channels = ["u"]
[roles]
head = "head"
chamber = "ch"
meter = "acc.u"
"""


@pytest.fixture()
def rig_path(tmp_path):
    p = tmp_path / "bench.toml"
    p.write_text(RIG, encoding="utf-8")
    return p


def _dist(tmp_path, monkeypatch, name: str, entry: str, module: str | None = None) -> None:
    """A minimal installed distribution on sys.path declaring one ``inertest.rigs`` entry."""
    info = tmp_path / f"{name}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[inertest.rigs]\n{entry}\n")
    if module is not None:
        (tmp_path / f"{name.replace('-', '_')}.py").write_text(textwrap.dedent(module))
    monkeypatch.syspath_prepend(str(tmp_path))


def test_shipped_rigs_are_registered():
    names = set(rig_factories())
    assert {"fmu", "drivers", "fake"} <= names


def test_auto_path_follows_the_bindings(rig_path):
    rf = load_rig(rig_path)
    assert resolve_path(rf) == "fmu"  # not every device has a driver binding
    assert resolve_path(rf, "drivers") == "drivers"


def test_open_fake_rig_from_a_path(rig_path):
    seen = []
    rig = open_rig(rig_path, "fake", seed=3, on_mount=lambda r, C: seen.append((r, C)))
    try:
        assert isinstance(rig, Rig) and rig.simulated and rig.truth == {}
        head = rig.device("head")
        assert isinstance(head, RotaryAxis) and isinstance(head, Settling)
        assert isinstance(rig.device("chamber"), ThermalChamber)
        assert isinstance(rig.device("meter"), Acquirer)
        head.move_to(0.5, axis=1)
        assert head.angle(1) == 0.5 and head.angle(0) == 0.0
        rig.mount("head", np.eye(3))
        assert seen and seen[0][0] == "head"
        assert any(t["command"] == "move" for t in rig.transactions())
    finally:
        rig.close()


def test_require_and_predicate_name_the_missing_capability(rig_path):
    rig = open_rig(rig_path, "fake")
    with pytest.raises(CapabilityError, match="role 'chamber' .* cannot 'move'.*RotaryAxis"):
        require(rig.device("chamber"), RotaryAxis, "chamber", "move")
    assert predicate(rig.device("head"), "settled", "head")() is True
    with pytest.raises(CapabilityError, match="cannot report 'at_speed'"):
        predicate(rig.device("head"), "at_speed", "head")


def test_unknown_rig_is_one_line_config_error(rig_path):
    with pytest.raises(ConfigError) as e:
        open_rig(rig_path, "centrifuge-lab")
    msg = str(e.value)
    assert "no rig 'centrifuge-lab'" in msg and "fmu" in msg and "\n" not in msg


def test_broken_entry_point_names_the_package(tmp_path, monkeypatch, rig_path):
    _dist(tmp_path, monkeypatch, "acme-rigs", "acme = acme_rigs:open_rig",
          module="import not_installed_dependency\n")
    with pytest.raises(ConfigError) as e:
        open_rig(rig_path, "acme")
    msg = str(e.value)
    assert "acme-rigs" in msg and "ModuleNotFoundError" in msg and "\n" not in msg
    with pytest.raises(ConfigError, match="acme-rigs"):
        rig_factories()


def test_factory_returning_a_non_rig_is_refused(tmp_path, monkeypatch, rig_path):
    _dist(tmp_path, monkeypatch, "half-rig", "half = half_rig:open_rig", module="""
        class Half:
            closed = False
            def device(self, role): ...
            def close(self): Half.closed = True
        def open_rig(rigfile, **kw):
            return Half()
        """)
    with pytest.raises(ConfigError, match=r"half-rig.*not a Rig \(missing: clock, safe_state"):
        open_rig(rig_path, "half")
    assert sys.modules["half_rig"].Half.closed, "a refused rig is closed"


def test_third_party_factory_is_used(tmp_path, monkeypatch, rig_path):
    _dist(tmp_path, monkeypatch, "my-rig", "mine = my_rig:open_rig", module="""
        from rigs.fake import open_rig as fake

        def open_rig(rigfile, **kw):
            rig = fake(rigfile, **kw)
            rig.opened_by = "my-rig"
            return rig
        """)
    rig = open_rig(rig_path, "mine", seed=1)
    assert rig.opened_by == "my-rig" and isinstance(rig, Rig)
