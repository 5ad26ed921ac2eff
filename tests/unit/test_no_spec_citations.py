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
