"""Method text -> lark tree -> AST, with labelled syntax errors (E1xx) in the sink."""

from __future__ import annotations

import functools
import re
from importlib import resources
from pathlib import Path

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from . import ast as A
from .source import DiagnosticSink, SourceText, Span
from .syntax_limits import check_limits
from .to_ast import ToAst
from .units import suggest_unit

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


_OPTIONS = dict(parser="lalr", lexer="contextual", propagate_positions=True,
                maybe_placeholders=True)


@functools.lru_cache(maxsize=1)
def parser_key() -> str:
    """Cache key of everything derived from the grammar: its text, lark's version, options."""
    import lark

    from . import user_cache

    return user_cache.key_of("lark", lark.__version__, grammar_text(), sorted(_OPTIONS.items()))


@functools.lru_cache(maxsize=1)
def parser() -> Lark:
    """The LALR parser of grammar/inertest.lark, loaded from the user cache when it was built
    before from the same grammar text by the same lark (building it costs ~0.4 s)."""
    import io

    from . import user_cache

    text = grammar_text()
    key = parser_key()
    blob = user_cache.load("parser", key)
    if isinstance(blob, bytes):
        try:
            return Lark.load(io.BytesIO(blob))
        except Exception:  # a damaged entry: build it again
            pass
    built = Lark(text, cache=False, **_OPTIONS)
    buf = io.BytesIO()
    try:
        built.save(buf)
    except Exception:
        return built
    user_cache.store("parser", key, buf.getvalue())
    return built


def _tok_span(tok: Token) -> Span:
    line = getattr(tok, "line", None) or 0
    col = getattr(tok, "column", None) or 0
    end_line = getattr(tok, "end_line", None) or line
    end_col = getattr(tok, "end_column", None) or (col + max(len(str(tok)), 1))
    return Span(line, col, end_line, end_col)


def _describe(tok: Token) -> str:
    if tok.type == "$END":
        return "end of file"
    return f"'{tok.value}'" if tok.value else _pretty(tok.type)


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
    unit = _unknown_unit_before(src, tok, prev)
    if unit is not None:
        num, name = unit
        close = suggest_unit(name.value)
        hint = f"; did you mean '{num.value} {close}'?" if close else \
            " (grammar/README.md, Quantities, lists the units)"
        return "E102", f"unknown unit '{name.value}' after {num.value}{hint}", _tok_span(name)
    glued = prev is not None and prev.type == "VERSION" and \
        getattr(prev, "end_pos", None) == getattr(tok, "start_pos", -1)  # 1.0.0.1, 1.2.3x
    if "VERSION" in expected or glued:
        return "E106", f"bad version {_describe(tok)}: expected a semantic version such as 1.2.0", span
    if tok.type == "LBRACE" and prev is not None and prev.type == "NAME" \
            and prev.value.upper() in SECTION_KEYWORDS:
        return ("E103", f"unclosed block: '{prev.value}' starts a section before the '}}' of the "
                        "previous one", _tok_span(prev))
    if prev is not None and prev.type == "NAME" and prev.value in _FOLLOWS_NUMBER \
            and tok.type in ("QUANTITY", "NUMBER", "NAME", "MINUS"):
        # a keyword read as a name where a value stood: `head.move at 10 deg/s`
        return ("E108", f"missing value: expected a number with its unit before '{prev.value}'",
                _tok_span(prev))
    if prev is not None and tok.line > (getattr(prev, "end_line", None) or prev.line or 0) \
            and ("PM" in expected or expected & {"QUANTITY", "NUMBER"}):
        span = _after(prev)  # the statement ends early: point just after its last token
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
    return "E100", f"unexpected {_describe(tok)}; expected {_expected_words(expected)}", span


_FOLLOWS_NUMBER = {"to", "step", "at", "for", "ramp", "every", "as", "marginal", "and", "or",
                   "timeout", "over", "within", "along", "pk", "pkpk", "rms", "rate", "about",
                   "from", "then", "else", "in"}


def _unknown_unit_before(src: SourceText, tok: Token,
                         prev: Token | None = None) -> tuple[Token, Token] | None:
    """A ``NUMBER NAME`` pair before the error, on its line or on the line of the token before
    it (``wait 10 sec`` ends a statement, the error comes at the next line): the name is a unit
    we lack."""
    places = [(getattr(tok, "line", 0) or 0, tok.column or 10**9)]
    if prev is not None and (prev.line or 0) and prev.line != places[0][0]:
        places.append((prev.line, (prev.column or 0) + 1))
    for line, limit in places:
        found = _number_name_pair(src, line, limit)
        if found:
            return found
    return None


def _number_name_pair(src: SourceText, line: int, limit: int) -> tuple[Token, Token] | None:
    found = None
    try:
        toks = list(parser().lex(src.line_text(line) if line else "", dont_ignore=False))
    except UnexpectedInput:
        return None
    for a, b in zip(toks, toks[1:]):
        if b.column > limit:
            break
        if a.type == "NUMBER" and b.type == "NAME" and b.value not in _FOLLOWS_NUMBER:
            found = (a, b)
    if found:
        a, b = found
        a.line = b.line = line
        b.end_line = line
        b.end_column = b.column + len(b.value)
    return found


def _after(tok: Token) -> Span:
    line = getattr(tok, "end_line", None) or tok.line
    col = getattr(tok, "end_column", None) or (tok.column + len(str(tok)))
    return Span(line, col, line, col + 1)


_WORDS = {"QUANTITY": "a number with a unit", "NUMBER": "a number", "NAME": "a name",
          "STRING": "a string", "VERSION": "a version such as 1.2.0", "PM": "'±'",
          "COMP_OP": "a comparison (<, <=, ==, ...)", "MUL_OP": "'*' or '/'"}


def _pretty(term: str) -> str:
    """A terminal in the user's words: its literal text, or what kind of token it is."""
    if term in _WORDS:
        return _WORDS[term]
    for t in parser().terminals:  # keywords and punctuation (also lark's __ANON_n names)
        if t.name == term and t.pattern.type == "str":
            return f"'{t.pattern.value}'"
    return term.lower().strip("_")


def _expected_words(expected: set[str]) -> str:
    """``expected one of`` in user terms; the statement keywords collapse to 'a statement'."""
    words = set()
    if len(expected & STATEMENT_STARTS) >= 4:
        expected = expected - STATEMENT_STARTS - {"NAME"}
        words.add("a statement")
    words |= {_pretty(e) for e in expected}
    ordered = sorted(words, key=lambda w: (not w.startswith("a "), w))
    more = len(ordered) - 8
    return ", ".join(ordered[:8]) + (f" (and {more} more)" if more > 0 else "")


def _eof_span(src: SourceText) -> Span:
    lines = src.text.splitlines() or [""]
    n = len(lines)
    return Span(n, max(len(lines[-1]), 1), n, max(len(lines[-1]), 1) + 1)


_BLANK = re.compile(r"(?:\s|#[^\n]*)*")


def parse_tree(src: SourceText, sink: DiagnosticSink) -> Tree | None:
    """Parse; on errors report at most one per line (up to 20) and try to continue.

    After an error the parser drops unfinished constructs until the next token fits (panic
    mode); an error at the token right after the previous error is its consequence, not a new
    mistake, and is not reported.
    """
    reported: set[int] = set()
    last_end = [-1]  # stream position just after the last erroneous token
    lark = parser()

    def on_error(e: UnexpectedInput) -> bool:
        if isinstance(e, UnexpectedToken):
            start = getattr(e.token, "start_pos", None)
            end = getattr(e.token, "end_pos", None)
        else:
            start = e.pos_in_stream
            end = start + 1
        follow_on = (last_end[0] >= 0 and start is not None and start >= last_end[0]
                     and _BLANK.fullmatch(src.text, last_end[0], start) is not None)
        if not follow_on:
            code, msg, span = _classify(e, src, _prev_token(e))
            if span.line not in reported and len(reported) < 20:
                reported.add(span.line)
                sink.error(code, msg, span, source=src)
        if end is not None:
            last_end[0] = end
        if isinstance(e, UnexpectedToken):
            if e.token.type == "$END":
                return False
            _recover(e)
        return True

    try:
        return lark.parse(src.text, on_error=on_error)
    except UnexpectedInput as e:  # unrecoverable (characters, EOF)
        if not reported:
            code, msg, span = _classify(e, src, _prev_token(e))
            sink.error(code, msg, span, source=src)
        return None


def _recover(e: UnexpectedToken) -> None:
    """Pop unfinished constructs until the offending token fits, then feed it; else drop it."""
    ip = e.interactive_parser
    if ip is None:
        return
    ps = ip.parser_state
    states = ps.parse_conf.states
    tok = e.token
    cands = [tok]
    if tok.type == "NAME" and tok.value.upper() in SECTION_KEYWORDS | STATEMENT_STARTS:
        cands.append(Token.new_borrow_pos(tok.value.upper(), tok.value, tok))
    for k in range(len(ps.state_stack) - 1, 0, -1):
        for t in cands:
            if t.type not in states[ps.state_stack[k - 1]]:
                continue
            trial = ps.copy(deepcopy_values=False)
            del trial.state_stack[k:]
            del trial.value_stack[k - 1:]
            try:
                trial.feed_token(t)
            except UnexpectedInput:
                continue
            ps.state_stack[:] = trial.state_stack
            ps.value_stack[:] = trial.value_stack
            return


def _prev_token(e: UnexpectedInput) -> Token | None:
    """The last token the parser accepted before the error (the last leaf of its stack)."""
    hist = getattr(e, "token_history", None)
    if hist:
        return hist[-1]
    state = getattr(e, "state", None)
    try:
        stack = state.value_stack if state is not None else []
    except AttributeError:
        return None
    for v in reversed(stack):
        t = _last_leaf(v)
        if t is not None:
            return t
    return None


def _last_leaf(v) -> Token | None:
    """The last token under ``v`` (iterative: the stack may hold deeply nested trees)."""
    todo = [v]
    while todo:
        x = todo.pop()
        if isinstance(x, Token):
            return x
        if isinstance(x, Tree):
            todo.extend(x.children)  # the last child is popped first
    return None


def parse_method(src: SourceText, sink: DiagnosticSink) -> A.Method | None:
    """Parse ``src`` into an AST; ``None`` when the text has syntax errors.

    Valid text takes the fast path (fast_parse.py: the AST built during the LALR parse);
    anything else goes through the lark tree, which locates and labels the errors.
    """
    from .fast_parse import parse_fast

    method = parse_fast(src)
    if method is not None:
        return method
    return parse_method_lark(src, sink)


def parse_method_lark(src: SourceText, sink: DiagnosticSink) -> A.Method | None:
    """:func:`parse_method` through the lark tree (the reference the fast path must equal)."""
    n_before = len(sink.errors)
    tree = parse_tree(src, sink)
    if tree is None or len(sink.errors) > n_before:
        return None
    if not check_limits(tree, src, sink):
        return None
    return ToAst(src).transform(tree)
