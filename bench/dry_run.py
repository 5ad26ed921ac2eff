"""Dry-run benchmark, side by side in one run.

Two reference methods on the bundled virtual rig, each with its Python floor measured in the
same run:

* soak-dominated: a thermal triad calibration (3 temperatures x 8 positions x 60 s + soaks,
  about 6.6 h of rig time), ``bench/thermal_triad.itm``;
* record-dominated: one 10-h static IMU record at 100 Hz, ``bench/static_record.itm``.

For each: (a) the executor's real-time factor (rig time / wall time); (b) the ratio of its wall
time to a raw-ctypes replay of the same FMU steps (the instance's ``fmi2DoStep`` and one
``fmi2GetReal`` of its outputs per step, called straight through ctypes in a Python loop: the
floor of any Python executor). Record windows step natively (while the DUT stands still, many
equipment blocks of DUT, equipment and chamber per C call, ``rigs/fmu/window_native.py``; else
one C call per block for the DUT, ``rigs/fmu/blockstep.py``), so (b) may be below 1. Goals:
(a) >= 10 000x real time. Medians of --runs runs, wall and CPU (the machine is shared: the load
average is printed); (c) the same runs with ``INERTEST_NATIVE_BLOCK=0`` (the Python block loop).
"""

from __future__ import annotations

import argparse
import ctypes
import os
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from fmpy import read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402

from inertest_dsl.api import plan_devices, run_method  # noqa: E402
from inertest_dsl.check import check_file  # noqa: E402
from rigs.fmu import blockstep as blockstep_mod  # noqa: E402
from rigs.fmu import build  # noqa: E402
from rigs.fmu import slave as slave_mod  # noqa: E402
from rigs.fmu.rig import FmuRig  # noqa: E402

METHODS = {"soak-dominated thermal triad": REPO / "bench" / "thermal_triad.itm",
           "record-dominated 10-h static record": REPO / "bench" / "static_record.itm"}
RIG = REPO / "examples" / "rigs" / "virtual.toml"
DUT = {"serial": "BENCH-1"}
GOAL = 10_000.0


def run_once(plan, rigfile) -> tuple[float, float, float]:
    rig = FmuRig(rigfile, seed=1, devices=plan_devices(plan))   # what `inertest run` opens
    try:
        t0, c0 = time.perf_counter(), time.process_time()
        r = run_method(plan, rig, dut=DUT, keep_raw=False, seed=1)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        assert r.status == "completed", r.fault
        return wall, cpu, r.t_virtual
    finally:
        rig.close()


def capture_steps(plan, rigfile):
    """The (instance name, t, h, n steps) sequence of one run: single doSteps, native blocks
    and the doSteps of native multi-block windows (``BlockProgram``); and the native calls."""
    log: list[tuple[str, float, float, int]] = []
    step, block = slave_mod.FmuInstance.do_step, blockstep_mod.BlockStepper.run
    program = blockstep_mod.BlockProgram.run
    calls = [0]

    def logged(self, t, h):
        log.append((self.name, t, h, 1))
        return step(self, t, h)

    def logged_block(self, t0, h, m, inputs, out):
        log.append((self.inst.name, t0, h, m))
        calls[0] += 1
        return block(self, t0, h, m, inputs, out)

    def logged_program(self, t0, h, m, n_blocks, out):
        done, t_end, rows = program(self, t0, h, m, n_blocks, out)
        log.extend((inst.name, t, dt, n) for inst, t, dt, n in self.stepped(rows[:, 0], h, m))
        calls[0] += 1
        return done, t_end, rows

    slave_mod.FmuInstance.do_step, blockstep_mod.BlockStepper.run = logged, logged_block
    blockstep_mod.BlockProgram.run = logged_program
    try:
        rig = FmuRig(rigfile, seed=1, devices=plan_devices(plan))
        models = {i.name: i.model for i in rig.instances}
        run_method(plan, rig, dut=DUT, keep_raw=False, seed=1)
        rig.close()
    finally:
        slave_mod.FmuInstance.do_step, blockstep_mod.BlockStepper.run = step, block
        blockstep_mod.BlockProgram.run = program
    return log, models, calls[0]


OUTPUTS = {"positioner": ["true_angle_1", "true_rate_1", "meas_angle_1", "meas_rate_1"],
           "climatic_chamber": ["true_T_out", "meas_T_air", "meas_T_out"],
           "imu_triads": ["accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z"],
           "accel_single_axis": ["u", "T_sensor"]}


def raw_ctypes(log, models) -> float:
    """Replay the same doSteps straight through ctypes: fmi2DoStep + fmi2GetReal per step."""
    slaves, calls = {}, {}
    for name, model in models.items():
        path = build.build_fmu(model)
        md = read_model_description(str(path))
        s = FMU2Slave(guid=md.guid, unzipDirectory=str(build.unpacked_dir(model)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        by_name = {v.name: v.valueReference for v in md.modelVariables}
        vrs = [by_name[o] for o in OUTPUTS.get(model, []) if o in by_name]
        slaves[name] = s
        calls[name] = (s.component, s.dll.fmi2DoStep, s.dll.fmi2GetReal,
                       (ctypes.c_uint * len(vrs))(*vrs), len(vrs), (ctypes.c_double * len(vrs))())
    t0, c0 = time.perf_counter(), time.process_time()
    for name, t, h, m in log:
        c, do_step, get_real, vr, n, vals = calls[name]
        for j in range(m):
            do_step(c, t + j * h, h, 1)
            get_real(c, vr, n, vals)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    for s in slaves.values():
        s.terminate()
        s.freeInstance()
    return wall, cpu


def bench(label: str, path: Path, runs: int) -> bool:
    res = check_file(path, RIG)
    if not res.ok:
        print(res.sink.render())
        return False
    from inertest_dsl.rigfile import load_rig

    rigfile = load_rig(RIG)
    log, models, native_calls = capture_steps(res.plan, rigfile)
    walls, cpus, raws, raw_cpus = [], [], [], []
    virtual = 0.0
    for _ in range(runs):
        w, c, virtual = run_once(res.plan, rigfile)
        walls.append(w), cpus.append(c)
        rw, rc = raw_ctypes(log, models)
        raws.append(rw), raw_cpus.append(rc)
    os.environ["INERTEST_NATIVE_BLOCK"] = "0"       # the same runs with the per-sample loop
    try:
        loops = [run_once(res.plan, rigfile)[:2] for _ in range(max(1, runs // 2))]
    finally:
        os.environ.pop("INERTEST_NATIVE_BLOCK")
    lw, lc = statistics.median(x[0] for x in loops), statistics.median(x[1] for x in loops)
    w, c, r = statistics.median(walls), statistics.median(cpus), statistics.median(raws)
    rc = statistics.median(raw_cpus)
    steps = sum(m for *_, m in log)
    print(f"{label}: {virtual / 3600:.2f} h of rig time, {steps:,} FMU doSteps "
          f"({native_calls:,} native calls), {runs} runs; load average "
          f"{' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"  (a) executor          median {w:8.3f} s wall ({c:.3f} s CPU) -> real-time factor "
          f"{virtual / w:>9,.0f}x wall, {virtual / c:,.0f}x CPU   (goal >= {GOAL:,.0f}x)")
    print(f"  (b) raw-ctypes replay median {r:8.3f} s wall ({rc:.3f} s CPU) -> executor / raw = "
          f"{w / r:.2f}x wall, {c / rc:.2f}x CPU")
    print(f"  (c) Python block loop median {lw:8.3f} s wall ({lc:.3f} s CPU) -> native "
          f"speed-up {lw / w:.2f}x wall, {lc / c:.2f}x CPU")
    print(f"      all runs: executor {[round(x, 3) for x in walls]} s wall, "
          f"{[round(x, 3) for x in cpus]} s CPU; raw {[round(x, 3) for x in raws]} s wall")
    return virtual / w >= GOAL


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    build.build_all()
    ok = True
    for label, path in METHODS.items():
        ok &= bench(label, path, args.runs)
    print("goals met" if ok else "goal missed (see above)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
