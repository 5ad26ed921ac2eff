"""Method text -> lark tree -> AST, with labelled syntax errors (E1xx) in the sink."""

from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from . import ast as A
from .source import DiagnosticSink, SourceText, Span
from .to_ast import ToAst

STATEMENT_STARTS = {"FOR", "IF", "WAIT", "RECORD", "PROMPT", "CONFIRM", "MOUNT", "ORIENT",
                    "DURING", "PARALLEL"}
SECTION_KEYWORDS = {"METHOD", "VERSION", "REFERENCE", "PURPOSE", "USE", "DUT", "RIG",
                    "CONDITIONS", "PARAMETERS", "PROCEDURE", "SETUP", "SEQUENCE", "TEARDOWN",
                    "CRITERIA", "KIND"}


def grammar_text() -> str:
    """The grammar shipped as package data (``inertest_dsl._grammar``), or the repo copy."""
    try:
        return resources.files("inertest_dsl._grammar").joinpath("inertest.lark").read_text("utf-8")
    except (ModuleNotFoundError, FileNotFoundError):  # running from a plain source tree
        return (Path(__file__).resolve().parent.parent / "grammar" / "inertest.lark").read_text("utf-8")


@functools.lru_cache(maxsize=1)
def parser() -> Lark:
    return Lark(grammar_text(), parser="lalr", lexer="contextual", propagate_positions=True,
                maybe_placeholders=True, cache=False)


def _tok_span(tok: Token) -> Span:
    line = getattr(tok, "line", None) or 0
    col = getattr(tok, "column", None) or 0
    end_line = getattr(tok, "end_line", None) or line
    end_col = getattr(tok, "end_column", None) or (col + max(len(str(tok)), 1))
    return Span(line, col, end_line, end_col)


def _describe(tok: Token) -> str:
    if tok.type == "$END":
        return "end of file"
    return f"'{tok.value}'" if tok.value else tok.type


def _classify(err: UnexpectedInput, src: SourceText, prev: Token | None) -> tuple[str, str, Span]:
    """Turn a raw lark error into (code, message, span) by the kind of mistake."""
    if isinstance(err, UnexpectedCharacters):
        span = Span(err.line, err.column, err.line, err.column + 1)
        ch = src.text[err.pos_in_stream] if err.pos_in_stream < len(src.text) else ""
        if ch == '"':
            return "E107", "unterminated string: a string must close on the same line", span
        return "E105", f"unexpected character '{ch}'", span
    if isinstance(err, UnexpectedEOF):
        return "E103", "unclosed block: the file ends before a '}'", _eof_span(src)
    assert isinstance(err, UnexpectedToken)
    tok = err.token
    expected = set(err.expected)
    span = _tok_span(tok) if tok.type != "$END" else _eof_span(src)
    if tok.type == "$END":
        if "RBRACE" in expected:
            return "E103", "unclosed block: the file ends before a '}'", span
        return "E108", "unexpected end of file: the last statement is incomplete", span
    unit = _unknown_unit_before(src, tok)
    if unit is not None:
        num, name = unit
        return ("E102", f"unknown unit '{name.value}' after {num.value}; see language.md §3 for "
                        "the units inertest knows", _tok_span(name))
    if prev is not None and prev.type == "VERSION" or "VERSION" in expected:
        return "E106", f"bad version {_describe(tok)}: expected a semantic version such as 1.2.0", span
    if expected & SECTION_KEYWORDS and not expected & {"RBRACE"} and (
            tok.type in STATEMENT_STARTS or tok.type == "NAME"):
        return ("E104", f"statement outside a section: {_describe(tok)} must be inside setup, "
                        "sequence, teardown or a procedure body", span)
    if "RBRACE" in expected and tok.type in SECTION_KEYWORDS:
        return "E103", f"unclosed block: {_describe(tok)} starts a section before the '}}' of the previous one", span
    if expected <= {"QUANTITY", "NUMBER", "NAME", "STRING", "LSQB", "LPAR", "MINUS", "TRUE",
                    "FALSE", "NOT"} and expected & {"QUANTITY", "NUMBER"}:
        return "E108", f"missing value: expected a number with its unit before {_describe(tok)}", span
    if "PM" in expected and len(expected) <= 3:
        return "E109", f"missing tolerance: expected '±' before {_describe(tok)}", span
    names = ", ".join(sorted(_pretty(e) for e in expected)[:8])
    return "E100", f"unexpected {_describe(tok)}; expected one of: {names}", span


_FOLLOWS_NUMBER = {"to", "step", "at", "for", "ramp", "every", "as", "marginal", "and", "or",
                   "timeout", "over", "within", "along", "pk", "pkpk", "rms", "rate", "about",
                   "from", "then", "else", "in"}


def _unknown_unit_before(src: SourceText, tok: Token) -> tuple[Token, Token] | None:
    """A ``NUMBER NAME`` pair on the error line, before the error: the name is a unit we lack."""
    line = getattr(tok, "line", 0) or 0
    found = None
    try:
        toks = list(parser().lex(src.line_text(line) if line else "", dont_ignore=False))
    except UnexpectedInput:
        return None
    for a, b in zip(toks, toks[1:]):
        if b.column > (tok.column or 10**9):
            break
        if a.type == "NUMBER" and b.type == "NAME" and b.value not in _FOLLOWS_NUMBER:
            found = (a, b)
    if found:
        a, b = found
        a.line = b.line = line
        b.end_line = line
        b.end_column = b.column + len(b.value)
    return found


def _pretty(term: str) -> str:
    names = {"RBRACE": "'}'", "LBRACE": "'{'", "LPAR": "'('", "RPAR": "')'", "LSQB": "'['",
             "RSQB": "']'", "COMMA": "','", "COLON": "':'", "EQUAL": "'='", "DOT": "'.'",
             "QUANTITY": "quantity", "NUMBER": "number", "NAME": "name", "STRING": "string"}
    return names.get(term, term.lower())


def _eof_span(src: SourceText) -> Span:
    lines = src.text.splitlines() or [""]
    n = len(lines)
    return Span(n, max(len(lines[-1]), 1), n, max(len(lines[-1]), 1) + 1)


def parse_tree(src: SourceText, sink: DiagnosticSink) -> Tree | None:
    """Parse; on errors report at most one per line (up to 20) and try to continue."""
    reported: set[int] = set()
    last: dict[str, Token | None] = {"tok": None}
    lark = parser()

    def on_error(e: UnexpectedInput) -> bool:
        prev = _prev_token(e)
        code, msg, span = _classify(e, src, prev)
        if span.line not in reported and len(reported) < 20:
            reported.add(span.line)
            sink.error(code, msg, span, source=src)
        if isinstance(e, UnexpectedToken) and e.token.type == "$END":
            return False
        return True

    try:
        return lark.parse(src.text, on_error=on_error)
    except UnexpectedInput as e:  # unrecoverable (characters, EOF)
        code, msg, span = _classify(e, src, _prev_token(e))
        if span.line not in reported:
            sink.error(code, msg, span, source=src)
        return None
    finally:
        del last


def _prev_token(e: UnexpectedInput) -> Token | None:
    hist = getattr(e, "token_history", None)
    if hist:
        return hist[-1]
    state = getattr(e, "state", None)
    try:
        return state.value_stack[-1] if state and isinstance(state.value_stack[-1], Token) else None
    except (AttributeError, IndexError):
        return None


def parse_method(src: SourceText, sink: DiagnosticSink) -> A.Method | None:
    """Parse ``src`` into an AST; ``None`` when the text has syntax errors."""
    n_before = len(sink.errors)
    tree = parse_tree(src, sink)
    if tree is None or len(sink.errors) > n_before:
        return None
    return ToAst(src).transform(tree)
