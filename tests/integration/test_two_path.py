"""Same method, two paths: FMU rig vs. the real drivers against the FMU-backed virtual lab."""

from __future__ import annotations

import math

import pytest

from tests.integration.lab_support import (IMU_METHOD, IMU_RIG, THERMAL_METHOD, THERMAL_RIG,
                                           both_paths)

# wall-clock timing against time-scaled simulators: run in make test's serial phase
pytestmark = pytest.mark.wallclock


def _agree(e1, e2, k: float = 4.0) -> list[tuple[str, float]]:
    ratios = []
    for name, p in e1.parameters.items():
        q = e2.parameters[name]
        uc = math.hypot(p.u, q.u)
        ratios.append((name, abs(p.value - q.value) / uc))
    worst = max(r for _, r in ratios)
    assert worst < k, f"paths disagree: {sorted(ratios, key=lambda x: -x[1])[:3]}"
    return ratios


def test_triad_8pos_two_paths_agree(tmp_path):
    r_fmu, r_drv, trace = both_paths(tmp_path, IMU_RIG, IMU_METHOD, time_scale=20)
    ratios = _agree(r_fmu.estimates["acc"], r_drv.estimates["acc"])
    # the pooled chi-square of 12 independent-ish differences stays far from a systematic error
    assert sum(r * r for _, r in ratios[:12]) / 12 < 4.0
    # every command and reply is in the trace, with timestamps
    assert any("demand:position" in (t["command"] or "") for t in trace)
    assert all(t["t_end"] >= t["t_start"] for t in trace)
    assert r_drv.prompts and any("Mount B" in p["text"] for p in r_drv.prompts)


@pytest.mark.slow
def test_thermal_two_paths_agree(tmp_path):
    r_fmu, r_drv, _ = both_paths(tmp_path, THERMAL_RIG, THERMAL_METHOD, time_scale=100)
    _agree(r_fmu.estimates["tc"], r_drv.estimates["tc"])
    t1 = r_fmu.estimates["tc"]["bias_tempco_x"]
    assert abs(t1.value - 5.0e-5) < 4 * t1.u
