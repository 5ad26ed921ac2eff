"""No crash on any input (issue 7 item 11): one test per class of hostile input.

Deep nesting, numbers that overflow, impossible durations, unfit files, rig files with
reserved keys or unknown dialects: each is a located diagnostic (methods) or a one-line
``ConfigError`` (rig files), never a traceback.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from inertest_dsl.check import check_file, check_source
from inertest_dsl.errors import ConfigError
from inertest_dsl.parse import parse_method
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import DiagnosticSink, SourceText
from inertest_dsl.syntax_limits import MAX_BLOCK_DEPTH, MAX_EXPR_DEPTH

ROOT = Path(__file__).resolve().parents[2]
VIRTUAL = ROOT / "examples" / "rigs" / "virtual.toml"
HEAD = ('method "m"\nversion 1.0.0\npurpose "p"\ndut accelerometer {\n  model "A"\n'
        '  serial required\n}\nrig {\n  head : dividing_head(axes: 1)\n  table : rate_table\n'
        '  chamber : climatic_chamber\n  meter : voltmeter\n}\n')
HEAD_LINES = HEAD.count("\n")


@pytest.fixture(scope="module")
def rig():
    return load_rig(VIRTUAL)


def _check(text: str, rig):
    res = check_source(SourceText("m.itm", text), rig)
    for d in res.sink.items:
        assert "\n" not in d.message and d.span.line >= 1, d.render()
    return res


def _codes(res) -> list[str]:
    return [d.code for d in res.sink.errors]


# ------------------------------------------------------------------ nesting (E110, E111)

def _nested_if(n):
    return HEAD + "sequence {\n" + "if true {\n" * n + "wait 1 s\n" + "}\n" * n + "}\n"


def _nested_for(n):
    return HEAD + "sequence {\n" + "".join(f"for a{i} in [1] {{\n" for i in range(n)) \
        + "wait 1 s\n" + "}\n" * n + "}\n"


def _else_if(n):
    return HEAD + "sequence {\nif false { wait 1 s }\n" + "else if false { wait 1 s }\n" * n + "}\n"


@pytest.mark.parametrize("make", [_nested_if, _nested_for, _else_if])
def test_nested_blocks_are_limited(rig, make):
    ok = _check(make(MAX_BLOCK_DEPTH - 2), rig)  # the sequence body is the first block
    assert "E110" not in _codes(ok)
    res = _check(make(245), rig)
    assert _codes(res) == ["E110"]
    assert res.sink.errors[0].span.line > HEAD_LINES


@pytest.mark.parametrize("expr", [
    lambda n: "f(" * n + "1" + ")" * n,          # 164 nested calls
    lambda n: "-" * n + "1 s",                   # ~490 unary operators
    lambda n: " + ".join(["1 s"] * n),           # ~490 sum terms
    lambda n: "[" * n + "1" + "]" * n,           # nested lists
    lambda n: "not " * n + "true",
    lambda n: "a" + "[0]" * n,
])
@pytest.mark.parametrize("n", [164, 490])
def test_deep_expressions_are_limited(rig, expr, n):
    res = _check(HEAD + "sequence {\n  x = " + expr(n) + "\n}\n", rig)
    assert _codes(res) == ["E111"]
    assert res.sink.errors[0].span.line == HEAD_LINES + 2


def test_expression_depth_at_the_limit_checks(rig):
    res = _check(HEAD + "sequence {\n  wait " + " + ".join(["1 s"] * (MAX_EXPR_DEPTH + 1))
                 + "\n}\n", rig)
    assert res.ok and res.plan.duration == MAX_EXPR_DEPTH + 1


def test_exactly_at_the_block_limit(rig):
    assert "E110" not in _codes(_check(_nested_if(MAX_BLOCK_DEPTH - 1), rig))
    assert _codes(_check(_nested_if(MAX_BLOCK_DEPTH), rig)) == ["E110"]


def _call_chain(n_procs: int) -> str:
    procs = []
    for i in range(n_procs):
        inner = f"p{i + 1}.x()" if i < n_procs - 1 else "wait " + " + ".join(["1 s"] * 60)
        n = MAX_BLOCK_DEPTH - 1
        procs.append(f"procedure p{i}.x() {{\n" + "if true {\n" * n + inner + "\n" + "}\n" * n + "}\n")
    return HEAD + "".join(procs) + "sequence {\n  p0.x()\n}\n"


def _deep(n, fn):
    return _deep(n - 1, fn) if n else fn()


@pytest.mark.parametrize("n_procs", [16, 40])
def test_nesting_through_procedure_calls_is_a_diagnostic(rig, n_procs):
    """Per-body limits cannot bound blocks inside calls inside blocks: still no traceback,
    also when the checker is called from deep inside another program's stack."""
    for depth in (0, 500):
        res = _deep(depth, lambda: _check(_call_chain(n_procs), rig))
        assert res.ok or _codes(res)[0] in ("E110", "E258"), res.sink.render()
        if depth or n_procs > 16:
            assert not res.ok


# ------------------------------------------------------------------ numbers (E112, E259)

@pytest.mark.parametrize("stmt,code", [
    ("wait 1e309 s", "E112"),
    ("table.rate 1e309 deg/s", "E112"),
    ("wait 1e306 h", "E112"),                    # finite as written, infinite in seconds
    ("head.move 1e309 deg - 1e309 deg", "E112"),
    ("wait 1e200 s * 1e200", "E259"),            # overflow in arithmetic
    ("wait 1e308 s", "E259"),                    # a plan longer than ten years
    ("record meter for -1 s as zero", "E259"),
    ("record meter for 1 s every 1e-300 s as series", "E259"),
    ("chamber.temperature 30 degC\n  chamber.soak until stable within -1 K over 1 min", "E259"),
    ("wait until head.settled timeout -1 s", "E259"),
    ("for a in 0 deg to 1e309 deg step 1 deg { wait 1 s }", "E112"),
    ("x = accel.tumble_2pos(head: head, meter: meter, dwell: -1 s)", "E259"),
])
def test_numbers_out_of_range_are_located(rig, stmt, code):
    res = _check(HEAD + "sequence {\n  " + stmt + "\n}\n", rig)
    assert code in _codes(res), res.sink.render()
    assert res.plan is None


@pytest.mark.parametrize("args", ["axes: 1e309", "axes: 18446744073709551616"])
@pytest.mark.parametrize("with_rig", [True, False])
def test_huge_role_arguments(rig, args, with_rig):
    text = HEAD.replace("dividing_head(axes: 1)", f"dividing_head({args})") + "sequence { wait 1 s }\n"
    res = _check(text, rig if with_rig else None)
    if "1e309" in args:
        assert _codes(res) == ["E112"]
    elif with_rig:
        assert "E232" in _codes(res)


def test_parameter_default_that_overflows(rig):
    text = HEAD + "parameters {\n  rate : angular_rate = 1e309 deg/s\n}\nsequence { table.rate rate }\n"
    assert _codes(_check(text, rig)) == ["E112"]


def test_subtraction_parses(rig):
    res = _check(HEAD + "sequence {\n  wait 10 s - 2 s * 2\n  wait 1 s / (3 - 2)\n}\n", rig)
    assert res.ok, res.sink.render()
    assert [s.seconds for s in res.plan.sequence] == [6.0, 1.0]


# ------------------------------------------------------------------ files

@pytest.mark.parametrize("make,reason", [
    (lambda d: Path("/dev/zero"), "not a regular file"),
    (lambda d: d, "not a regular file"),
    (lambda d: _write(d / "big.itm", b"#" * (5 * 2**20)), "file too large"),
    (lambda d: _write(d / "u16.itm", "method \"x\"\n".encode("utf-16")), "UTF-16"),
    (lambda d: _write(d / "latin1.itm", b'method "\xe9"\n'), "byte 0xe9 at line 1, column 9"),
])
def test_unfit_method_files_are_one_line_errors(tmp_path, make, reason):
    path = make(tmp_path)
    if not os.path.exists(path):
        pytest.skip(f"{path} not on this system")
    res = check_file(path, rig=load_rig(VIRTUAL))
    [d] = res.sink.errors
    assert d.code == "E001" and reason in d.message and "\n" not in d.message


def _write(p: Path, data: bytes) -> Path:
    p.write_bytes(data)
    return p


def test_byte_order_mark_is_accepted(tmp_path, rig):
    p = _write(tmp_path / "bom.itm", b"\xef\xbb\xbf" + (HEAD + "sequence { wait 1 s }\n").encode())
    assert check_file(p, rig=rig).ok


def test_unreadable_use_file_is_e290(tmp_path, rig):
    _write(tmp_path / "lib.itm", b"procedure p.x() { wait 1 s }\n\xff\n")
    p = _write(tmp_path / "m.itm", (HEAD + 'use "lib.itm"\nsequence { p.x() }\n').encode())
    res = check_file(p, rig=rig)
    assert "E290" in _codes(res) and "not UTF-8" in res.sink.errors[0].message


@pytest.mark.parametrize("text,reason", [
    ('path = "x"\n', "path: not a rig file key"),
    ('sha256 = "x"\n', "sha256: not a rig file key"),
    ("name = 5\n", "name: expected a string"),
    ('[devices.t]\nkind = "rate_table"\naxes = 18446744073709551616\n', "devices.t.axes"),
    ('[devices.t]\nkind = "rate_table"\n[devices.t.envelope]\nrate = "1e309 deg/s"\n',
     "not a finite number"),
    ('[devices.t]\nkind = "imu"\nnoise = { accel = "1e999 V" }\n', "not a finite number"),
    ('[site]\nlatitude = "1e400 deg"\n', "not a finite number"),
    ("a = " + "[" * 3000 + "]" * 3000 + "\n", "nested too deeply"),
    ('[devices.t]\nkind = "rate_table"\n[devices.t.driver]\ntransport = "scpi"\n'
     'resource = "TCPIP::127.0.0.1::5025::SOCKET"\ndialect = "acutrolx"\n',
     "devices.t.driver.dialect: unknown dialect 'acutrolx' (shipped: "),
    ('[devices.ch]\nkind = "climatic_chamber"\n[devices.ch.thermal]\ntau = "1 min"\n',
     "thermal.tau: unknown key"),
    ('[devices.ch]\nkind = "climatic_chamber"\n[devices.ch.thermal]\ntau_fixture = "-1 min"\n',
     "finite time >= 0"),
])
def test_bad_rig_files_are_one_line_config_errors(tmp_path, text, reason):
    p = tmp_path / "rig.toml"
    p.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError) as e:
        load_rig(p)
    msg = str(e.value)
    assert reason in msg and "\n" not in msg and msg.startswith(str(p))


@pytest.mark.parametrize("data,reason", [
    (b'name = "\xff"\n', "not UTF-8"),
    (b"#" * (5 * 2**20), "file too large"),
])
def test_unfit_rig_files(tmp_path, data, reason):
    p = _write(tmp_path / "rig.toml", data)
    with pytest.raises(ConfigError, match=reason):
        load_rig(p)
    with pytest.raises(ConfigError, match="not a regular file"):
        load_rig(tmp_path)


# ------------------------------------------------------------------ wording (issue 7 item 10)

def _syntax(text: str):
    src = SourceText("t.itm", text)
    sink = DiagnosticSink(src)
    assert parse_method(src, sink) is None
    return sink.errors


@pytest.mark.parametrize("stmt", ["x = 1 2", "x = a < < b", "head.move 10 deg at ,", "wait ) 1 s",
                                  "record meter for 1 s as zero(,)", "x = [1,, 2]"])
def test_syntax_errors_speak_in_user_terms(stmt):
    for d in _syntax(HEAD + "sequence {\n  " + stmt + "\n}\n"):
        assert "__" not in d.message and "_op" not in d.message.lower()
        assert not any(w.isupper() and len(w) > 2 for w in d.message.replace("'", " ").split()), d.message


def test_unknown_unit_suggests_the_nearest():
    [d] = _syntax(HEAD + "sequence {\n  wait 10 sec\n}\n")
    assert d.code == "E102" and "did you mean '10 s'" in d.message


def test_chained_division_gets_a_regrouping_hint():
    sample = ROOT / "grammar" / "samples" / "valid" / "18_guard_band.itm"
    text = sample.read_text("utf-8")
    assert "10 mV/(deg/s)" in text
    res = check_source(SourceText(str(sample), text.replace("10 mV/(deg/s)", "10 mV/deg/s")),
                       load_rig(ROOT / "grammar" / "samples" / "lab.toml"))
    [d] = res.sink.errors
    assert d.code == "E242" and d.message.endswith(
        "'mV/deg/s' reads left to right as mV/(deg*s); write mV/(deg/s)")
    from inertest_dsl.units import regroup_hint, unit_info

    assert regroup_hint("deg/s/s", unit_info("deg/s^2").dims) is None
