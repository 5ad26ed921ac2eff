"""Combined loads with ``during`` on the FMU rig: a field during a bias (drift) measurement on a
turning table, and a rate run that ``during`` stops afterwards; the loads reach the DUT model."""

from __future__ import annotations

import pytest

from inertest_dsl.check import check_source
from inertest_dsl.executor import Executor
from inertest_dsl.rigfile import load_rig
from inertest_dsl.source import SourceText
from rigs.fmu.rig import open_rig

METHOD = '''method "field during a bias measurement"
version 1.0.0
purpose "combined loads"
dut accelerometer {
  model "AK-10"
  serial "1"
}
rig {
  table : rate_table
  coils : helmholtz
  meter : voltmeter
}
setup {
  mount dut on table: x along spindle, y along north
}
sequence {
  record meter for 10 s as bias(field: 0 T)
  during table.rate 2 deg/s {
    during coils.field 1 mT along x {
      record meter for 10 s as bias(field: 1 mT)
    }
  }
  record meter for 10 s as bias(field: 0 T)
}
'''
K_B = 500.0  # (m/s^2)/T, the injected magnetic sensitivity of the bias along body x


def _run(plan, rig_file, k_b: float):
    rig = open_rig(rig_file, seed=2, devices={b.device for b in plan.roles},
                   truth={"ak10": {"mag_sens_bias_x": k_b}})
    try:
        return Executor(plan, rig).run(), rig
    finally:
        rig.close()


@pytest.fixture(scope="module")
def run(virtual_rig_path):
    rig_file = load_rig(virtual_rig_path)
    res = check_source(SourceText("m.itm", METHOD), rig_file)
    assert res.plan is not None, res.sink.render()
    r, rig = _run(res.plan, rig_file, K_B)
    r0, _ = _run(res.plan, rig_file, 0.0)
    return res.plan, r, rig, r0


def test_the_field_reaches_the_dut_while_the_table_turns(run):
    plan, r, rig, r0 = run
    assert r.status == r0.status == "completed", r.fault
    u = [x.row["u"] for x in r.readings]
    u0 = [x.row["u"] for x in r0.readings]
    k1 = rig.injected["ak10"]["k1"]
    # same seed, same motion: only the field term differs, and only while the field is on
    assert u[1] - u0[1] == pytest.approx(k1 * K_B * 1e-3, rel=0.01)
    assert u[0] == u0[0] and u[2] == pytest.approx(u0[2], abs=1e-12)
    assert abs(r.readings[1].row["omega_x"]) > 0.03  # recorded while the head turned


def test_during_a_rate_ends_with_the_axis_stopped_and_the_field_off(run):
    plan, r, rig, _ = run
    ops = [s.op for s in plan.sequence]
    assert ops == ["record", "rate", "excite", "record", "excite", "stop", "record"]
    assert not rig.exciters["hc1"].active
    assert abs(r.readings[2].row["omega_x"]) < 1e-3  # at rest again for the last record
