"""Limits on what a method may nest and how large its numbers may be (E110-E112), and the
strings' escapes (E322, E323: string_escapes.py).

Checked on the lark tree, iteratively, before the AST is built: the check passes walk the AST
recursively, so unbounded nesting would end in a RecursionError instead of a diagnostic.
Documented in grammar/README.md ("Limits").
"""

from __future__ import annotations

import math

from lark import Token, Tree

from .source import DiagnosticSink, SourceText, Span
from .string_escapes import escape_problems

MAX_BLOCK_DEPTH = 16  # nested { } blocks of statements, each `else if` counting one
MAX_EXPR_DEPTH = 64  # nested operators, calls, indexing and list brackets in one expression
EXPR_NODES = frozenset({"binop", "compare", "or_", "and_", "not_", "neg", "index", "attr", "call",
                        "list"})


def split_literal(text: str) -> tuple[str, str]:
    """A QUANTITY token ``"1.5e3 deg/s"`` -> (``"1.5e3"``, ``"deg/s"``), as written."""
    i = 0
    while i < len(text) and (text[i].isdigit() or text[i] in ".eE+-"):
        if text[i] in "eE" and not (i + 1 < len(text) and (text[i + 1].isdigit() or text[i + 1] in "+-")):
            break
        i += 1
    return text[:i], text[i:].strip()


def _span(node) -> Span:
    if isinstance(node, Token):
        return Span(node.line or 0, node.column or 0, node.end_line or node.line or 0,
                    node.end_column or (node.column or 0) + len(node))
    meta = node.meta
    if getattr(meta, "empty", True):
        return Span.none()
    return Span(meta.line, meta.column, meta.line, meta.column + 1)


def _number_problem(tok: Token) -> str | None:
    from .units import UnitError, unit_info

    text = str(tok)
    num, unit = split_literal(text) if tok.type == "QUANTITY" else (text, "")
    value = float(num)
    if not math.isfinite(value):
        return f"number {num} is too large (the largest is about 1.8e308)"
    if unit:
        try:
            info = unit_info(unit)
        except UnitError:
            return None  # an unknown unit is reported by the check (E203)
        if not math.isfinite(value * info.factor + info.offset):
            return f"{text} is too large once converted to SI units"
    return None


def check_limits(tree: Tree, src: SourceText, sink: DiagnosticSink) -> bool:
    """Report nesting beyond the limits (E110, E111), numbers that overflow (E112) and bad
    escapes in strings (E322, E323).

    Returns ``True`` when the tree is within every limit.
    """
    too_deep: dict[str, list[Span]] = {"E110": [], "E111": []}
    numbers: list[tuple[Span, str]] = []
    escapes: list[tuple[Span, str, str]] = []
    stack: list[tuple[object, str, int, int]] = [(tree, "", 0, 0)]
    while stack:
        node, parent, blocks, exprs = stack.pop()
        if isinstance(node, Token):
            if node.type in ("QUANTITY", "NUMBER"):
                problem = _number_problem(node)
                if problem:
                    numbers.append((_span(node), problem))
            elif node.type == "STRING" and "\\" in node:
                col = (node.column or 0) + 1  # the body starts after the quote
                escapes.extend((Span(node.line or 0, col + p.offset, node.line or 0,
                                     col + p.offset + p.length), p.code, p.message)
                               for p in escape_problems(str(node)[1:-1]))
            continue
        if not isinstance(node, Tree):
            continue
        if node.data == "block" or (node.data == "if_stmt" and parent == "if_stmt"):
            blocks += 1
            if blocks == MAX_BLOCK_DEPTH + 1:
                too_deep["E110"].append(_span(node))
        if node.data in EXPR_NODES:
            exprs += 1
            if exprs == MAX_EXPR_DEPTH + 1:
                too_deep["E111"].append(_span(node))
        stack.extend((c, node.data, blocks, exprs) for c in node.children)
    where = lambda s: (s.line, s.column)  # noqa: E731
    if too_deep["E110"]:
        sink.error("E110", f"statements nested more than {MAX_BLOCK_DEPTH} blocks deep; move the "
                           "inner part into a procedure", min(too_deep["E110"], key=where),
                   source=src)
    if too_deep["E111"]:
        sink.error("E111", f"expression nested more than {MAX_EXPR_DEPTH} levels deep (operators, "
                           "calls, brackets); split it with named values",
                   min(too_deep["E111"], key=where), source=src)
    for span, problem in sorted(numbers, key=lambda x: where(x[0]))[:20]:
        sink.error("E112", problem, span, source=src)
    for span, code, problem in sorted(escapes, key=lambda x: where(x[0]))[:20]:
        sink.error(code, problem, span, source=src)
    return not (too_deep["E110"] or too_deep["E111"] or numbers or escapes)
