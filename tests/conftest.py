"""Shared test fixtures: repository paths only (keep this file small and generic)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

# Runs write report.html; the suite's many runs skip its figures (~0.3 s each), the report
# tests draw them (tests/integration/test_report.py sets the variable back).
os.environ.setdefault("INERTEST_REPORT_FIGURES", "0")


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository root (the directory holding ``pyproject.toml``)."""
    return ROOT


@pytest.fixture(scope="session")
def virtual_rig_path() -> Path:
    """The bundled virtual rig file ``examples/rigs/virtual.toml``."""
    return ROOT / "examples" / "rigs" / "virtual.toml"
