"""Long-record benchmark: peak memory and real-time factor of optical-gyro bias dry runs.

Each case runs in its own process (so that its peak RSS is its own) on the bundled virtual rig
(FOG on the rate table, 100 Hz), writing a run folder with raw.h5:

* ``plan``: the gyro.optical_bias default plan (10 runs x 360 segments x 100 s = 10 x 10 h);
* ``single H``: one record of H hours (records longer than 2^20 samples are averaged block by
  block and streamed to raw.h5), to show that memory does not grow with the record length.

Goal: peak RSS < 400 MB whatever the record length. Usage:
``python bench/long_record.py [--quick] [--hours 1 4 10] [--no-plan]``
(``--quick``: the plan with 2 runs x 36 segments, single records of 0.5 and 3 h).
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

RIG = REPO / "examples" / "rigs" / "virtual.toml"
GOAL_MB = 400.0
HEAD = ('method "long-record bench"\nversion 1.0.0\npurpose "memory and speed"\n'
        'dut gyro {\n  model "FOG-1"\n  serial required\n}\n'
        'rig {\n  table : rate_table(axes: 1)\n  fog : channel\n}\n')


def method(case: str, arg: str) -> str:
    if case == "plan":
        runs, segments = (int(x) for x in arg.split("x"))
        call = (f"bias = gyro.optical_bias(table: table, gyro: fog, runs: {runs}, "
                f"segments: {segments})")
    else:
        call = ("mount dut on table: z along spindle, y along north\n"
                f"  record fog for {float(arg)} h as run(run: 1)")
    return HEAD + "sequence {\n  " + call + "\n}\n"


def child(case: str, arg: str) -> None:
    from inertest_dsl.api import run_method
    from inertest_dsl.check import check_source
    from inertest_dsl.rigfile import load_rig
    from inertest_dsl.source import SourceText

    rig = load_rig(RIG)
    res = check_source(SourceText("long_record.itm", method(case, arg)), rig)
    assert res.plan is not None, res.sink.render()
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        r = run_method(res.plan, str(RIG), dut={"serial": "BENCH"}, out=out, seed=1)
        wall = time.perf_counter() - t0
        raw = sum(p.stat().st_size for p in Path(out).rglob("*.h5"))
    assert r.status == "completed", r.fault
    use = resource.getrusage(resource.RUSAGE_SELF)
    rss = use.ru_maxrss / 1024.0  # kB -> MB on Linux
    samples = sum(int(x.row.get("n", 0)) for x in r.readings)
    print(json.dumps({"case": case, "arg": arg, "virtual_s": r.t_virtual, "wall_s": wall,
                      "peak_rss_mb": rss, "cpu_s": use.ru_utime + use.ru_stime, "samples": samples, "raw_mb": raw / 1e6}))


def run_case(case: str, arg: str) -> dict:
    p = subprocess.run([sys.executable, __file__, "--child", case, arg], capture_output=True,
                       text=True, check=False)
    if p.returncode != 0:
        raise SystemExit(f"{case} {arg} failed:\n{p.stderr[-2000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--hours", type=float, nargs="*")
    ap.add_argument("--no-plan", action="store_true")
    a = ap.parse_args(argv)
    if a.child:
        child(*a.child)
        return 0
    from rigs.fmu.build import build_all

    build_all()
    cases = []
    if not a.no_plan:
        cases.append(("plan", "2x36" if a.quick else "10x360"))
    for h in a.hours if a.hours is not None else ([0.5, 3.0] if a.quick else [1.0, 4.0, 10.0]):
        cases.append(("single", str(h)))
    ok = True
    print(f"{'case':<22} {'virtual':>9} {'wall':>8} {'x real time':>12} {'cpu':>8} "
          f"{'x (cpu)':>9} {'samples':>11} {'raw.h5':>9} {'peak RSS':>9}")
    for case, arg in cases:
        r = run_case(case, arg)
        label = f"optical_bias {arg}" if case == "plan" else f"one record {arg} h"
        print(f"{label:<22} {r['virtual_s'] / 3600:8.1f}h {r['wall_s']:7.1f}s "
              f"{r['virtual_s'] / r['wall_s']:11.0f}x {r['cpu_s']:7.1f}s "
              f"{r['virtual_s'] / r['cpu_s']:8.0f}x {r['samples']:11d} {r['raw_mb']:8.0f}M "
              f"{r['peak_rss_mb']:8.0f}M", flush=True)
        ok &= r["peak_rss_mb"] < GOAL_MB
    print(f"goal: peak RSS < {GOAL_MB:.0f} MB whatever the record length: "
          f"{'met' if ok else 'NOT met'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
