"""grammar/samples: valid samples parse (and check) clean; each invalid one gives its code.

Invalid samples name the expected code on line 1 (``# expect: E102``) and mark the line the
diagnostic must point at with ``# <- here``. Check-phase samples are checked against
``examples/rigs/virtual.toml`` unless line 2 names another rig (``# rig: ../lab.toml``).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from lark import Lark

from inertest_dsl import parse as P
from inertest_dsl.check import check_source
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import DiagnosticSink, SourceText

ROOT = Path(__file__).resolve().parents[2]
SAMPLES = ROOT / "grammar" / "samples"
VALID = sorted((SAMPLES / "valid").glob("*.itm"))
INVALID = sorted((SAMPLES / "invalid").glob("*.itm"))
LAB_RIG = SAMPLES / "lab.toml"
VIRTUAL_RIG = ROOT / "examples" / "rigs" / "virtual.toml"

# parse-phase codes outside E1xx: bad string escapes (inertest_dsl/string_escapes.py)
PARSE_PHASE_E3 = {"E322", "E323"}
EXPECT = re.compile(r"^#\s*expect:\s*(E\d{3})\b")
RIG = re.compile(r"^#\s*rig:\s*(\S+)")


@pytest.fixture(scope="module")
def rigs():
    return {"lab": load_rig(LAB_RIG), "virtual": load_rig(VIRTUAL_RIG)}


def _parse(path: Path):
    src = SourceText.from_path(path)
    sink = DiagnosticSink(src)
    return src, sink, P.parse_method(src, sink)


def test_packaged_grammar_is_the_repo_grammar():
    """The loader reads the grammar shipped as package data; it is the file in grammar/."""
    text = P.grammar_text()
    assert text == (ROOT / "grammar" / "inertest.lark").read_text("utf-8")
    Lark(text, parser="lalr", lexer="contextual")  # builds without conflicts


def test_enough_samples():
    assert len(VALID) >= 12
    codes = {EXPECT.match(p.read_text("utf-8")).group(1) for p in INVALID}
    need = {"E102", "E103", "E104", "E105", "E106", "E107", "E108", "E109", "E200", "E201",
            "E202", "E204", "E205", "E207", "E208", "E210", "E211", "E212", "E213", "E214",
            "E215", "E220", "E221", "E230", "E231", "E232", "E240", "E241", "E242", "E250",
            "E251", "E260", "E261", "E262", "E270", "E271", "E272", "E280"}
    assert need <= codes, sorted(need - codes)


CONSTRUCTS = {  # language.md §1–§3 -> a regex that some valid sample must contain
    "method": r"^method \"", "version": r"^version \d", "reference": r"^reference \"",
    "purpose": r"^purpose \"", "dut": r"^dut \w+ \{", "dut required": r"\brequired\b",
    "rig role args": r"^\s+\w+\s*:\s*\w+\(axes: \d", "conditions profile": r"^conditions normal",
    "conditions explicit": r"temperature 25 degC ± 10 K", "list default": r": list\[\w+\] = \[",
    "use stdlib": r"^use stdlib", "use path": r"^use \"", "procedure": r"^procedure ",
    "outputs": r"\boutputs \{", "setup": r"^setup \{", "sequence": r"^sequence \{",
    "teardown": r"^teardown \{", "move at": r"\.move -?\d+ deg at ",
    "axis move": r"\.axis\(outer\)\.move -45 deg", "orient pairs": r"orient dut \w+ up, ",
    "orient tilt": r"orient dut tilt \d+ deg about \w+ from \w+ up", "rate": r"\.rate -?\d+ deg/s",
    "rate for": r"\.rate -100 deg/s for 60 s", "stop": r"\.stop\b", "spin rpm": r"\.spin \d+ rpm",
    "spin g": r"\.spin (\d+ g|a)\b", "sine pk": r"\.sine \d+ Hz at \d+ g pk\b",
    "sweep rms": r"\.sweep .* to .* at .* rms rate \d+ oct/min", "random": r"\.random profile \"",
    "shock": r"\.shock half_sine \d+ g \d+ ms", "field": r"\.field [\d.]+ mT along \w",
    "acoustic level": r"\.level 150 dB\b", "temperature ramp": r"\.temperature \w+ ramp \d",
    "soak": r"\.soak until stable within", "wait": r"^\s+wait \d", "wait until": r"wait until \w+\.",
    "record averaged": r"record \S+ for .* as \w+\(", "record series": r"every .* as series",
    "during": r"^\s+during ", "parallel": r"^\s+parallel \{", "prompt": r"^\s+prompt \"",
    "confirm": r"^\s+confirm \"", "mount": r"mount dut on \w+: ", "for list": r"for \w+ in \[",
    "for range": r"for \w+ in .* to .* step ", "if": r"^\s+if ", "else": r"\} else \{",
    "assignment": r"^\s+\w+ = \w+\.\w+\(", "indexed assignment": r"^\s+\w+\[\w+\] = ",
    "within abs": r"within [\d.]+ V ± \d+ mV", "within %": r"within .* ± [\d.]+ %",
    "abs <=": r"abs <= ", "between": r"between .* and ", "<=": r"\s<= [\d.]", ">=": r"\s>= [\d.]",
    "marginal": r"\bmarginal\b", "decision simple": r"decision simple",
    "decision guard_band": r"decision guard_band k = 2", "comment": r"#",
}


@pytest.mark.parametrize("construct", sorted(CONSTRUCTS))
def test_every_construct_has_a_valid_sample(construct):
    rx = re.compile(CONSTRUCTS[construct], re.M)
    assert any(rx.search(p.read_text("utf-8")) for p in VALID), construct


@pytest.mark.parametrize("path", VALID, ids=lambda p: p.name)
def test_valid_sample_parses_and_checks(path, rigs):
    src, sink, method = _parse(path)
    assert sink.items == [], sink.render()
    assert method is not None
    res = check_source(src, rigs["lab"])
    assert res.sink.errors == [], res.sink.render()
    assert res.plan is not None
    assert res.plan.duration > 0


def _expectation(path: Path):
    lines = path.read_text("utf-8").splitlines()
    code = EXPECT.match(lines[0]).group(1)
    rig = RIG.match(lines[1])
    marks = [i + 1 for i, ln in enumerate(lines) if "# <- here" in ln]
    assert len(marks) == 1, f"{path.name}: mark the offending line with '# <- here'"
    return code, marks[0], (rig.group(1) if rig else None)


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.name)
def test_invalid_sample_reports_its_code(path, rigs):
    code, line, rig_name = _expectation(path)
    src, sink, method = _parse(path)
    if code.startswith("E1") or code in PARSE_PHASE_E3:
        diags = sink.errors
        assert method is None
    else:
        assert sink.errors == [], f"{path.name} must be a check-phase mistake: {sink.render()}"
        rig = load_rig((path.parent / rig_name).resolve()) if rig_name else rigs["virtual"]
        res = check_source(src, rig)
        assert not res.ok and res.plan is None
        diags = res.sink.errors
    assert diags, f"{path.name}: no diagnostics"
    first = min(diags, key=lambda d: (d.span.line, d.span.column))
    assert (first.code, first.span.line) == (code, line), res_text(diags)
    assert first.source is not None and first.source.name == str(path)
    assert first.message and "\n" not in first.message
    rendered = first.render()
    assert rendered.startswith(f"{path}:{line}:{first.span.column}: error {code}: ")
    assert "^" in rendered.splitlines()[-1]


def res_text(diags) -> str:
    return "\n".join(d.render() for d in diags)


def test_syntax_errors_do_not_cascade():
    """One mistake per line is reported; what follows a mistake is not reported again."""
    text = ('method "x"\nversion 1.0.0\ndut a { model "A" }\nrig { meter : voltmeter }\n'
            'sequence {\n  wait 10 sec\n  record meter for 10 s as zero\n  wait 5 s;\n'
            '  record meter for as zero\n  wait 1 s\n}\n')
    src = SourceText("t.itm", text)
    sink = DiagnosticSink(src)
    assert P.parse_method(src, sink) is None
    assert [(d.code, d.span.line) for d in sink.items] == [("E102", 6), ("E105", 8), ("E108", 9)]
