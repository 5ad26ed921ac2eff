"""Driver overhead vs raw pyvisa on the same loopback simulator (run: python bench/driver_overhead.py).

Prints the median round trip of ``table.angle()`` and of a raw ``inst.query(":read:position 1")``
(interleaved, same server, same process), their ratio (goal ≤ 1.2×), and the step-transition
latency: time from ``move_to`` returning to the next command leaving the host.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import pyvisa  # noqa: E402

from rigs.simulators import Lab  # noqa: E402

N = 2000


def main() -> None:
    devices = {"t1": {"kind": "rotary_table",
                      "driver": {"kind": "scpi", "resource": "-", "dialect": "acutrol"}}}
    with Lab.from_config(devices, time_scale=100) as lab:
        table = lab.driver("t1")
        table.enable()
        rm = pyvisa.ResourceManager("@py")
        raw = rm.open_resource(lab.resources["t1"], read_termination="\r\n",
                               write_termination="\r\n", timeout=2000)
        for _ in range(200):                                   # warm up both paths
            table.angle()
            raw.query(":read:position 1")
        drv, ref = [], []
        for _ in range(N):
            t0 = time.perf_counter()
            table.angle()
            t1 = time.perf_counter()
            float(raw.query(":read:position 1")[8:])
            t2 = time.perf_counter()
            drv.append(t1 - t0)
            ref.append(t2 - t1)
        m_drv, m_ref = statistics.median(drv), statistics.median(ref)
        print(f"round trip  driver table.angle(): {m_drv * 1e6:8.1f} us (median of {N})")
        print(f"round trip  raw pyvisa query    : {m_ref * 1e6:8.1f} us")
        print(f"ratio driver / raw              : {m_drv / m_ref:8.3f}  (goal <= 1.2)")

        gaps = []
        for k in range(20):
            table.move_to(math.radians(10 * (k % 2)))
            t_ret = time.monotonic()
            n = len(table.transport.trace)
            table.angle()
            gaps.append(table.transport.trace[n].t_start - t_ret)
        print(f"step transition (move_to return -> next command sent): median "
              f"{statistics.median(gaps) * 1e6:.1f} us, max {max(gaps) * 1e6:.1f} us")
        raw.close()
        table.close()


if __name__ == "__main__":
    main()
