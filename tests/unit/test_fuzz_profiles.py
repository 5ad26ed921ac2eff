"""The suite's hypothesis profiles: CI is deterministic, exploring is opt-in (tests/fuzz_profiles.py)."""

from __future__ import annotations

import pytest
from hypothesis import settings

from tests.fuzz_profiles import EXAMPLES_ENV, PROFILE_ENV, examples, load_profile


@pytest.fixture
def restore_profile():
    before = settings.get_current_profile_name()
    yield
    settings.load_profile(before)


def test_the_suite_runs_derandomized_without_a_database(monkeypatch, restore_profile):
    monkeypatch.delenv(PROFILE_ENV, raising=False)
    assert load_profile() == "ci"
    assert settings.default.derandomize and settings.default.database is None
    assert settings.default.deadline is None and settings.default.print_blob
    assert examples(150) == 150


def test_explore_is_random_with_many_examples_and_a_local_database(monkeypatch, restore_profile,
                                                                   repo_root):
    monkeypatch.setenv(PROFILE_ENV, "explore")
    monkeypatch.setenv(EXAMPLES_ENV, "3000")
    assert load_profile() == "explore"
    assert not settings.default.derandomize
    assert examples(150) == 3000
    # the database is under .hypothesis/, which git ignores: found examples are never committed
    assert str(settings.default.database.path).startswith(str(repo_root / ".hypothesis"))
    assert ".hypothesis/" in (repo_root / ".gitignore").read_text().splitlines()


def test_an_unknown_profile_is_refused(monkeypatch, restore_profile):
    monkeypatch.setenv(PROFILE_ENV, "fast")
    with pytest.raises(ValueError, match="INERTEST_FUZZ='fast'"):
        load_profile()
