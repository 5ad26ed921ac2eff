"""A compiled regular expression as plain data, so that a cache can hand it back compiled.

``re.compile`` parses and compiles a pattern in Python; for the fast parser's scanner (every
terminal of the grammar in one alternation) that is a tenth of a warm ``inertest check``.
:func:`regex_code` keeps what ``re`` hands to ``_sre.compile`` at the end, and
:func:`from_code` calls ``_sre.compile`` with it: the same pattern object (``==`` compares the
pattern, the flags and the code). The code format belongs to one Python build, hence
:data:`CODE_KEY` in the cache key, and any mismatch falls back to ``re.compile``.
"""

from __future__ import annotations

import re
import sys
from typing import Any

try:
    import _sre
    from re import _compiler, _parser
except ImportError:  # another implementation: no code to keep
    _sre = None

CODE_KEY = (sys.implementation.name, sys.version_info[:3], getattr(_sre, "MAGIC", None))


def regex_code(pattern: str) -> tuple | None:
    """What ``re.compile(pattern)`` passes to ``_sre.compile`` (``None`` if unavailable or if
    rebuilding it does not give ``re.compile``'s own pattern)."""
    if _sre is None:
        return None
    try:
        p = _parser.parse(pattern, 0)
        code = _compiler._code(p, 0)
        index = [None] * p.state.groups
        for name, i in p.state.groupdict.items():
            index[i] = name
        # (plain ints: re's opcodes are named int constants, which do not pickle)
        args = (pattern, p.state.flags, [int(c) for c in code], p.state.groups - 1,
                dict(p.state.groupdict), tuple(index))
        ok = _sre.compile(*args) == re.compile(pattern)
    except Exception:  # noqa: BLE001 - internals changed: compile normally instead
        return None
    return args if ok else None


def from_code(pattern: str, code: Any) -> re.Pattern:
    """The pattern compiled from ``code`` (see :func:`regex_code`), else ``re.compile``."""
    if _sre is not None and isinstance(code, tuple) and code and code[0] == pattern:
        try:
            return _sre.compile(*code)
        except Exception:  # noqa: BLE001 - a stale or foreign code: compile normally
            pass
    return re.compile(pattern)
