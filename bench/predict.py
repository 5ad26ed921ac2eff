"""Monte-Carlo prediction benchmark (``inertest predict``), side by side in one run.

The same seeded trials of a method, in this process and on a dask ``LocalCluster`` of W worker
processes (trials only: the cluster's start and the workers' imports are timed apart). Prints
medians over repeats, the speed-up and the parallel efficiency = serial / (W x cluster).
Goal: >= 80 % at 2 workers on a 2-core machine. CPU time of the trials is printed too: on a
loaded machine the wall figures say more about the neighbours than about the code.

Usage: python bench/predict.py [--trials N] [--workers W] [--repeats R] [--method FILE]
                               [--serial-trials M]

``--serial-trials M`` times the serial rate on M trials only and scales it to N (for the
issue's 10^4 trials of the 8-position method, whose serial run alone would take 16 min):
efficiency = N x (serial time per trial) / (W x cluster time).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from inertest_dsl import api  # noqa: E402
from inertest_dsl import predict as PR  # noqa: E402
from inertest_dsl.rigfile import load_rig  # noqa: E402

RIG = REPO / "examples" / "rigs" / "virtual.toml"
METHOD = REPO / "examples" / "methods" / "ak10_quick_tumble.itm"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=64)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--method", default=str(METHOD))
    ap.add_argument("--serial-trials", type=int, default=None,
                    help="trials of the serial timing (default: --trials), scaled to --trials")
    a = ap.parse_args()
    import os

    rf = load_rig(RIG)
    res = api.check_file(a.method, rf)
    if not res.ok:
        sys.exit(res.sink.render())
    plan = res.plan
    PR.predict(plan, rf, 2, scheduler="serial")  # builds and warms this process
    serial, cluster, startup = [], [], []
    c0 = time.process_time()
    m = a.serial_trials or a.trials
    for _ in range(a.repeats):
        serial.append(PR.predict(plan, rf, m, scheduler="serial").wall * a.trials / m)
    cpu_serial = (time.process_time() - c0) / a.repeats * a.trials / m
    for _ in range(a.repeats):
        p = PR.predict(plan, rf, a.trials, workers=a.workers)
        cluster.append(p.wall)
        startup.append(p.startup)
    s, c = statistics.median(serial), statistics.median(cluster)
    print(f"method {Path(a.method).name}: {a.trials} trials, {a.repeats} repeats, "
          f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    scaled = f", timed on {m} trials" if m != a.trials else ""
    print(f"  serial (this process)          {s:7.2f} s  ({s / a.trials * 1e3:.0f} ms/trial, "
          f"CPU {cpu_serial:.2f} s{scaled})")
    print(f"  LocalCluster {a.workers} processes      {c:7.2f} s  (+ {statistics.median(startup):.1f} s "
          f"to start and warm the workers)")
    print(f"  speed-up {s / c:.2f}x, parallel efficiency {s / (a.workers * c):.0%} "
          f"(goal >= 80 % at 2 workers)")


if __name__ == "__main__":
    main()
