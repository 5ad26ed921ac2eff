"""The fast parser (AST built during the LALR parse) against the lark-tree path it replaces.

Where the lark path gives an AST, the fast path gives an equal one (every node and every span)
or declines; where the lark path reports syntax errors, the fast path declines (so diagnostics
always come from the lark path). Inputs: every method, plan and grammar sample, a generated
method, seeded mutants of all of them, and texts aimed at the tokenizer's edge cases.
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

import pytest

from inertest_dsl import fast_parse as F
from inertest_dsl import parse as P
from inertest_dsl.source import DiagnosticSink, SourceText

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))
from check_speed import generate  # noqa: E402
from front_end_digest import mutate  # noqa: E402

FILES = sorted((ROOT / "examples" / "methods").glob("*.itm")) + \
    sorted((ROOT / "stdlib_procedures" / "plans").glob("*.itm")) + \
    sorted((ROOT / "grammar" / "samples").rglob("*.itm"))
SOURCES = [SourceText(str(p.relative_to(ROOT)), p.read_text("utf-8")) for p in FILES] + \
    [SourceText("generated-300.itm", generate(300))]

HEAD = 'method "m"\nversion 1.0.0\n'
EDGES = {
    "empty": "",
    "comments only": "# nothing\n   # here\n",
    "bom and crlf": "\ufeff" + HEAD.replace("\n", "\r\n") + "sequence {\r\n  wait 1 s\r\n}\r\n",
    "tabs": HEAD + "sequence {\n\twait\t2 s\n\t\thead.move 90 deg at 10 deg/s\n}\n",
    "keywords as names": HEAD + "parameters {\n  rate : angular_rate = 10 deg/s\n  k : number "
                                "= 2\n}\nsequence {\n  for a in 0 deg to 90 deg step k * 1 deg {"
                                "\n    head.rate rate for 10 s\n    level = k\n  }\n"
                                "  chamber.temperature 20 degC ramp 1 K/min\n}\n",
    "parentheses": HEAD + "sequence {\n  wait (2 s + 3 s) * 2\n  x = (a).b[1](c: (d))\n"
                          "  y = -(1 + 2) - -3\n}\n",
    "unicode units": HEAD + "sequence {\n  x = 5 µg\n  y = 3 °\n  z = [1 deg/√h, 2 ug/sqrt(Hz),"
                            " 50 %RH, 2 %]\n}\ncriteria {\n  r.b within 1 V ± 2 mV\n"
                            "  r.c within 1 V +/- 2 mV\n  r.d within 1 V +- 2 mV\n}\n",
    "plus minus in a sum": HEAD + "sequence {\n  x = a +- b\n}\n",
    # lark's LALR state after a name is shared with the criteria, whose '<=' wins: an error
    "lark quirk: <= after a name": HEAD + "sequence {\n  if a <= b {\n    wait 1 s\n  }\n}\n",
    "criteria comparisons": HEAD + "criteria {\n  r.a <= 2 V\n  r.b >= 1 V\n  r.c abs <= 3 mV\n"
                                   "  r.d between 1 V and 2 V marginal 1 mV\n"
                                   "  decision guard_band k = 2\n}\n",
    "compare in an expression": HEAD + "sequence {\n  if a < b and not c == d or e != f {\n"
                                       "    wait 1 s\n  } else if g > h {\n    wait 2 s\n  }"
                                       " else {\n    wait 3 s\n  }\n}\n",
    "string escapes": HEAD + 'purpose "a \\"quoted\\" word, \\\\ and é"\nsequence {\n'
                             '  prompt "tab\\tthere"\n}\n',
    "version in an expression": HEAD + "sequence {\n  x = 1.2.3\n}\n",
    "keyword prefix": HEAD + "sequence {\n  for a inangles {\n    wait 1 s\n  }\n}\n",
    "number overflow": HEAD + "sequence {\n  wait 1e999 s\n}\n",
    "deep blocks": HEAD + "sequence {\n" + "if a {\n" * 17 + "wait 1 s\n" + "}\n" * 18,
    "deep expression": HEAD + "sequence {\n  x = " + "(" * 70 + "1" + ")" * 70 + "\n}\n",
    "long sum": HEAD + "sequence {\n  x = " + " + ".join(["1"] * 70) + "\n}\n",
    "unexpected character": HEAD + "sequence {\n  wait 1 s $\n}\n",
    "bad character after a comment": HEAD + "# a comment: x = 1\n$\nsequence {\n}\n",
    "comment at the end, no newline": HEAD + "sequence {\n  wait 1 s\n} # done",
    "comments and blank lines between tokens": HEAD + "sequence\n\n# one\n  # two\n{ # three"
                                                  "\n\n  wait # four\n 1 s\n}\n\n# end\n\n",
}


def _both(src: SourceText):
    sink = DiagnosticSink(src)
    return P.parse_method_lark(src, sink), F.parse_fast(src), sink


@pytest.mark.parametrize("src", SOURCES, ids=lambda s: s.name)
def test_valid_files_take_the_fast_path_with_the_same_ast(src):
    ref, fast, sink = _both(src)
    if ref is None:  # an invalid grammar sample
        assert sink.errors and fast is None
        return
    assert fast is not None, "a valid file declined the fast path"
    assert fast == ref


@pytest.mark.parametrize("name", list(EDGES))
def test_edge_texts_agree(name):
    src = SourceText(f"{name}.itm", EDGES[name])
    ref, fast, sink = _both(src)
    if ref is None:
        assert fast is None
    else:
        assert fast is None or fast == ref
    assert P.parse_method(src, DiagnosticSink(src)) == ref  # the public entry: same answer


def test_edge_texts_cover_both_outcomes():
    outcomes = {name: (_both(SourceText("e.itm", t))[0] is not None,
                       F.parse_fast(SourceText("e.itm", t)) is not None)
                for name, t in EDGES.items()}
    for fast in ("keywords as names", "unicode units", "bom and crlf", "parentheses",
                 "deep expression", "criteria comparisons", "compare in an expression",
                 "string escapes", "empty", "comments only", "tabs",
                 "comment at the end, no newline", "comments and blank lines between tokens"):
        assert outcomes[fast] == (True, True), fast
    for errors in ("deep blocks", "long sum", "number overflow", "unexpected character",
                   "bad character after a comment",
                   "plus minus in a sum", "version in an expression",
                   "lark quirk: <= after a name"):
        assert outcomes[errors] == (False, False), errors
    # lark's contextual lexer reads `inangles` as `in angles`; the tokenizer declines: the
    # lark path parses it, so the answer is the same
    assert outcomes["keyword prefix"] == (True, False)


def test_seeded_mutants_agree():
    rng = random.Random(14)
    agree = declined = errors = 0
    for src in SOURCES:
        for k in range(8):
            m = SourceText(f"{src.name}#{k}", mutate(src.text, rng))
            ref, fast, _ = _both(m)
            if ref is None:
                assert fast is None, m.name  # never an AST for text with syntax errors
                errors += 1
            elif fast is None:
                declined += 1
            else:
                assert fast == ref, m.name
                agree += 1
    assert agree > 50 and errors > 50  # both kinds were exercised
