"""Backslash escapes in method strings (E322, E323; grammar/README.md, "Strings").

A string holds any character but ``"``, ``\\`` and a line break; a backslash starts one of
Python's escapes: ``\\\\ \\" \\' \\n \\t \\r \\a \\b \\f \\v``, ``\\ooo`` (octal, at most
``\\377``), ``\\xhh``, ``\\uXXXX``, ``\\UXXXXXXXX`` and ``\\N{name}``. Any other backslash
sequence is E322 and an escape that names no character (a surrogate, past U+10FFFF, an unknown
name) E323, each located at its backslash: the text a method prints to the operator or
writes to a record is what its author meant, never a guess.

Decoded here by hand, not with the ``unicode_escape`` codec: that codec reads the text as
Latin-1 bytes (mangling non-ASCII text beside an escape), passes unknown escapes through with a
DeprecationWarning and raises on a truncated ``\\x``.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass

_SIMPLE = {"\\": "\\", '"': '"', "'": "'", "n": "\n", "t": "\t", "r": "\r", "a": "\a",
           "b": "\b", "f": "\f", "v": "\v"}
_ESCAPE = re.compile(r"""\\(?:(?P<simple>[\\"'abfnrtv])|(?P<oct>[0-7]{1,3})
                      |x(?P<x>[0-9A-Fa-f]{2})|u(?P<u>[0-9A-Fa-f]{4})|U(?P<U>[0-9A-Fa-f]{8})
                      |N\{(?P<N>[^{}"\\]*)\}|(?P<other>.?))""", re.X | re.S)
_WHAT = {"oct": "octal", "x": "\\x", "u": "\\u", "U": "\\U"}
_TAKES = {"x": "\\x takes two hex digits", "u": "\\u takes four hex digits",
          "U": "\\U takes eight hex digits", "N": "\\N takes a name in braces, \\N{DEGREE SIGN}"}


@dataclass(frozen=True)
class EscapeProblem:
    """A bad escape: where it starts in the string's body (after the opening quote)."""

    offset: int
    length: int
    code: str
    message: str


class StringEscapeError(ValueError):
    """A string with a bad escape reached the AST builder (the parse reports it first)."""

    def __init__(self, problem: EscapeProblem) -> None:
        super().__init__(problem.message)
        self.problem = problem


def _problem(m: re.Match) -> tuple[str, str] | None:
    """(code, message) for the escape ``m``, or ``None`` when it is one of the language's."""
    text = m.group(0)
    kind = m.lastgroup
    if kind == "other":
        after = m.group("other")
        if after in _TAKES:
            return ("E322", f"incomplete escape '{text}' in a string: {_TAKES[after]}; write "
                            "'\\\\' for a backslash")
        return ("E322", f"unknown escape '{text}' in a string: write '\\\\' for a backslash "
                        "(escapes: \\\\ \\\" \\n \\t \\r \\xhh \\uXXXX \\N{name} ...)")
    if kind == "simple":
        return None
    if kind == "N":
        try:
            unicodedata.lookup(m.group("N"))
        except KeyError:
            return ("E323", f"escape '{text}' names no character: no Unicode character has "
                            "that name")
        return None
    code = int(m.group(kind), 8 if kind == "oct" else 16)
    if kind == "oct" and code > 0o377:
        return ("E323", f"escape '{text}' names no character: an octal escape is at most \\377")
    if code > 0x10FFFF or 0xD800 <= code <= 0xDFFF:
        return ("E323", f"escape '{text}' names no character: {_WHAT[kind]} escapes name "
                        "U+0000-U+10FFFF without the surrogates U+D800-U+DFFF")
    return None


def _char(m: re.Match) -> str:
    kind = m.lastgroup
    if kind == "simple":
        return _SIMPLE[m.group("simple")]
    if kind == "N":
        return unicodedata.lookup(m.group("N"))
    return chr(int(m.group(kind), 8 if kind == "oct" else 16))


def escape_problems(body: str) -> list[EscapeProblem]:
    """The bad escapes of a string's body (the text between its quotes), in order.

    Parameters
    ----------
    body : str
        The string as written, without its quotes.

    Returns
    -------
    list of EscapeProblem
        Empty when every escape is one of the language's.
    """
    if "\\" not in body:
        return []
    out = []
    for m in _ESCAPE.finditer(body):
        found = _problem(m)
        if found is not None:
            out.append(EscapeProblem(m.start(), max(len(m.group(0)), 1), *found))
    return out


def unescape(body: str) -> str:
    """The value of a string whose body (the text between its quotes) is ``body``.

    Parameters
    ----------
    body : str
        The string as written, without its quotes.

    Returns
    -------
    str
        ``body`` with each escape replaced by the character it names.

    Raises
    ------
    StringEscapeError
        At the first escape that is not one of the language's (see :func:`escape_problems`).
    """
    if "\\" not in body:
        return body
    problems = escape_problems(body)
    if problems:
        raise StringEscapeError(problems[0])
    return _ESCAPE.sub(_char, body)
