"""Hypothesis profiles of the suite: deterministic in CI, randomised when exploring.

``tests/conftest.py`` calls :func:`load_profile` before any test module is imported, so the
fuzz tests' ``@settings`` inherit the loaded profile. Select with the environment:

- ``INERTEST_FUZZ`` unset or ``ci``: ``derandomize=True`` (the examples are a function of the
  test and the code only; a run never goes red on an example that an earlier run did not try),
  no example database, no deadline, failures print a ``@reproduce_failure`` blob;
- ``INERTEST_FUZZ=explore`` (``make fuzz``): random examples, ``INERTEST_FUZZ_EXAMPLES`` of them
  per test (default 2000), failures kept in the uncommitted ``.hypothesis/`` database and
  replayed first on the next exploring run. Turn each failure found into an explicit
  ``@example`` or a plain regression test: CI never explores.
"""

from __future__ import annotations

import os
from pathlib import Path

from hypothesis import HealthCheck, settings
from hypothesis.database import DirectoryBasedExampleDatabase

ROOT = Path(__file__).resolve().parent.parent
PROFILE_ENV = "INERTEST_FUZZ"
EXAMPLES_ENV = "INERTEST_FUZZ_EXAMPLES"
_SLOW_INPUTS = [HealthCheck.too_slow, HealthCheck.data_too_large,
                HealthCheck.function_scoped_fixture]


def load_profile() -> str:
    """Register the ``ci`` and ``explore`` profiles and load the one the environment selects.

    Returns
    -------
    str
        The loaded profile's name.

    Raises
    ------
    ValueError
        If ``INERTEST_FUZZ`` names no profile.
    """
    settings.register_profile("ci", derandomize=True, database=None, deadline=None,
                              print_blob=True, suppress_health_check=_SLOW_INPUTS)
    explore_n = int(os.environ.get(EXAMPLES_ENV, "2000"))
    settings.register_profile(
        "explore", derandomize=False, deadline=None, print_blob=True, max_examples=explore_n,
        database=DirectoryBasedExampleDatabase(ROOT / ".hypothesis" / "examples"),
        suppress_health_check=_SLOW_INPUTS)
    name = os.environ.get(PROFILE_ENV, "") or "ci"
    if name not in ("ci", "explore"):
        raise ValueError(f"{PROFILE_ENV}={name!r}: expected 'ci' or 'explore'")
    settings.load_profile(name)
    return name


def examples(ci: int) -> int:
    """The number of examples for a fuzz test: ``ci`` in CI, the profile's when exploring.

    Parameters
    ----------
    ci : int
        The test's example count under the ``ci`` profile (its share of the suite's time).

    Returns
    -------
    int
        ``ci`` unless the ``explore`` profile is loaded, then its ``max_examples``.
    """
    if settings.get_current_profile_name() == "explore":
        return settings.default.max_examples
    return ci
