"""The start-up caches (inertest_dsl/user_cache.py) give what a fresh build gives, go stale when
what they derive from changes, cost nothing but speed when the folder cannot be written, and
let a check run without importing scipy, pint or the estimator modules it does not call."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from importlib import metadata
from pathlib import Path

from inertest_dsl import parse as P
from inertest_dsl import plugins, units, user_cache
from inertest_dsl.check import library
from inertest_dsl.source import DiagnosticSink, SourceText

ROOT = Path(__file__).resolve().parents[2]
SAMPLES = sorted((ROOT / "grammar" / "samples" / "valid").glob("*.itm"))


def test_store_and_load_round_trip_and_key(tmp_path, monkeypatch):
    monkeypatch.setenv("INERTEST_CACHE_DIR", str(tmp_path))
    user_cache.store("thing", "k1", {"a": (1, 2.5)})
    assert user_cache.load("thing", "k1") == {"a": (1, 2.5)}
    assert user_cache.load("thing", "k2") is None  # another key: stale
    (tmp_path / "thing-k1.pickle").write_bytes(b"\x80garbage")
    assert user_cache.load("thing", "k1") is None  # damaged: rebuilt, not an error
    for k in range(user_cache.KEEP + 3):  # several checkouts each keep their own entry
        user_cache.store("many", f"key{k}", k)
    assert len(list(tmp_path.glob("many-*.pickle"))) == user_cache.KEEP
    assert user_cache.load("many", f"key{user_cache.KEEP + 2}") == user_cache.KEEP + 2


def test_unwritable_or_disabled_cache_only_costs_speed(tmp_path, monkeypatch):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        monkeypatch.setenv("INERTEST_CACHE_DIR", str(ro))
        if os.access(ro, os.W_OK):  # running as root: every folder is writable
            monkeypatch.setenv("INERTEST_CACHE_DIR", "off")
        user_cache.store("thing", "k", 1)
        assert user_cache.load("thing", "k") is None
        assert list(ro.iterdir()) == []
    finally:
        ro.chmod(0o700)
    monkeypatch.setenv("INERTEST_CACHE_DIR", "off")
    assert user_cache.cache_dir() is None


def test_cached_parser_parses_like_a_fresh_one(tmp_path, monkeypatch):
    from lark import Lark

    monkeypatch.setenv("INERTEST_CACHE_DIR", str(tmp_path))
    P.parser.cache_clear()
    try:
        first = P.parser()  # built, stored
        assert list(tmp_path.glob("parser-*.pickle"))
        P.parser.cache_clear()
        loaded = P.parser()  # from the cache
        fresh = Lark(P.grammar_text(), **P._OPTIONS)
        for path in SAMPLES:
            text = path.read_text("utf-8")
            assert loaded.parse(text) == fresh.parse(text) == first.parse(text), path.name
        assert [t.name for t in loaded.terminals] == [t.name for t in fresh.terminals]
    finally:
        P.parser.cache_clear()


def test_units_memo_gives_the_pint_conversion(tmp_path, monkeypatch):
    texts = ["deg/s", "mV/(deg/s)", "degC", "K/min", "deg/√h", "ug/sqrt(Hz)", "%RH", "ppm",
             "mg", "rpm", "dB_SPL", "mT", "V/(m/s^2)"]
    for t in texts:
        assert units.unit_info(t) == units._unit_info_pint(t)
    monkeypatch.setenv("INERTEST_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(units, "_memo", None)
    monkeypatch.setattr(units, "_memo_dirty", False)
    units.unit_info.cache_clear()
    try:
        for t in texts + ["furlong"]:
            try:
                units.unit_info(t)
            except units.UnitError:
                pass
        units._save_memo()
        monkeypatch.setattr(units, "_memo", None)
        units.unit_info.cache_clear()
        stored = user_cache.load("units", units._memo_key())
        assert stored["info"]["furlong"] is None and set(texts) <= set(stored["info"])
        for t in texts:
            assert units.unit_info(t) == units._unit_info_pint(t)
    finally:
        units.unit_info.cache_clear()


def _acme(tmp_path: Path) -> metadata.EntryPoint:
    pkg = tmp_path / "acme_cache_procs"
    (pkg / "plans").mkdir(parents=True)
    (pkg / "__init__.py").write_text('raise RuntimeError("imported")\nPLANS = "plans"\n')
    (pkg / "plans" / "a.itm").write_text("procedure acme.a(meter: channel) {\n"
                                         "  record meter for 1 s as position(angle: 0 deg)\n}\n")
    return metadata.EntryPoint("acme", "acme_cache_procs", plugins.GROUP)


def test_plan_folder_located_without_import_and_fingerprint_goes_stale(tmp_path, monkeypatch):
    ep = _acme(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    found = plugins._locate(ep)
    assert found is not None and found.plans == (tmp_path / "acme_cache_procs" / "plans")
    assert "acme_cache_procs" not in sys.modules
    before = plugins.plugins_fingerprint((found,))
    assert before == plugins.plugins_fingerprint((found,))
    (tmp_path / "acme_cache_procs" / "plans" / "a.itm").write_text("# edited\n")
    assert plugins.plugins_fingerprint((found,)) != before
    # PLANS computed at import time: only importing tells, as before
    (tmp_path / "acme_cache_procs" / "__init__.py").write_text("PLANS = 'pl' + 'ans'\n")
    assert plugins._locate(ep) is None


def test_located_plugins_are_the_imported_ones():
    located = tuple(plugins._locate(ep) or plugins._load(ep) for ep in plugins._entry_points())
    assert located == plugins.procedure_plugins()


def test_cached_library_equals_a_fresh_parse(tmp_path, monkeypatch):
    monkeypatch.setenv("INERTEST_CACHE_DIR", str(tmp_path))
    fresh = library.stdlib.__wrapped__()  # computed, stored
    assert list(tmp_path.glob("library-*.pickle"))
    again = library.stdlib.__wrapped__()  # loaded
    assert again == fresh
    src = next(d.source for d in fresh[0].values())
    assert P.parse_method(SourceText(src.name, src.text), DiagnosticSink()) is not None


CHILD = textwrap.dedent("""
    import json, sys
    from inertest_dsl.check import check_file
    res = check_file(sys.argv[1], sys.argv[2])
    print(json.dumps({"ok": res.ok, "diags": res.sink.render(),
                      "plan": res.plan.model_dump_json() if res.plan else None,
                      "modules": sorted(m for m in sys.modules
                                        if m.split(".")[0] in ("scipy", "pint", "stdlib_procedures"))}))
""")


def test_warm_check_imports_only_what_it_calls(tmp_path):
    env = dict(os.environ, INERTEST_CACHE_DIR=str(tmp_path))
    method = ROOT / "examples" / "methods" / "imu_accel_8pos.itm"
    rig = ROOT / "examples" / "rigs" / "virtual.toml"

    def child() -> dict:
        out = subprocess.run([sys.executable, "-c", CHILD, str(method), str(rig)], env=env,
                             capture_output=True, text=True, check=True, cwd=ROOT)
        return json.loads(out.stdout)

    first, warm = child(), child()  # an empty cache, then the cache the first run filled
    assert first["ok"] and warm["ok"]
    assert (warm["diags"], warm["plan"]) == (first["diags"], first["plan"])
    assert "scipy" in first["modules"] or "stdlib_procedures.thermal" in first["modules"]
    assert not [m for m in warm["modules"] if m.split(".")[0] in ("scipy", "pint")]
    assert "stdlib_procedures.thermal" not in warm["modules"]  # not called by this method
    assert "stdlib_procedures.imu_accel" in warm["modules"]  # its estimator's design is


def test_cached_fast_parse_tables_equal_derived_ones(tmp_path, monkeypatch):
    from inertest_dsl import fast_parse as F

    monkeypatch.setenv("INERTEST_CACHE_DIR", str(tmp_path))
    F._tables.cache_clear()
    try:
        F._tables()  # derived from the lark parser, stored
        assert list(tmp_path.glob("fastparse-*.pickle"))
        F._tables.cache_clear()
        loaded = F._tables()
        fresh = F._Tables.derive(P.parser())
        assert loaded.actions == fresh["actions"] and loaded.goto == fresh["goto"]
        assert loaded.scanner.pattern == fresh["scanner"] and loaded.retype == fresh["retype"]
        src = SOURCES_FOR_TABLES[0]
        assert F.parse_fast(src) == P.parse_method_lark(src, DiagnosticSink(src))
    finally:
        F._tables.cache_clear()


SOURCES_FOR_TABLES = [SourceText(str(p), p.read_text("utf-8")) for p in SAMPLES[:1]]


def test_no_home_directory_means_no_cache(monkeypatch):
    from pathlib import Path as _Path

    monkeypatch.delenv("INERTEST_CACHE_DIR", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)

    def no_home():
        raise RuntimeError("Could not determine home directory.")

    monkeypatch.setattr(_Path, "home", staticmethod(no_home))
    assert user_cache.cache_dir() is None
    user_cache.store("thing", "k", 1)  # silently nothing
    assert user_cache.load("thing", "k") is None
