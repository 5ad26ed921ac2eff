"""Plugin loading rules: the stdlib comes in through its entry point; plans are cross-checked
against the registered estimators; broken plugins are one-line ConfigErrors naming them."""

from __future__ import annotations

from importlib import metadata

import pytest

from inertest_dsl import plugins
from inertest_dsl.check import library
from inertest_dsl.errors import ConfigError
from inertest_dsl.estimates import estimator, register_estimator

PLAN = """\
procedure fake.tumble(head: rotary_axis, meter: channel)
  estimator accel.tumble_2pos
  outputs {
    bias_x: "V",
    %s
  }
{
  record meter for 1 s as position(angle: 0 deg)
}
"""


def _fake(tmp_path, outputs: str, estimator_id: str = "accel.tumble_2pos"):
    (tmp_path / "plans").mkdir()
    (tmp_path / "plans" / "fake.itm").write_text(
        (PLAN % outputs).replace("accel.tumble_2pos", estimator_id))
    return plugins.ProcedurePlugin("fake", "fake_procs", "fake-procs 0.1", tmp_path / "plans")


def _load_with(monkeypatch, *extra):
    std = plugins.procedure_plugins()
    monkeypatch.setattr(library, "procedure_plugins", lambda: (*std, *extra))
    return library.stdlib.__wrapped__()


def test_stdlib_is_an_entry_point_plugin():
    (std,) = [p for p in plugins.procedure_plugins() if p.name == "stdlib"]
    assert std.module == "stdlib_procedures" and std.package.startswith("inertest ")
    names = [n for n, _ in std.plan_files()]
    assert "stdlib_procedures/plans/thermal.itm" in names
    procs, problems = library.stdlib()
    assert problems == () and "accel.tumble_2pos" in procs
    assert estimator("accel.tumble_2pos").module == "stdlib_procedures.accel_static"


def test_matching_plugin_plan_loads(monkeypatch, tmp_path):
    procs, _ = _load_with(monkeypatch, _fake(tmp_path, 'scale_factor_x: "V / (m/s^2)"'))
    assert "fake.tumble" in procs


def test_plan_output_not_produced_by_estimator(monkeypatch, tmp_path):
    with pytest.raises(ConfigError) as e:
        _load_with(monkeypatch, _fake(tmp_path, 'gain_x: "V"'))
    msg = str(e.value)
    assert msg.startswith("fake_procs/plans/fake.itm:5: procedure fake.tumble declares output "
                          "'gain_x'")
    assert "estimator 'accel.tumble_2pos' (stdlib_procedures.accel_static)" in msg
    assert "\n" not in msg


def test_plan_output_in_another_unit(monkeypatch, tmp_path):
    with pytest.raises(ConfigError, match=r"fake.itm:5: .*'scale_factor_x' in 'mV/\(m/s\^2\)', "
                                          r"but estimator 'accel.tumble_2pos' .* 'V/\(m/s\^2\)'"):
        _load_with(monkeypatch, _fake(tmp_path, 'scale_factor_x: "mV/(m/s^2)"'))


def test_plan_names_unregistered_estimator(monkeypatch, tmp_path):
    with pytest.raises(ConfigError, match=r"fake.itm:1: procedure fake.tumble \(plugin 'fake', "
                                          r"fake-procs 0.1\) names estimator 'fake.none'"):
        _load_with(monkeypatch, _fake(tmp_path, 'scale_factor_x: "V/(m/s^2)"', "fake.none"))


def test_procedure_defined_by_two_plugins(monkeypatch, tmp_path):
    (tmp_path / "plans").mkdir()
    text = (tmp_path / "plans" / "dup.itm")
    text.write_text("procedure accel.tumble_2pos(meter: channel) {\n"
                    "  record meter for 1 s as position(angle: 0 deg)\n}\n")
    dup = plugins.ProcedurePlugin("dup", "dup", "dup 1", tmp_path / "plans")
    with pytest.raises(ConfigError, match=r"procedure accel.tumble_2pos is defined twice: "
                                          r"stdlib_procedures/plans/accel_static.itm:\d+ and "
                                          r"dup/plans/dup.itm:1"):
        _load_with(monkeypatch, dup)


def _entry_points(monkeypatch, *eps):
    real = metadata.entry_points
    monkeypatch.setattr(plugins.metadata, "entry_points",
                        lambda **kw: list(eps) if kw.get("group") == plugins.GROUP else real(**kw))
    plugins.procedure_plugins.cache_clear()


@pytest.fixture
def fresh_discovery():
    plugins.procedure_plugins.cache_clear()
    yield
    plugins.procedure_plugins.cache_clear()


def test_unimportable_entry_point(monkeypatch, fresh_discovery):
    _entry_points(monkeypatch, metadata.EntryPoint("nope", "no_such_module_xyz", plugins.GROUP))
    with pytest.raises(ConfigError) as e:
        plugins.procedure_plugins()
    assert str(e.value) == ("procedure plugin 'nope' (module no_such_module_xyz, package an "
                            "unknown package) cannot be imported: ModuleNotFoundError: No module "
                            "named 'no_such_module_xyz'")


def test_module_without_plans(monkeypatch, fresh_discovery):
    _entry_points(monkeypatch, metadata.EntryPoint("js", "json", plugins.GROUP))
    with pytest.raises(ConfigError, match=r"procedure plugin 'js' \(json, .*defines no PLANS"):
        plugins.procedure_plugins()


def test_two_entry_points_with_one_name(monkeypatch, fresh_discovery):
    _entry_points(monkeypatch, metadata.EntryPoint("a", "json", plugins.GROUP),
                  metadata.EntryPoint("a", "csv", plugins.GROUP))
    with pytest.raises(ConfigError, match="two procedure plugins are named 'a'"):
        plugins.procedure_plugins()


def test_estimator_registered_twice_by_different_modules():
    def impostor(rows):
        return None

    impostor.__module__ = "someone_else"
    with pytest.raises(ConfigError, match=r"estimator 'accel.tumble_2pos' is registered twice: "
                                          r"by stdlib_procedures.accel_static and by someone_else"):
        register_estimator("accel.tumble_2pos", outputs={})(impostor)
    assert estimator("accel.tumble_2pos").module == "stdlib_procedures.accel_static"
