"""Allan deviation speed and equality: stats.allan_variance vs allantools.oadev, side by side.

Octave τ grid, overlapping estimator, the same white-noise record of 1e6 and 1e7 samples for
both; medians of --runs runs (after one warm-up). Goals: equal to 1e-10 relative at every
common τ, and no slower than allantools.

    .venv/bin/python bench/noise.py [--runs 5] [--sizes 1e6,1e7]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from stdlib_procedures.allan_variance import allan_variance  # noqa: E402


def _median_time(fn, runs: int) -> tuple[float, object]:
    out = fn()  # warm-up
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--sizes", default="1e6,1e7")
    args = ap.parse_args()
    try:
        import allantools
    except ImportError:
        print("bench/noise.py needs allantools (pip install -e '.[test]')", file=sys.stderr)
        return 2
    ok = True
    print(f"{'samples':>10} {'allantools s':>13} {'inertest s':>11} {'ratio':>6} {'max rel diff':>13}")
    for n in (int(float(s)) for s in args.sizes.split(",")):
        y = np.random.default_rng(1).normal(size=n) * 1e-3
        fs = 100.0
        ta, ref = _median_time(lambda: allantools.oadev(y, rate=fs, data_type="freq",
                                                        taus="octave"), args.runs)
        tm, tab = _median_time(lambda: allan_variance(y, 1.0 / fs, grid="octave"), args.runs)
        t_ref, ad_ref = ref[0], ref[1]
        common, i, j = np.intersect1d(np.round(tab.tau, 9), np.round(t_ref, 9),
                                      return_indices=True)
        diff = float(np.max(np.abs(tab.adev[i] / ad_ref[j] - 1.0)))
        good = diff <= 1e-10 and common.size == t_ref.size and tm <= ta
        ok &= good
        print(f"{n:>10} {ta:>13.3f} {tm:>11.3f} {tm / ta:>6.2f} {diff:>13.2e}"
              f"{'' if good else '  <- goal missed'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
