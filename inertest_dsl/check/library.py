"""Procedure library: stdlib plans shipped as package data, the method's own, and ``use`` files."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from .. import ast as A
from ..parse import parse_method
from ..source import DiagnosticSink, SourceText


@dataclass(frozen=True)
class ProcedureDef:
    proc: A.Procedure
    source: SourceText


def _stdlib_dir() -> list[tuple[str, str]]:
    try:
        root = resources.files("stdlib_procedures").joinpath("plans")
        files = sorted((p for p in root.iterdir() if p.name.endswith(".itm")), key=lambda p: p.name)
        return [(f"stdlib_procedures/plans/{p.name}", p.read_text("utf-8")) for p in files]
    except (ModuleNotFoundError, FileNotFoundError):
        return []


@functools.lru_cache(maxsize=1)
def stdlib() -> tuple[dict[str, ProcedureDef], tuple]:
    """Parsed stdlib procedures by id, and any diagnostics of the stdlib files themselves."""
    procs: dict[str, ProcedureDef] = {}
    problems = []
    for name, text in _stdlib_dir():
        src = SourceText(name, text)
        sink = DiagnosticSink(src)
        m = parse_method(src, sink)
        problems.extend(sink.items)
        if m is None:
            continue
        for p in m.procedures:
            procs[p.id] = ProcedureDef(p, src)
    return procs, tuple(problems)


def load_uses(method: A.Method, src: SourceText, sink: DiagnosticSink) -> dict[str, ProcedureDef]:
    """Procedures from ``use "file.itm"`` imports, confined to the method's directory tree."""
    out: dict[str, ProcedureDef] = {}
    root = Path(src.name).resolve().parent
    for use in method.uses:
        if not use.is_path:
            if use.target not in ("stdlib",):
                sink.error("E290", f"unknown library '{use.target}': only 'stdlib' or a file path "
                                   "can be used", use.span)
            continue
        path = (root / use.target).resolve()
        if root not in path.parents and path != root:
            sink.error("E290", f"'{use.target}' is outside the method's root {root}; imports must "
                               "stay inside the method's folder", use.span)
            continue
        if not path.is_file():
            sink.error("E290", f"imported file '{use.target}' not found (looked for {path})",
                       use.span)
            continue
        isrc = SourceText(str(path), path.read_text(encoding="utf-8"))
        m = parse_method(isrc, sink)
        if m is None:
            continue
        for p in m.procedures:
            out[p.id] = ProcedureDef(p, isrc)
    return out
