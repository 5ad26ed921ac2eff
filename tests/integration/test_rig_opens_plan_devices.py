"""A run opens the devices its plan binds (and every positioner and chamber), not every DUT of
the rig file: the bundled virtual rig grows with each instrument model, a run's cost must not."""

from __future__ import annotations

from pathlib import Path

from inertest_dsl import api
from inertest_dsl.rigfile import load_rig

ROOT = Path(__file__).resolve().parents[2]
RIG = ROOT / "examples" / "rigs" / "virtual.toml"

METHOD = """method "two positions of the AK-10"
version 1.0.0
dut accelerometer { model "AK-10" serial required output voltage }
rig {
  head  : dividing_head(axes: 1, spindle: horizontal)
  meter : voltmeter
}
setup { mount dut on head: z along spindle, y along zero_mark }
sequence {
  cal = accel.tumble_2pos(head: head, meter: meter, dwell: 2 s, settle: 1 s, remount: false)
}
"""


def _run(tmp_path: Path, given=None):
    method = tmp_path / "m.itm"
    method.write_text(METHOD)
    seen: dict = {}

    def on_open(rig):
        seen.update(names={i.name for i in rig.instances}, unopened=set(rig.unopened),
                    truth=set(rig.truth))

    what = api.check_file(method, RIG).plan if given is not None else method
    result = api.run_method(what, given or RIG, dut={"serial": "S1"}, seed=7, on_open=on_open)
    return result, seen


def _readings(result) -> list[dict]:
    return [dict(r.row) for r in result.readings]


def test_unbound_dut_is_not_instantiated_and_readings_do_not_change(tmp_path):
    lean, seen = _run(tmp_path)
    names = seen["names"]
    assert "ak10" in names and "odg5" in names
    assert "ch1" in names and "rt1" in names  # they carry or surround the DUT, bound or not
    # every unbound DUT of the virtual rig (imu1, rg1, the shaker and acoustic devices, ...) stays unopened
    assert "imu1" not in names and "imu1" in seen["unopened"]
    assert not seen["unopened"] & names and not seen["unopened"] & {"ak10", "odg5", "ch1", "rt1"}
    assert {"shk1", "av20", "ac1"} <= seen["unopened"]
    assert seen["truth"] == {"ak10"}
    full_rig = api.open_rig(RIG, seed=7)  # no device set: every FMU-bound device
    try:
        assert "imu1" in {i.name for i in full_rig.instances}
        full, _ = _run(tmp_path, given=full_rig)
    finally:
        full_rig.close()
    assert lean.status == full.status == "completed"
    a, b = _readings(lean), _readings(full)
    assert len(a) == len(b) > 0
    assert a == b  # bitwise: per-device seeds follow the rig file, not the opened set


def test_a_role_of_an_unopened_device_is_a_clear_rig_error():
    from rigs.fmu.rig import FmuRig

    from inertest_dsl.errors import RigError

    rig = FmuRig(load_rig(RIG), devices={"ak10"})
    try:
        try:
            rig.device("imu")
        except RigError as e:
            assert "not opened" in str(e) and "imu1" in str(e)
        else:
            raise AssertionError("expected a RigError")
    finally:
        rig.close()
