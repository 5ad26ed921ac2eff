"""Dry-run benchmark, side by side in one run.

(a) real-time factor of a reference thermal triad calibration (3 temperatures x 8 positions x
    60 s + soaks, about 6 h of rig time) on the bundled virtual rig;
(b) ratio of the executor's wall time to a bare fmpy loop doing the same FMU steps (the same
    doStep sequence with the same step sizes, and a getReal of the same outputs per step).

Goals: (a) >= 10 000x real time, (b) <= 1.2x. Medians of several runs; the machine is shared.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from fmpy import read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

from inertest_dsl.check import check_file  # noqa: E402
from inertest_dsl.api import run_method  # noqa: E402
from rigs.fmu import build  # noqa: E402
from rigs.fmu import slave as slave_mod  # noqa: E402
from rigs.fmu.rig import FmuRig  # noqa: E402

METHOD = REPO / "bench" / "thermal_triad.itm"
RIG = REPO / "examples" / "rigs" / "virtual.toml"
RUNS = 5
DUT = {"serial": "BENCH-1"}


def run_once(plan, rigfile) -> tuple[float, float, int]:
    rig = FmuRig(rigfile, seed=1)
    try:
        t0 = time.perf_counter()
        r = run_method(plan, rig, dut=DUT, keep_raw=False, seed=1)
        wall = time.perf_counter() - t0
        assert r.status == "completed", r.fault
        return wall, r.t_virtual, rig.steps
    finally:
        rig.close()


def capture_steps(plan, rigfile):
    """The (instance name, t, h, outputs read) sequence of one run."""
    log: list[tuple[str, float, float]] = []
    orig = slave_mod.FmuInstance.do_step

    def logged(self, t, h):
        log.append((self.name, t, h))
        return orig(self, t, h)

    slave_mod.FmuInstance.do_step = logged
    try:
        rig = FmuRig(rigfile, seed=1)
        models = {i.name: i.model for i in rig.instances}
        run_method(plan, rig, dut=DUT, keep_raw=False, seed=1)
        rig.close()
    finally:
        slave_mod.FmuInstance.do_step = orig
    return log, models


OUTPUTS = {"positioner": ["true_angle_1", "true_rate_1", "meas_angle_1", "meas_rate_1"],
           "climatic_chamber": ["true_T_out", "meas_T_air", "meas_T_out"],
           "imu_triads": ["accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"],
           "accel_single_axis": ["u", "T_sensor"]}


def bare_fmpy(log, models) -> float:
    """Replay the same doSteps through plain fmpy FMU2Slave objects."""
    slaves, vrs = {}, {}
    for name, model in models.items():
        path = build.build_fmu(model)
        unpacked = build.unpacked_dir(model)
        md = read_model_description(str(path))
        s = FMU2Slave(guid=md.guid, unzipDirectory=str(unpacked),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        by_name = {v.name: v.valueReference for v in md.modelVariables}
        slaves[name] = s
        vrs[name] = [by_name[o] for o in OUTPUTS[model]]
    t0 = time.perf_counter()
    for name, t, h in log:
        s = slaves[name]
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        s.getReal(vrs[name])
    wall = time.perf_counter() - t0
    for s in slaves.values():
        s.terminate()
        s.freeInstance()
    return wall


def main() -> int:
    build.build_all()
    res = check_file(METHOD, RIG)
    if not res.ok:
        print(res.sink.render())
        return 1
    plan = res.plan
    from inertest_dsl.rigfile import load_rig

    rigfile = load_rig(RIG)
    log, models = capture_steps(plan, rigfile)
    walls, bares = [], []
    virtual = 0.0
    for _ in range(RUNS):
        w, virtual, _steps = run_once(plan, rigfile)
        walls.append(w)
        bares.append(bare_fmpy(log, models))
    w, b = statistics.median(walls), statistics.median(bares)
    print(f"reference thermal triad calibration: {virtual / 3600:.2f} h of rig time, "
          f"{len(log)} FMU doSteps, {RUNS} runs")
    print(f"(a) executor wall time          median {w:.3f} s  -> real-time factor "
          f"{virtual / w:,.0f}x   (goal >= 10,000x)")
    print(f"(b) bare fmpy loop, same steps  median {b:.3f} s  -> executor / bare = {w / b:.2f}x"
          f"   (goal <= 1.2x)")
    print(f"    all runs: executor {[round(x, 3) for x in walls]}, bare {[round(x, 3) for x in bares]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
