"""Source text, spans and the one diagnostics sink every front-end pass writes to."""

from __future__ import annotations

import functools
import unicodedata
from dataclasses import dataclass, field
from pathlib import Path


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
        p = Path(path)
        # bytes, not read_text: no newline translation, so the text hashes like the file
        return SourceText(str(path), p.read_bytes().decode("utf-8"))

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
