"""Truth files: the model parameters a dry run injects (FMU parameter names -> numbers).

A rig file names them per device (``truth = "..."``); the FMU rig gives them to its models and
``inertest predict`` centres its prior draws on them, so both read them here.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from .errors import ConfigError
from .source import decode_utf8, read_bounded

MAX_TRUTH_BYTES = 2**20  # a truth file is a few dozen parameters; more is the wrong file


def load_truth(path: str | Path, base: Path | None = None) -> dict[str, Any]:
    """Read a truth TOML (FMU parameter names -> values); one-line ConfigError on problems.

    A relative ``path`` that does not exist from the working directory is taken relative to
    ``base`` (the rig file's folder).
    """
    p = Path(path)
    if not p.is_absolute() and base is not None and not p.exists():
        p = base / p
    try:
        data = tomllib.loads(decode_utf8(read_bounded(p, MAX_TRUTH_BYTES)))
    except OSError as e:  # includes not a regular file, too large, not UTF-8 (InputFileError)
        raise ConfigError(f"{path}: cannot read truth file ({e.strerror})") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: not valid TOML: {e}") from None
    for k, v in data.items():
        if not isinstance(v, (int, float, bool)):
            raise ConfigError(f"{path}: {k}: expected a number, got {v!r}")
    return data


__all__ = ["MAX_TRUTH_BYTES", "load_truth"]
