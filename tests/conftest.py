"""Shared test fixtures: repository paths only (keep this file small and generic)."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository root (the directory holding ``pyproject.toml``)."""
    return ROOT


@pytest.fixture(scope="session")
def virtual_rig_path() -> Path:
    """The bundled virtual rig file ``examples/rigs/virtual.toml``."""
    return ROOT / "examples" / "rigs" / "virtual.toml"
