"""Which source file a step came from (the method's own, or a stdlib procedure file)."""

from __future__ import annotations

from ..source import SourceText
from .library import stdlib


def source_of(step, src: SourceText) -> SourceText:
    """The source text of the file ``step.where`` points into (``src`` if unknown)."""
    if step.where.file == src.name:
        return src
    std, _ = stdlib()
    for pdef in std.values():
        if pdef.source.name == step.where.file:
            return pdef.source
    return src
