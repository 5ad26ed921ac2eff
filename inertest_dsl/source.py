"""Source text, spans and the one diagnostics sink every front-end pass writes to."""

from __future__ import annotations

import errno
import functools
import os
import stat
import unicodedata
from dataclasses import dataclass, field
from pathlib import Path


MAX_METHOD_BYTES = 4 * 2**20  # a method (or a `use` file) is text a person reviews


class InputFileError(OSError):
    """A file that cannot be an input: not a regular file, too large, or not UTF-8 text.

    An ``OSError`` so that every reader that reports unreadable files reports these too;
    ``strerror`` is the one-line reason.
    """

    def __init__(self, reason: str) -> None:
        super().__init__(errno.EINVAL, reason)


def read_bounded(path: str | Path, max_bytes: int) -> bytes:
    """The bytes of a regular file of at most ``max_bytes`` (never reads a device or a pipe)."""
    st = os.stat(path)
    if not stat.S_ISREG(st.st_mode):
        raise InputFileError("not a regular file")
    if st.st_size > max_bytes:
        raise InputFileError(f"file too large ({st.st_size / 2**20:.1f} MiB; at most "
                             f"{max_bytes / 2**20:.0f} MiB)")
    with open(path, "rb") as fh:
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:  # grew while we looked
        raise InputFileError(f"file too large (more than {max_bytes / 2**20:.0f} MiB)")
    return data


def decode_utf8(data: bytes) -> str:
    """UTF-8 text, or :class:`InputFileError` saying where the first bad byte is."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
            raise InputFileError("not UTF-8 text (it looks like UTF-16; save it as UTF-8)") from None
        line = data.count(b"\n", 0, e.start) + 1
        col = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
        raise InputFileError(f"not UTF-8 text (byte 0x{data[e.start]:02x} at line {line}, "
                             f"column {col})") from None


@dataclass(frozen=True)
class Span:
    """A region of a source file: 1-based line and column of start and end (end exclusive)."""

    line: int
    column: int
    end_line: int
    end_column: int

    @staticmethod
    def none() -> "Span":
        return Span(0, 0, 0, 0)


@dataclass(frozen=True)
class SourceText:
    """The text of one method file and the name it is reported under."""

    name: str
    text: str

    @staticmethod
    def from_path(path: str | Path) -> "SourceText":
        """Read a method file; :class:`InputFileError` (an ``OSError``) when it is unfit."""
        # bytes, not read_text: no newline translation, so the text hashes like the file
        return SourceText(str(path), decode_utf8(read_bounded(path, MAX_METHOD_BYTES)))

    @functools.cached_property
    def lines(self) -> list[str]:
        return self.text.splitlines()

    def line_text(self, line: int) -> str:
        lines = self.lines
        return lines[line - 1] if 1 <= line <= len(lines) else ""


SEVERITIES = ("error", "warning", "note")


@dataclass(frozen=True)
class Diagnostic:
    """One located message. ``code`` is stable (E1xx syntax, E2xx check, W... warnings)."""

    severity: str
    code: str
    message: str
    span: Span
    source: SourceText | None = None
    notes: tuple[str, ...] = ()

    def render(self, color: bool = False) -> str:
        """``file:line:col: severity CODE: message`` plus the source line and a caret run."""
        src = self.source
        if src is None:
            where = "<input>"
        elif self.span.line > 0:
            where = f"{src.name}:{self.span.line}:{self.span.column}"
        else:  # about the file as a whole (it cannot be read)
            where = src.name
        head = f"{where}: {self.severity} {self.code}: {self.message}"
        out = [head]
        out.extend(f"  {n}" for n in self.notes)
        if src and self.span.line > 0:
            text = src.line_text(self.span.line)
            gutter = f"{self.span.line:>5} | "
            out.append(gutter + text)
            start = max(self.span.column - 1, 0)
            if self.span.end_line == self.span.line and self.span.end_column > self.span.column:
                width = self.span.end_column - self.span.column
            else:
                width = max(len(text.rstrip()) - start, 1)
            pad = "".join("\t" if c == "\t" else " " for c in text[:start])
            carets = "^" * max(_display_width(text[start:start + width]), 1)
            out.append(" " * 5 + " | " + pad + carets)
        return "\n".join(out)


def _display_width(s: str) -> int:
    return sum(2 if unicodedata.east_asian_width(c) in "WF" else 1 for c in s)


@dataclass
class DiagnosticSink:
    """Collects diagnostics for one check; ``ok()`` gates everything downstream."""

    source: SourceText | None = None
    items: list[Diagnostic] = field(default_factory=list)

    def error(self, code: str, message: str, span: Span, *notes: str,
              source: SourceText | None = None) -> None:
        self._add("error", code, message, span, notes, source)

    def warning(self, code: str, message: str, span: Span, *notes: str,
                source: SourceText | None = None) -> None:
        self._add("warning", code, message, span, notes, source)

    def _add(self, severity: str, code: str, message: str, span: Span, notes: tuple[str, ...],
             source: SourceText | None) -> None:
        d = Diagnostic(severity, code, message, span, source or self.source, tuple(notes))
        if d not in self.items:
            self.items.append(d)

    def extend(self, other: "DiagnosticSink") -> None:
        for d in other.items:
            if d not in self.items:
                self.items.append(d)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "error"]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.items if d.severity == "warning"]

    def ok(self) -> bool:
        return not self.errors

    def codes(self) -> list[str]:
        return [d.code for d in self.items]

    def render(self) -> str:
        ordered = sorted(self.items, key=lambda d: ((d.source.name if d.source else ""),
                                                      d.span.line, d.span.column))
        return "\n".join(d.render() for d in ordered)
