"""Shared test fixtures: repository paths only (keep this file small and generic)."""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from pathlib import Path

import pytest

from tests.fuzz_profiles import load_profile

ROOT = Path(__file__).resolve().parent.parent

# Runs write report.html; the suite's many runs skip its figures (~0.3 s each), the report
# tests draw them (tests/integration/test_report.py sets the variable back).
os.environ.setdefault("INERTEST_REPORT_FIGURES", "0")

# The user cache (built parser, plugin plans, unit conversions) lives in a folder of this test
# session, removed at exit: results never depend on what an earlier checkout left in ~/.cache,
# and the CLI subprocesses of the tests inherit it. tests/unit/test_user_cache.py tests the cache.
if "INERTEST_CACHE_DIR" not in os.environ:
    _CACHE = tempfile.mkdtemp(prefix="inertest-test-cache-")
    os.environ["INERTEST_CACHE_DIR"] = _CACHE
    atexit.register(shutil.rmtree, _CACHE, ignore_errors=True)

# hypothesis: derandomized in CI, random with INERTEST_FUZZ=explore (`make fuzz`); see
# tests/fuzz_profiles.py
load_profile()


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository root (the directory holding ``pyproject.toml``)."""
    return ROOT


@pytest.fixture(scope="session")
def virtual_rig_path() -> Path:
    """The bundled virtual rig file ``examples/rigs/virtual.toml``."""
    return ROOT / "examples" / "rigs" / "virtual.toml"
