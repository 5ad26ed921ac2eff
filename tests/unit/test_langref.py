"""docs/reference.md is generated: it matches its generator, which reads the code and samples."""

from __future__ import annotations

from pathlib import Path

import pytest

from inertest_dsl import langref

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def rendered() -> str:
    return langref.render()


def test_language_reference_is_in_sync_with_the_code(rendered):
    text = (REPO / "docs" / "reference.md").read_text(encoding="utf-8")
    assert text == rendered, \
        "docs/reference.md is stale: python -m inertest_dsl.langref > docs/reference.md"


def test_every_emitted_code_is_listed_with_an_example_or_its_message(rendered):
    uses = langref.code_uses()
    assert {"E102", "E201", "E272", "W264"} <= set(uses)  # parse table, calls, warnings
    text = rendered
    for code in uses:
        assert f"| {code} |" in text and f"### {code}\n" in text
    sample = langref.sample_for("E272")
    shown = langref.example("E272", sample)
    assert shown.startswith(f"{sample.relative_to(REPO)}:") and "error E272" in shown
    assert "^" in shown.splitlines()[-1]
