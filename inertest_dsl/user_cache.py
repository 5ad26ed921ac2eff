"""A per-user cache of derived data (built parser, parsed plugin plans, unit conversions).

Everything in it can be rebuilt: an entry is keyed by a fingerprint of what it was derived from
(file sizes and modification times, versions), a stale or unreadable entry is ignored, and a
cache folder that cannot be written (a read-only install, a full disk) only costs speed.

Folder: ``$INERTEST_CACHE_DIR``, else ``$XDG_CACHE_HOME/inertest``, else ``~/.cache/inertest``;
``INERTEST_CACHE_DIR=off`` disables it.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import sys
import tempfile
from pathlib import Path
from typing import Any, Iterable

_FORMAT = 1  # bump when the layout of an entry changes
KEEP = 8  # entries kept per name


def cache_dir() -> Path | None:
    """The cache folder (created on first use), or ``None`` when caching is off or impossible."""
    env = os.environ.get("INERTEST_CACHE_DIR")
    if env is not None and env.strip().lower() in ("", "0", "off", "none", "false"):
        return None
    try:
        if env:
            base = Path(env)
        else:
            xdg = os.environ.get("XDG_CACHE_HOME")
            base = Path(xdg) / "inertest" if xdg else Path.home() / ".cache" / "inertest"
        base.mkdir(parents=True, exist_ok=True)
    except (OSError, RuntimeError):  # no home directory, not creatable
        return None
    return base if os.access(base, os.W_OK | os.X_OK) else None


def files_fingerprint(paths: Iterable[Path]) -> list[tuple[str, int, int]]:
    """(path, size, mtime in ns) of each existing file: what a derived entry depends on."""
    out = []
    for p in paths:
        try:
            st = os.stat(p)
        except OSError:
            continue
        out.append((str(p), st.st_size, st.st_mtime_ns))
    return out


def tree_files(folder: Path, suffixes: tuple[str, ...]) -> list[Path]:
    """Files under ``folder`` (recursively, sorted) with one of ``suffixes``; skips caches."""
    out: list[Path] = []
    try:
        entries = sorted(os.scandir(folder), key=lambda e: e.name)
    except OSError:
        return out
    for e in entries:
        if e.is_dir(follow_symlinks=False):
            if e.name not in ("__pycache__", ".git") and not e.name.startswith("."):
                out.extend(tree_files(Path(e.path), suffixes))
        elif e.name.endswith(suffixes):
            out.append(Path(e.path))
    return out


def key_of(*parts: Any) -> str:
    """A short hash of ``parts`` (their repr) plus the Python version and the cache format."""
    h = hashlib.sha256(repr((_FORMAT, sys.version_info[:3], sys.implementation.name, parts))
                       .encode("utf-8", "surrogatepass"))
    return h.hexdigest()[:24]


def load(name: str, key: str) -> Any | None:
    """The object stored under ``name`` with ``key`` (one file per name and key); else ``None``."""
    folder = cache_dir()
    if folder is None:
        return None
    try:
        with open(folder / f"{name}-{key}.pickle", "rb") as fh:
            stored_key, value = pickle.load(fh)
    except Exception:  # missing, truncated, from another version: rebuild
        return None
    return value if stored_key == key else None


def store(name: str, key: str, value: Any) -> None:
    """Store ``value`` under ``name`` (atomically: readers never see half a file)."""
    folder = cache_dir()
    if folder is None:
        return
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                pickle.dump((key, value), fh, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, folder / f"{name}-{key}.pickle")
        except BaseException:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise
    except Exception:  # read-only, full disk, unpicklable: only speed is lost
        return
    _prune(folder, name, folder / f"{name}-{key}.pickle")


def _prune(folder: Path, name: str, newest: Path) -> None:
    """Keep the KEEP newest entries of ``name``, ``newest`` first (several checkouts or
    environments each keep theirs; entries of files that changed since age out)."""
    try:
        others = sorted((p for p in folder.glob(f"{name}-*.pickle") if p != newest),
                        key=lambda p: p.stat().st_mtime_ns, reverse=True)
        for old in others[KEEP - 1:]:
            old.unlink()
    except OSError:
        pass
