"""What the elaborator carries through a method: scopes, the scoped sink, result bindings."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..source import DiagnosticSink, SourceText, Span


class ScopedSink:
    """Forwards to the method's sink with the source file of the code being elaborated."""

    def __init__(self, sink: DiagnosticSink, source: SourceText) -> None:
        self.sink, self.source = sink, source

    def error(self, code: str, message: str, span: Span, *notes: str) -> None:
        self.sink.error(code, message, span, *notes, source=self.source)

    def warning(self, code: str, message: str, span: Span, *notes: str) -> None:
        self.sink.warning(code, message, span, *notes, source=self.source)


@dataclass
class Scope:
    """One section or procedure body: its names, its source file and the enclosing call."""

    env: dict
    source: SourceText
    sink: ScopedSink
    section: str
    call: int | None = None
    depth: int = 0


@dataclass
class ResultInfo:
    """A name bound to a procedure's results (``cal[25 degC] = ...``)."""

    procedure: str
    outputs: dict[str, str]
    indexed: bool
    keys: list = field(default_factory=list)


__all__ = ["ResultInfo", "Scope", "ScopedSink"]
