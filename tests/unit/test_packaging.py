"""pyproject.toml declares every package and data folder, so installing prints no warnings.

setuptools warns ("Package ... is absent from the packages configuration") for each folder that
holds shipped files but is not a declared package; the FMU model folders (C sources) and the
plan folder are such data packages. A new FMU model folder or Python package must be added to
``[tool.setuptools] packages`` and, for data, ``[tool.setuptools.package-data]``.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
CONF = tomllib.loads((REPO / "pyproject.toml").read_text())
SETUP = CONF["tool"]["setuptools"]
DATA_SUFFIXES = {".c", ".h", ".xml", ".itm", ".j2", ".toml", ".lark"}


def _dotted(folder: Path) -> str:
    rel = folder.relative_to(REPO)
    if rel.parts[0] == "grammar":
        return ".".join(("inertest_dsl", "_grammar", *rel.parts[1:]))
    return ".".join(rel.parts)


def _folders():
    for top in ("inertest_dsl", "stdlib_procedures", "rigs"):
        for d in [REPO / top, *sorted((REPO / top).rglob("*"))]:
            if not d.is_dir() or any(p.startswith((".", "_build", "__pycache__"))
                                     for p in d.relative_to(REPO).parts):
                continue
            yield d


def test_every_python_package_and_data_folder_is_declared():
    declared = set(SETUP["packages"])
    missing = []
    for d in _folders():
        has_code = (d / "__init__.py").is_file()
        has_data = any(f.suffix in DATA_SUFFIXES for f in d.iterdir() if f.is_file())
        if (has_code or has_data) and _dotted(d) not in declared:
            missing.append(_dotted(d))
    assert not missing, f"add to [tool.setuptools] packages in pyproject.toml: {missing}"


def test_every_data_package_ships_its_files():
    data = SETUP["package-data"]
    for d in _folders():
        files = [f for f in d.iterdir() if f.is_file() and f.suffix in DATA_SUFFIXES]
        if not files:
            continue
        patterns = data.get(_dotted(d), [])
        unshipped = [f.name for f in files if not any(f.match(p) for p in patterns)]
        assert not unshipped, f"{_dotted(d)}: add patterns to [tool.setuptools.package-data] " \
                              f"for {unshipped}"


def test_license_is_an_spdx_expression():
    assert isinstance(CONF["project"]["license"], str)  # a table is deprecated (warns)
