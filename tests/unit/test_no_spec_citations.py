"""User-facing text cites only documents that ship in the repository.

Diagnostics, help texts and docstrings (estimator docstrings are ``inertest estimate ID --help``)
are string literals; the specification documents behind them are not shipped, so no string may
cite them. Comments may.
"""

from __future__ import annotations

import io
import re
import tokenize
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SPEC = re.compile(r"\b(?:0[0-4]|[1-4]0)-(?:conventions|equipment|method-documents|accelerometers"
                  r"|accel|gyros|imu|data-processing)\b|\bconventions §|\bspec \d\d\b|shared/spec")


def _strings(path: Path):
    src = path.read_text(encoding="utf-8")
    for tok in tokenize.generate_tokens(io.StringIO(src).readline):
        if tok.type == tokenize.STRING:
            yield tok.start[0], tok.string


def test_no_string_in_the_shipped_code_cites_the_unshipped_spec():
    hits = [f"{p.relative_to(REPO)}:{line}: {s[:70]!r}"
            for pkg in ("inertest_dsl", "stdlib_procedures", "rigs", "bench")
            for p in sorted((REPO / pkg).rglob("*.py"))
            for line, s in _strings(p) if SPEC.search(s)]
    assert not hits, "\n".join(hits)


def test_the_docs_cite_no_unshipped_spec():
    docs = [REPO / "README.md", REPO / "grammar" / "README.md", *sorted((REPO / "docs").glob("*.md"))]
    hits = [f"{d.relative_to(REPO)}:{n}" for d in docs
            for n, text in enumerate(d.read_text(encoding="utf-8").splitlines(), 1)
            if SPEC.search(text)]
    assert not hits, hits


def test_the_pattern_finds_a_citation():
    assert SPEC.search("soak predicate of 01-equipment §11.4")
    assert SPEC.search("(conventions §5.4)") and SPEC.search("spec ``40-data-processing.md``")
    assert not SPEC.search("docs/execution.md")


MD = re.compile(r"(?<![\w/.-])((?:[\w-]+/)*[\w-]+\.md)\b")
SHIPPED = {p.relative_to(REPO).as_posix() for p in REPO.rglob("*.md")
           if ".venv" not in p.parts and "_build" not in p.parts}


def _resolves(name: str) -> bool:
    return name in SHIPPED or any(s.endswith("/" + name) for s in SHIPPED)


def test_every_cited_document_ships_with_the_repository():
    """A string or a doc naming a ``.md`` file names one that is in the repository."""
    hits = [f"{p.relative_to(REPO)}:{line}: {m}"
            for pkg in ("inertest_dsl", "stdlib_procedures", "rigs", "bench")
            for p in sorted((REPO / pkg).rglob("*.py"))
            for line, s in _strings(p) for m in MD.findall(s) if not _resolves(m)]
    docs = [REPO / "README.md", REPO / "grammar" / "README.md", *sorted((REPO / "docs").glob("*.md"))]
    hits += [f"{d.relative_to(REPO)}:{n}: {m}" for d in docs
             for n, text in enumerate(d.read_text(encoding="utf-8").splitlines(), 1)
             for m in MD.findall(text) if not _resolves(m)]
    assert not hits, "\n".join(hits)


def test_the_md_pattern():
    assert MD.findall("see docs/rig-files.md and (protocols.md §3)") == ["docs/rig-files.md",
                                                                       "protocols.md"]
    assert not _resolves("protocols.md") and _resolves("docs/reference.md")
