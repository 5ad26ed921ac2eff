"""Registry consistency: every stdlib estimator is registered with outputs, columns, params and a
design; the outputs cover what the stdlib plans declare (same units); designs run on tags only."""

import re
from pathlib import Path

import numpy as np
import pytest

from inertest_dsl.estimates import estimator, estimator_ids

IDS = ["accel.tumble_2pos", "accel.cross_coupling_6pos", "accel.sequential_rotations",
       "thermal.accel_linear", "thermal.accel_piecewise", "thermal.accel_cubic",
       "imu.general_lsq", "imu.accel_triad_8pos", "imu.pendulous_triad_11pos", "imu.gyro_triad_rates"]
PLANS = Path(__file__).resolve().parents[2] / "stdlib_procedures" / "plans"


def declared_outputs():
    out = {}
    for f in sorted(PLANS.glob("*.itm")):
        text = f.read_text()
        for m in re.finditer(r"procedure\s+([\w.]+)\s*\(.*?outputs\s*\{(.*?)\}", text, re.S):
            out[m.group(1)] = dict(re.findall(r"(\w+)\s*:\s*\"([^\"]*)\"", m.group(2)))
    return out


def test_all_registered():
    assert set(IDS) <= set(estimator_ids())
    for pid in IDS:
        spec = estimator(pid)
        assert spec.outputs and spec.params and spec.design is not None and spec.doc
        assert spec.kind == ("derived" if pid.startswith("thermal.") else "readings")


@pytest.mark.parametrize("pid", sorted(declared_outputs()))
def test_plan_declarations_are_registered_outputs(pid):
    if pid not in IDS:
        pytest.skip("not an estimator of this module set")
    decl = declared_outputs()[pid]
    outs = estimator(pid).outputs
    for name, unit in decl.items():
        assert name in outs, (pid, name)
        assert outs[name].replace(" ", "") == unit.replace(" ", ""), (pid, name, outs[name], unit)


def test_designs_from_tags_only():
    A, names = estimator("accel.tumble_2pos").design([{"angle": np.pi / 2}, {"angle": 1.5 * np.pi}])
    assert A.shape == (2, 2) and names == ["bias_x", "scale_factor_x"]
    rows = [{"mounting": m, "angle": np.radians(a)} for m in "AB" for a in (0, 90, 180, 270)]
    A, names = estimator("imu.accel_triad_8pos").design(rows, gravity=9.81)
    assert A.shape == (24, 12) and len(set(names)) == 12
    runs = [{"axis": ax, "rate": r} for ax in "xyz" for r in (-1.0, 1.0)]
    A, names = estimator("imu.gyro_triad_rates").design(runs, latitude=0.8)
    assert A.shape == (18, 12)
    A, _ = estimator("thermal.accel_piecewise").design({290.0: None, 298.15: None, 320.0: None})
    assert A.shape == (3, 3)
