"""What the elaborator carries through a method: scopes, the scoped sink, result bindings."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..source import DiagnosticSink, SourceText, Span


@dataclass(frozen=True)
class Frame:
    """One procedure call on the way to the code being elaborated: where, and what it calls."""

    source: SourceText
    span: Span
    procedure: str


def _at(source: SourceText, span: Span) -> str:
    return f"{source.name}:{span.line}:{span.column}"


class ScopedSink:
    """Forwards to the method's sink with the source file of the code being elaborated.

    Inside procedure calls ``chain`` holds the call sites, outermost first. A mistake found in
    another file (a stdlib plan) is reported at the user's own call, with the place in the
    procedure and the calls in between as notes; one in the method's own file stays where it
    is.
    """

    def __init__(self, sink: DiagnosticSink, source: SourceText,
                 chain: tuple[Frame, ...] = ()) -> None:
        self.sink, self.source, self.chain = sink, source, chain

    def error(self, code: str, message: str, span: Span, *notes: str) -> None:
        source, span, notes = self._locate(span, notes)
        self.sink.error(code, message, span, *notes, source=source)

    def warning(self, code: str, message: str, span: Span, *notes: str) -> None:
        source, span, notes = self._locate(span, notes)
        self.sink.warning(code, message, span, *notes, source=source)

    def _locate(self, span: Span, notes: tuple[str, ...]):
        outer = self.chain[0] if self.chain else None
        if outer is None or outer.source.name == self.source.name or span.line <= 0:
            return self.source, span, notes
        trail = [f"in procedure '{self.chain[-1].procedure}' at {_at(self.source, span)}"]
        trail += [f"called from '{caller.procedure}' at {_at(f.source, f.span)}"
                  for caller, f in reversed(list(zip(self.chain, self.chain[1:])))]
        return outer.source, outer.span, (*notes, *trail)


@dataclass
class Scope:
    """One section or procedure body: its names, its source file and the enclosing call."""

    env: dict
    source: SourceText
    sink: ScopedSink
    section: str
    call: int | None = None
    depth: int = 0
    chain: tuple[Frame, ...] = ()  # the calls that lead here, outermost first


@dataclass
class ResultInfo:
    """A name bound to a procedure's results (``cal[25 degC] = ...``)."""

    procedure: str
    outputs: dict[str, str]
    indexed: bool
    keys: list = field(default_factory=list)  # index values, in assignment order
    spans: list = field(default_factory=list)  # the assignment of each key


__all__ = ["Frame", "ResultInfo", "Scope", "ScopedSink"]
