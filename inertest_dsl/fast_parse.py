"""The fast path of the parser: the AST built during an LALR parse, no lark tree in between.

It drives the parse table lark builds from grammar/inertest.lark (the grammar stays the one
source of truth), with a tokenizer made of the grammar's own terminal patterns in lark's order,
and calls the :class:`~inertest_dsl.to_ast.ToAst` callback of each rule as the rule is reduced,
with the rule's span computed from its first and last token the way lark's position propagation
does. What it produces is what ``ToAst().transform(lark tree)`` produces.

It declines (returns ``None``) whenever the text is not plainly valid: an unexpected token or
character, a number out of range, nesting beyond the limits. The caller (parse.py) then runs
the lark path, which reports the located diagnostics; so diagnostics never come from here.

Why the tokens are the same: the contextual lexer picks, among the terminals the parser state
accepts, the first that matches in lark's terminal order. The tokenizer picks the first among
all terminals; when that one is accepted by the state it is also the contextual lexer's pick.
A name that spells a keyword the state accepts is that keyword (lark's "unless" rule). Any
other case declines.
"""

from __future__ import annotations

import functools
import gc
import re
from typing import Any

from lark import Token
from lark.parsers.lalr_analysis import Shift as _SHIFT

from . import ast as A
from .regex_code import CODE_KEY, from_code, regex_code
from .source import SourceText
from .string_escapes import escape_problems
from .syntax_limits import EXPR_NODES, MAX_BLOCK_DEPTH, MAX_EXPR_DEPTH, _number_problem
from .to_ast import ToAst


class _Meta:
    """What ToAst reads of lark's ``Meta``: the rule's span, or ``empty``."""

    __slots__ = ("line", "column", "end_line", "end_column", "empty")

    def __init__(self, line, column, end_line, end_column, empty=False):
        self.line, self.column, self.end_line, self.end_column = line, column, end_line, end_column
        self.empty = empty


_EMPTY = _Meta(0, 0, 0, 0, True)


class _Value:
    """A reduced rule on the stack: its value, its extent (first to last token, parentheses
    and keywords included), its name (for the nesting limits) and its nesting depths."""

    __slots__ = ("v", "l", "c", "el", "ec", "name", "bd", "ed", "spliced")

    def __init__(self, v, l, c, el, ec, name, bd, ed, spliced=False):  # noqa: E741
        self.v, self.l, self.c, self.el, self.ec = v, l, c, el, ec
        self.name, self.bd, self.ed, self.spliced = name, bd, ed, spliced


_FORMAT = 4  # of the derived tables (in their user-cache key)
# the grammar's %ignore patterns: whitespace and comments, which no terminal starts with, so
# skipping them before each token is what picking the first matching terminal does
_SKIPPED = {"[ \t\r\n\f\ufeff]+", "#[^\n]*"}


class _Tables:
    """Everything the fast path needs, derived once from the lark parser (and kept in the user
    cache, so that a warm start builds no lark parser): scanner, parse table, rule plans."""

    def __init__(self, data: dict) -> None:
        self.scanner = from_code(data["scanner"], data.get("scanner_code"))
        self.retype: dict[str, str] = data["retype"]
        self.start, self.end = data["start"], data["end"]
        self.actions: dict[int, dict] = data["actions"]
        self.goto: dict[int, dict[str, int]] = data["goto"]
        self.chains: dict[tuple, int] = {}  # (state below, top, lookahead) -> top after `?a: b`s

    @staticmethod
    def derive(lark) -> dict:
        """The tables of ``lark`` as plain data (picklable)."""
        terms = list(lark.terminals)
        regex_terms = [t for t in terms if t.pattern.type == "re"]
        # str terminals a regex terminal matches fully are lexed as that regex, then retyped
        retype: dict[str, str] = {}
        embedded = set()
        for t in terms:
            if t.pattern.type != "str":
                continue
            for r in regex_terms:
                if r.priority == t.priority and re.fullmatch(r.pattern.to_regexp(),
                                                             t.pattern.value):
                    retype[t.pattern.value] = t.name
                    embedded.add(t.name)
                    break
        scan = [t for t in terms if t.name not in embedded]
        scan.sort(key=lambda x: (-x.priority, -x.pattern.max_width, -len(x.pattern.value), x.name))
        ignore = set(lark.lexer_conf.ignore)
        skip = [t.pattern.to_regexp() for t in scan if t.name in ignore]
        if set(skip) != _SKIPPED:
            raise RuntimeError("ignored terminals changed: review the scanner's skip prefix")
        inner = lark.parser.parser
        table = inner._parse_table
        if any(isinstance(k, str) for k in inner.parser.callbacks):
            raise RuntimeError("token callbacks: the fast path does not apply them")
        plans = {rule: _Tables._plan(rule) for rule in inner.parser.callbacks}
        # (str: lark names rules with Tokens, whose __eq__ would run in Python at every lookup)
        # state -> terminal -> (None, next state) for a shift, (plan, None) for a reduction
        actions = {state: {str(term): (None, arg) if act is _SHIFT else (plans[arg], None)
                           for term, (act, arg) in row.items() if term.isupper() or
                           term.startswith("$")}
                   for state, row in table.states.items()}
        goto = {state: {str(sym): arg for sym, (act, arg) in row.items()
                        if not (sym.isupper() or sym.startswith("$")) and act is _SHIFT}
                for state, row in table.states.items()}
        # the ignored text before a token, then the token: the first terminal that matches
        skip_re = "(?:" + "|".join(skip) + ")*+"  # possessive: skipped text is never re-read
        token_re = "|".join(f"(?P<{t.name}>{t.pattern.to_regexp()})" for t in scan
                            if t.name not in ignore)
        scanner = f"{skip_re}(?:{token_re})?"
        return {"scanner": scanner, "scanner_code": regex_code(scanner), "retype": retype,
                "start": table.start_states["start"], "end": table.end_states["start"],
                "actions": actions, "goto": goto}

    @staticmethod
    def _plan(rule) -> tuple:
        opts = rule.options
        expansion = rule.expansion
        empty = opts.empty_indices
        if empty:
            s = "".join(str(int(b)) for b in empty)
            nones = [len(ones) for ones in s.split("0")]
        else:
            nones = [0] * (len(expansion) + 1)
        include = []
        pending = 0
        for i, sym in enumerate(expansion):
            pending += nones[i]
            if opts.keep_all_tokens or not (sym.is_term and sym.filter_out):
                include.append((i, not sym.is_term and sym.name.startswith("_"), pending))
                pending = 0
        tail = pending + nones[len(expansion)]
        name = rule.alias or opts.template_source or rule.origin.name
        expand1 = bool(opts.expand1 and not rule.alias)
        inline = name.startswith("_")
        # `?a: b` with b kept as it is: the child passes through unchanged (extent included)
        passthrough = expand1 and len(expansion) == 1 and include == [(0, False, 0)] and not tail
        single = len(expansion) == 1 and include == [(0, False, 0)] and not tail
        return (len(expansion), str(rule.origin.name), str(name), tuple(include), tail, expand1,
                inline, passthrough, single)


@functools.lru_cache(maxsize=1)
def _tables() -> _Tables:
    from . import user_cache
    from .parse import parser, parser_key

    key = user_cache.key_of(parser_key(), _FORMAT, CODE_KEY)
    data = user_cache.load("fastparse", key)
    if not isinstance(data, dict):
        data = _Tables.derive(parser())
        user_cache.store("fastparse", key, data)
    return _Tables(data)


@functools.lru_cache(maxsize=1)
def _callbacks() -> dict[str, Any]:
    """Rule name -> the plain function behind ToAst's callback (called with self, meta, c)."""
    out = {}
    for klass in reversed(ToAst.__mro__):
        for name, f in vars(klass).items():
            base = getattr(f, "base_func", None)
            if base is not None:
                out[name] = base
    return out


class _Decline(Exception):
    """Not plainly valid: the lark path decides (and reports)."""


def parse_fast(src: SourceText) -> A.Method | None:
    """The AST of ``src``, or ``None`` when the lark path must parse it (see the module doc)."""
    enabled = gc.isenabled()
    if enabled:  # the parse allocates only acyclic nodes: collecting meanwhile is wasted time
        gc.disable()
    try:
        return _parse(src)
    except _Decline:
        return None
    except RecursionError:
        return None
    finally:
        if enabled:
            gc.enable()


def _tokens(text: str, tb: _Tables):
    """Tokens of the whole text (root choice), with lark's line and column counting."""
    scanner = tb.scanner.match
    retype = tb.retype
    numbers = ("QUANTITY", "NUMBER")
    new = str.__new__
    count, rindex = text.count, text.rindex
    pos, line, line_start, n = 0, 1, 0, len(text)
    checked: dict[str, bool] = {}
    out = []
    append = out.append
    while pos < n:
        m = scanner(text, pos)  # skipped text, then a token (the scanner always matches)
        kind = m.lastgroup
        if kind is None:
            if m.end() == n:  # only whitespace and comments left
                break
            raise _Decline
        start, end = m.span(kind)
        if start != pos:  # lines are counted in the skipped text (no token holds a newline)
            nl = count("\n", pos, start)
            if nl:
                line += nl
                line_start = rindex("\n", pos, start) + 1
        value = text[start:end]
        col = start - line_start + 1
        tok = new(Token, value)  # Token(kind, value, pos, line, col, ...) without its wrappers
        tok.type, tok.value, tok.start_pos, tok.end_pos = kind, value, start, end
        tok.line = tok.end_line = line
        tok.column, tok.end_column = col, col + (end - start)
        if kind in numbers:
            bad = checked.get(value)
            if bad is None:
                bad = checked[value] = _number_problem(tok) is not None
            if bad:
                raise _Decline  # E112: the lark path reports it
        elif kind == "STRING" and "\\" in value and escape_problems(value[1:-1]):
            raise _Decline  # E322 / E323: the lark path reports them
        append((tok, retype.get(value)))
        pos = end
    return out


def _parse(src: SourceText) -> A.Method:
    tb = _tables()
    toks = _tokens(src.text, tb)
    goto = tb.goto
    actions = tb.actions
    cbs = _callbacks()
    builder = ToAst(src)
    state_stack = [tb.start]
    value_stack: list = []
    end_state = tb.end
    last = toks[-1][0] if toks else None
    end_tok = Token.new_borrow_pos("$END", "", last) if last is not None else \
        Token("$END", "", 0, 1, 1)
    toks.append((end_tok, None))
    block, if_stmt = "block", "if_stmt"
    chains = tb.chains
    for tok, alt in toks:
        is_end = alt is None and tok.type == "$END"
        # the contextual lexer types a token in the state before the reductions it triggers
        if alt is not None and alt in actions[state_stack[-1]]:
            tok.type = alt
        typ = tok.type
        while True:
            action = actions[state_stack[-1]].get(typ)
            if action is None:
                raise _Decline
            plan, shift_to = action
            if plan is None:
                if is_end:
                    raise _Decline
                state_stack.append(shift_to)
                value_stack.append(tok)
                break
            if plan[7]:  # `?a: b` reductions only replace the top state: follow the whole
                below = state_stack[-2]  # chain of them at once (the expression precedence
                key = (below, state_stack[-1], typ)  # levels: nine for a plain operand)
                top = chains.get(key)
                if top is None:
                    top = state_stack[-1]
                    while action is not None and action[0] is not None and action[0][7]:
                        top = goto[below][action[0][1]]
                        action = actions[top].get(typ)
                    chains[key] = top
                state_stack[-1] = top
                continue
            size, origin, name, include, tail, expand1, inline, _, single = plan
            if single:  # one child kept as it is (most rules): its extent is the rule's
                ch = value_stack.pop()
                del state_stack[-1]
                if ch.__class__ is Token:
                    first = ch
                    line, col, end_line, end_col = ch.line, ch.column, ch.end_line, ch.end_column
                elif ch.l:
                    first = ch
                    line, col, end_line, end_col = ch.l, ch.c, ch.el, ch.ec
                else:
                    first = None
                    line = col = end_line = end_col = 0
                filtered = [ch]
                bd = ed = 0
            else:
                if size:
                    children = value_stack[-size:]
                    del state_stack[-size:]
                    del value_stack[-size:]
                else:
                    children = []
                # extent: from the first to the last child that has one (a token always has)
                first = last_child = None
                for ch in children:
                    if ch.__class__ is Token or ch.l:
                        first = ch
                        break
                if first is not None:
                    for ch in reversed(children):
                        if ch.__class__ is Token or ch.l:
                            last_child = ch
                            break
                    if first.__class__ is Token:
                        line, col = first.line, first.column
                    else:
                        line, col = first.l, first.c
                    if last_child.__class__ is Token:
                        end_line, end_col = last_child.end_line, last_child.end_column
                    else:
                        end_line, end_col = last_child.el, last_child.ec
                else:
                    line = col = end_line = end_col = 0
                filtered: list = []
                bd = ed = 0
                for i, expand, nones in include:
                    if nones:
                        filtered.extend([None] * nones)
                    ch = children[i]
                    if expand:  # an inlined _rule: its children join ours
                        filtered.extend(ch.v)
                        if ch.bd > bd:
                            bd = ch.bd
                        if ch.ed > ed:
                            ed = ch.ed
                    else:
                        filtered.append(ch)
            if tail:
                filtered.extend([None] * tail)
            if expand1 and len(filtered) == 1:  # ?rule with one child: the child itself
                only = filtered[0]
                if only.__class__ is Token:
                    value = only  # lark moves no position onto a token
                else:
                    value = _Value(only.v, line, col, end_line, end_col, only.name, only.bd,
                                   only.ed, only.spliced)
            elif inline:
                for ch in filtered:
                    if ch is not None and ch.__class__ is not Token:
                        if ch.bd > bd:
                            bd = ch.bd
                        if ch.ed > ed:
                            ed = ch.ed
                value = _Value(filtered, line, col, end_line, end_col, None, bd, ed, True)
            else:
                f = cbs.get(name)
                if f is None:
                    raise _Decline  # a rule ToAst does not build: not in this grammar
                args = []
                for ch in filtered:
                    if ch is None or ch.__class__ is Token:
                        args.append(ch)
                        continue
                    b = ch.bd + (1 if name == if_stmt and ch.name == if_stmt else 0)
                    if b > bd:
                        bd = b
                    if ch.ed > ed:
                        ed = ch.ed
                    args.append(ch.v)
                if name == block:
                    bd += 1
                if name in EXPR_NODES:
                    ed += 1
                if bd > MAX_BLOCK_DEPTH or ed > MAX_EXPR_DEPTH:
                    raise _Decline  # E110 / E111: the lark path reports them
                meta = _Meta(line, col, end_line, end_col) if first is not None else _EMPTY
                value = _Value(f(builder, meta, args), line, col, end_line, end_col, name, bd, ed)
            state_stack.append(goto[state_stack[-1]][origin])
            value_stack.append(value)
            if is_end and state_stack[-1] == end_state:
                result = value_stack[-1]
                method = result.v if result.__class__ is _Value else None
                if not isinstance(method, A.Method):
                    raise _Decline
                return method
    raise _Decline
