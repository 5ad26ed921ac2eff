"""String escapes (grammar/README.md, "Strings"): Python's escapes decode to what they name,
on both parse paths, with any other text beside them; bad escapes are E322/E323 at the
backslash, never a warning or a traceback (the module runs with warnings as errors)."""

from __future__ import annotations

import pytest

from inertest_dsl import fast_parse as F
from inertest_dsl import parse as P
from inertest_dsl.check import check_source
from inertest_dsl.source import DiagnosticSink, SourceText
from inertest_dsl.string_escapes import StringEscapeError, escape_problems, unescape

pytestmark = pytest.mark.filterwarnings("error")

HEAD = 'method "m"\nversion 1.0.0\n'


def _method(body: str) -> str:
    return HEAD + 'sequence {\n  prompt "' + body + '"\n}\n'


VALID = [  # (as written between the quotes, the value)
    (r"plain", "plain"), (r'a \"quoted\" word', 'a "quoted" word'), (r"C:\\lab", "C:\\lab"),
    (r"tab\there\n", "tab\there\n"), (r"\'\r\a\b\f\v", "'\r\a\b\f\v"),
    (r"\x41\101\0", "AA\0"), (r"\377", "\xff"),
    # non-ASCII text beside an escape: the old unicode_escape round trip raised on both
    (r"é \u00e9", "é é"), (r"\u20ac 5", "€ 5"), (r"°\N{DEGREE SIGN}", "°°"),
    (r"\U0001F600", "\U0001F600"), (r"\N{MICRO SIGN}g", "µg"),
]


@pytest.mark.parametrize("body, value", VALID)
def test_escapes_decode_to_the_character_they_name(body, value):
    assert escape_problems(body) == []
    assert unescape(body) == value


@pytest.mark.parametrize("body, value", VALID)
def test_both_parse_paths_give_the_decoded_string(body, value):
    src = SourceText("m.itm", _method(body))
    sink = DiagnosticSink(src)
    ref = P.parse_method_lark(src, sink)
    assert ref is not None and not sink.errors
    fast = F.parse_fast(src)
    assert fast == ref
    assert ref.sequence.stmts[0].text == value


BAD = [  # (body, code, offset of the backslash, length marked)
    (r"a\q", "E322", 1, 2), (r"\x4", "E322", 0, 2), (r"\u12", "E322", 0, 2),
    (r"\N", "E322", 0, 2), (r"\8", "E322", 0, 2), (r"ok \\ then \ ", "E322", 11, 2),
    (r"\ud800", "E323", 0, 6), (r"\U00110000", "E323", 0, 10), (r"x\777", "E323", 1, 4),
    (r"\N{NO SUCH CHARACTER}", "E323", 0, 21),
]


@pytest.mark.parametrize("body, code, offset, length", BAD)
def test_a_bad_escape_is_located_at_its_backslash(body, code, offset, length):
    (problem,) = escape_problems(body)
    assert (problem.code, problem.offset, problem.length) == (code, offset, length)
    with pytest.raises(StringEscapeError):
        unescape(body)
    src = SourceText("m.itm", _method(body))
    assert F.parse_fast(src) is None  # the lark path reports it
    sink = DiagnosticSink(src)
    assert P.parse_method(src, sink) is None
    (d,) = sink.errors
    col = len('  prompt "') + 1 + offset
    assert (d.code, d.span.line, d.span.column, d.span.end_column) == (code, 4, col, col + length)
    assert "\n" not in d.message
    assert d.render().splitlines()[-1].endswith(" " + "^" * length)  # the caret under it


def test_every_bad_escape_of_a_file_is_reported_and_the_check_stops():
    text = HEAD.replace('"m"', r'"a\q"') + 'sequence {\n  prompt "\\z and \\ud800"\n}\n'
    res = check_source(SourceText("m.itm", text), None)
    assert not res.ok and res.plan is None
    got = [(d.code, d.span.line, d.span.column) for d in res.sink.errors]
    assert got == [("E322", 1, 10), ("E322", 4, 11), ("E323", 4, 18)]
