"""What a check returns."""

from __future__ import annotations

from dataclasses import dataclass, field

from .. import ast as A
from .. import plan as P
from ..source import DiagnosticSink


@dataclass
class CheckResult:
    """What ``inertest check`` and ``plan`` report."""

    sink: DiagnosticSink
    method: A.Method | None = None
    plan: P.Plan | None = None
    observability: dict = field(default_factory=dict)
    is_library: bool = False

    @property
    def ok(self) -> bool:
        return self.sink.ok()
