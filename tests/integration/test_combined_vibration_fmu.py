"""Vibration during a centrifuge run, on the FMU rig: ``during arm.spin`` holds the run,
``during shaker.sine`` the vibration; the DUT model sees both (its rectified mean is the
closed form of its second-order coefficient) and the arm is stopped when the block ends."""

from __future__ import annotations

import pytest

from inertest_dsl.check import check_source
from inertest_dsl.executor import Executor
from inertest_dsl.source import SourceText
from rigs.fmu.rig import open_rig
from tests.integration.lab_support import write_rig
from tests.rig_sections import accelerometer, centrifuge, device, rig_text, site

RIG = rig_text("vibration on the arm", [
    site(),
    centrifuge("cf1"),
    device("shk1", "shaker", fmu="shaker", spindle="vertical",
           envelope={"frequency": ["5 Hz", "3 kHz"], "acceleration": "50 g", "force": "5000 N",
                     "displacement": "12.5 mm", "velocity": "1.5 m/s", "moving_mass": "7.5 kg"}),
    accelerometer("ak50", input_range="50 g", truth=None,
                  parameters={"k1": 0.010197162, "K0": 4.903325, "K2": 1.0e-3}),
], {"arm": "cf1", "shaker": "shk1", "meter": "ak50.u"})

METHOD = '''method "vibration during a centrifuge run"
version 1.0.0
purpose "combined loads"
dut accelerometer {
  model "AK-50"
  serial "1"
}
rig {
  arm    : centrifuge
  shaker : shaker
  meter  : voltmeter
}
setup {
  mount dut on arm: x along spin, z along inward
}
sequence {
  during arm.spin 5 g {
    record meter for 10 s as run(vib: 0)
    during shaker.sine 20 Hz at 1 g pk {
      record meter for 10 s as run(vib: 1)
    }
    record meter for 10 s as run(vib: 0)
  }
}
'''
A_PK = 9.80665


def test_vibration_during_a_centrifuge_run(tmp_path):
    rig_file = write_rig(tmp_path, RIG)
    res = check_source(SourceText("m.itm", METHOD), rig_file)
    assert res.plan is not None, res.sink.render()
    assert [s.op for s in res.plan.sequence] == ["spin", "record", "excite", "record", "excite",
                                                 "record", "stop"]
    rig = open_rig(rig_file, seed=1, devices={b.device for b in res.plan.roles})
    try:
        r = Executor(res.plan, rig).run()
        arm_rate = rig.centrifuges["cf1"].rate()
    finally:
        rig.close()
    assert r.status == "completed", r.fault
    off1, on, off2 = (x.row for x in r.readings)
    assert min(off1["spin_rate"], on["spin_rate"], off2["spin_rate"]) > 6.0  # 5 g on a 1 m arm
    k1, K2 = 0.010197162, 1.0e-3
    rectified = on["u"] - 0.5 * (off1["u"] + off2["u"])
    # K2 <a_x^2> = K2 A^2 / 2 on top of the static run (the controller holds A within a few %)
    assert rectified == pytest.approx(k1 * K2 * A_PK ** 2 / 2, rel=0.1)
    assert abs(off2["u"] - off1["u"]) < 1e-3 * rectified  # the same run without vibration
    assert abs(arm_rate) < 1e-6  # during stopped the arm
