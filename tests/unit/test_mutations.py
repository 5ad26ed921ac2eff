"""Property: any mutation of a real method or stdlib file gives diagnostics, never an exception.

Mutations: delete, duplicate or swap a token or a line, insert random characters, truncate.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from inertest_dsl.check import CheckResult, check_file, check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from tests.fuzz_profiles import examples

# a numpy warning printed on the user's terminal is a finding too (overflow, 0/0)
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

ROOT = Path(__file__).resolve().parents[2]
RIG = load_rig(ROOT / "examples" / "rigs" / "virtual.toml")
FILES = sorted((ROOT / "examples" / "methods").glob("*.itm")) + \
    sorted((ROOT / "stdlib_procedures" / "plans").glob("*.itm")) + \
    sorted((ROOT / "grammar" / "samples").rglob("*.itm"))  # every construct, each diagnostic
TEXTS = [(str(p), p.read_text("utf-8")) for p in FILES]
TOKEN = re.compile(r"\s+|[A-Za-z_][A-Za-z_0-9]*|\d+(?:\.\d*)?|\"[^\"\n]*\"|#[^\n]*|.", re.S)
ALPHABET = st.sampled_from(list('{}()[]:,.="#±%/*^-+<>√µ°\\\n\t 0123456789abcdegksxyzKV')) | \
    st.characters(codec="utf-8")


def _mutate(text: str, data) -> str:
    kind = data.draw(st.sampled_from(["del_tok", "dup_tok", "swap_tok", "del_line", "dup_line",
                                      "swap_line", "insert", "truncate"]))
    if kind.endswith("_tok"):
        parts = TOKEN.findall(text)
    elif kind.endswith("_line"):
        parts = text.splitlines(keepends=True)
    else:
        parts = None
    if parts == []:
        return text + "}"
    if parts is not None:
        i = data.draw(st.integers(0, len(parts) - 1))
        if kind.startswith("del"):
            del parts[i]
        elif kind.startswith("dup"):
            parts.insert(i, parts[i])
        else:
            j = data.draw(st.integers(0, len(parts) - 1))
            parts[i], parts[j] = parts[j], parts[i]
        return "".join(parts)
    pos = data.draw(st.integers(0, len(text)))
    if kind == "truncate":
        return text[:pos]
    junk = data.draw(st.text(ALPHABET, min_size=1, max_size=6))
    return text[:pos] + junk + text[pos:]


def _assert_result(res: CheckResult) -> None:
    assert isinstance(res, CheckResult)
    if res.ok:
        assert res.sink.errors == []
    else:
        assert res.plan is None and res.sink.errors
        for d in res.sink.errors:
            assert d.code[0] == "E" and d.message
            d.render()  # rendering a diagnostic never fails either


@settings(max_examples=examples(150))
@given(which=st.integers(0, len(TEXTS) - 1), n=st.integers(1, 3), use_rig=st.booleans(),
       data=st.data())
def test_mutations_only_give_diagnostics(which, n, use_rig, data):
    name, text = TEXTS[which]
    for _ in range(n):
        text = _mutate(text, data)
    res = check_source(SourceText(name, text), RIG if use_rig else None)
    _assert_result(res)


def test_undecodable_and_empty_files(tmp_path):
    bad = tmp_path / "bad.itm"
    bad.write_bytes(b"method \"\xff\xfe\"\n")
    res = check_file(bad, rig=RIG)
    assert not res.ok and res.sink.errors[0].code == "E001"
    empty = tmp_path / "empty.itm"
    empty.write_text("", encoding="utf-8")
    _assert_result(check_file(empty, rig=RIG))
    assert not check_file(empty, rig=RIG).ok


def test_an_error_in_the_conditions_leaves_no_plan():
    """Found by the exploring fuzzer: ``temperature25 degC ± 10 K`` (a blank deleted) is E200
    for 'degC', reported while the plan is built; the result kept that plan beside the error."""
    path = ROOT / "grammar" / "samples" / "valid" / "04_conditions_explicit.itm"
    text = path.read_text("utf-8").replace("temperature 25 degC", "temperature25 degC")
    assert "temperature25" in text
    for rig in (RIG, None):
        res = check_source(SourceText(str(path), text), rig)
        assert [d.code for d in res.sink.errors] == ["E200"]
        _assert_result(res)
