"""Cold start: ``inertest check`` of a short method in a fresh interpreter, against
``python -c "import numpy"`` measured in the same run (the machine is shared and noisy: the
ratio is the figure to compare). Goal: under 0.5 s of CPU.

Each round runs, in a fresh process each: the numpy import, the check with the user cache warm
(the usual case: the parser, the parsed plugin plans, the unit conversions and the estimator
index were stored by an earlier run) and, with ``--empty-cache``, the check with an empty cache
(the first run after an install or a change of a plugin).

    .venv/bin/python bench/cold_start.py [--rounds 7] [--method examples/methods/...] [--empty-cache]

The children run with bytecode caching on (``PYTHONDONTWRITEBYTECODE`` removed), as an installed
package has it (pip compiles at install time, numpy's own modules are compiled in site-packages);
``--no-bytecode`` keeps the variable (each run then compiles inertest's modules again).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
METHOD = ROOT / "examples" / "methods" / "imu_accel_8pos.itm"


def _cpu_of(cmd: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(CPU seconds, wall seconds) of one run of ``cmd`` (user + system of the child)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=ROOT, stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd)} failed:\n{proc.stderr}")
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), wall


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--method", type=Path, default=METHOD)
    ap.add_argument("--empty-cache", action="store_true",
                    help="also time the check with an empty user cache each round")
    ap.add_argument("--no-bytecode", action="store_true",
                    help="keep PYTHONDONTWRITEBYTECODE from the environment")
    a = ap.parse_args(argv)
    py = sys.executable
    env = dict(os.environ)
    if not a.no_bytecode:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    cache = tempfile.mkdtemp(prefix="inertest-bench-cache-")
    env["INERTEST_CACHE_DIR"] = cache
    check = [py, "-m", "inertest_dsl.cli", "check", str(a.method)]
    _cpu_of(check, env)  # fills the cache
    runs: dict[str, list[tuple[float, float]]] = {"python -c 'import numpy'": [],
                                                   "inertest check (cache warm)": []}
    if a.empty_cache:
        runs["inertest check (cache empty)"] = []
    for _ in range(a.rounds):
        runs["python -c 'import numpy'"].append(_cpu_of([py, "-c", "import numpy"], env))
        runs["inertest check (cache warm)"].append(_cpu_of(check, env))
        if a.empty_cache:
            empty = dict(env, INERTEST_CACHE_DIR=tempfile.mkdtemp(prefix="inertest-bench-empty-"))
            runs["inertest check (cache empty)"].append(_cpu_of(check, empty))
    lines = a.method.read_text("utf-8").count("\n")
    base = statistics.median(c for c, _ in runs["python -c 'import numpy'"])
    print(f"bytecode caching: {'off' if 'PYTHONDONTWRITEBYTECODE' in env else 'on'}")
    print(f"cold start, {a.rounds} rounds, median per process; method "
          f"{a.method.relative_to(ROOT) if a.method.is_relative_to(ROOT) else a.method} "
          f"({lines} lines)")
    print(f"{'process':<32} {'cpu':>9} {'wall':>9} {'cpu / numpy':>12}")
    for name, xs in runs.items():
        cpu = statistics.median(c for c, _ in xs)
        wall = statistics.median(w for _, w in xs)
        print(f"{name:<32} {cpu * 1e3:>6.0f} ms {wall * 1e3:>6.0f} ms {cpu / base:>11.2f}x")
    warm = statistics.median(c for c, _ in runs["inertest check (cache warm)"])
    # the goal was set where the numpy import took 130 ms: scale by the comparator
    scaled = warm / base * 0.130
    print(f"goal: check < 500 ms CPU: {'ok' if warm < 0.5 else 'SLOW'} here ({warm * 1e3:.0f} ms);"
          f" {scaled * 1e3:.0f} ms scaled to a 130 ms numpy import "
          f"({'ok' if scaled < 0.5 else 'SLOW'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
