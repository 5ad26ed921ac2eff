"""Driver overhead vs raw pyvisa on the same loopback simulator (run: python bench/driver_overhead.py).

Prints the median round trip of ``table.angle()`` and of a raw ``inst.query(":read:position 1")``
(interleaved, same server, same process), their ratio (goal ≤ 1.2×), and the step-transition
latency: time from ``move_to`` returning to the next command leaving the host, both at the
driver and through the executor on the driver rig (the gap in the transaction trace between
the last reply of one plan step and the first command of the next).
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
                      "driver": {"transport": "scpi", "resource": "-", "dialect": "acutrol"}}}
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


EXEC_METHOD = """
method "step transitions"
version 1.0.0
dut imu { model "X" serial required }
rig { head : dividing_head(axes: 1) }
sequence {
  for a in 0 deg to 350 deg step 10 deg { head.move a }
}
"""

EXEC_RIG = """
[devices.odg5]
kind = "dividing_head"
driver = { transport = "scpi", dialect = "acutrol", resource = "-" }
[devices.odg5.envelope]
rate = "400 deg/s"
accel = "2000 deg/s^2"
[roles]
head = "odg5"
"""


def executor_transitions() -> None:
    """Gap between consecutive plan steps on the driver rig, from the transaction trace."""
    import tempfile
    import tomllib

    from inertest_dsl.check import check_source
    from inertest_dsl.api import run_method
    from inertest_dsl.rigfile import load_rig
    from inertest_dsl.source import SourceText
    from rigs.drivers.rig import DriverRig

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "rig.toml"
        path.write_text(EXEC_RIG)
        rig = load_rig(path)
        plan = check_source(SourceText("m.itm", EXEC_METHOD), rig).plan
        with Lab.from_config(tomllib.loads(EXEC_RIG)["devices"], time_scale=1000) as lab:
            drv = DriverRig(rig, resources=lab.resources, time_scale=1000,
                            monitor_period=1e9)
            try:
                result = run_method(plan, drv, dut={"serial": "BENCH-1"})
                trace = drv.transactions()
            finally:
                drv.close()
    assert result.status == "completed", result.fault
    steps = [s for s in result.steps if s["op"] == "move"]
    gaps = []
    for a, b in zip(steps, steps[1:]):
        last = max((t["t_end"] for t in trace if a["wall_start"] <= t["t_start"] <= a["wall_stop"]),
                   default=None)
        first = min((t["t_start"] for t in trace if b["wall_start"] <= t["t_start"] <= b["wall_stop"]),
                    default=None)
        if last is not None and first is not None:
            gaps.append(first - last)
    print(f"step transition through the executor (last reply of a step -> first command of "
          f"the next): median {statistics.median(gaps) * 1e6:.1f} us, max {max(gaps) * 1e6:.1f} us "
          f"over {len(gaps)} transitions")


if __name__ == "__main__":
    main()
    executor_transitions()
