"""``parallel`` on the driver path against the loopback lab: commands to different devices go
out without waiting for each other (the chamber is commanded while the head still moves) and
the block ends when its longest branch does."""

from __future__ import annotations

import pytest

from inertest_dsl.executor import Executor, Operator

from tests.integration.lab_support import THERMAL_RIG, plan_for, virtual_lab, write_rig

# wall-clock timing against time-scaled simulators: run in make test's serial phase
pytestmark = pytest.mark.wallclock

METHOD = """
method "parallel through the drivers"
version 1.0.0
purpose "a head move and chamber setpoints together"
dut accelerometer { model "AK-10" serial required }
rig { head : dividing_head(axes: 1)  chamber : climatic_chamber  meter : voltmeter }
sequence {
  parallel {
    head.move 180 deg
    for T in [26 degC, 27 degC, 28 degC] {
      wait 1 s
      chamber.temperature T
    }
  }
  record meter for 1 s as after
}
teardown { head.move 0 deg  chamber.temperature 25 degC }
"""


def test_branches_overlap_on_the_driver_path(tmp_path):
    rig = write_rig(tmp_path, THERMAL_RIG)
    plan = plan_for(METHOD, rig)
    # the head's move needs ~6 round trips before its demand; the 2nd setpoint must come after
    # it: at x20 the 1 s before it was 50 ms wall, ~40 ms of which the head used unloaded
    with virtual_lab(rig, time_scale=10) as (lab, drv, bridge):
        r = Executor(plan, drv, Operator()).run()
        trace = drv.transactions()
    assert r.status == "completed", r.fault
    move = next(s for s in r.steps if s["op"] == "move" and s["section"] == "sequence")
    temps = [s for s in r.steps if s["op"] == "temperature" and s["section"] == "sequence"]
    waits = [s for s in r.steps if s["op"] == "wait"]
    join = next(s for s in r.steps if s["op"] == "join")
    # 180 deg at 30 deg/s is about 6.5 s of device time: the setpoints went out meanwhile
    assert len(temps) == 3 and move["t_stop"] - move["t_start"] > 5.0
    assert all(move["t_start"] <= s["t_start"] < move["t_stop"] for s in temps)
    assert temps[2]["t_start"] >= waits[1]["t_stop"] - 1e-6  # in order within its branch
    span = join["t_start"] - move["t_start"]
    alone = (move["t_stop"] - move["t_start"]) + sum(w["t_stop"] - w["t_start"] for w in waits)
    assert span < alone - 2.0  # together, not one after the other
    assert r.conditions["parallel"]["1"]["mode"] == "concurrent (wall time)"
    # in the instrument trace the later setpoints go out between the head's position polls
    cmds = [t.get("command") or "" for t in trace]
    demand = next(i for i, c in enumerate(cmds) if c.startswith(":demand:position 1, 180"))
    back = next(i for i, c in enumerate(cmds) if c.startswith(":demand:position 1, 0"))
    setp = [i for i, c in enumerate(cmds[:back]) if c.startswith("SETP1,")]
    polls = [i for i, c in enumerate(cmds[:back]) if c.startswith(":read:position")]
    assert len(setp) == 3 and demand < setp[1] < setp[2] < polls[-1], cmds[:back]
