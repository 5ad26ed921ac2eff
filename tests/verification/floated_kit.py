"""Closed-loop helpers for the floated-gyro procedures: a two-axis servo table + FG-1 rig file,
a method calling one procedure, a dry run with an injected truth (FMU rig)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from inertest_dsl.api import run_method
from inertest_dsl.check import check_source
from inertest_dsl.rigfile import RigFile, load_rig
from inertest_dsl.source import SourceText

D = math.pi / 180 / 3600  # deg/h in rad/s
GN = 9.80665

RIG = """
name = "floated-gyro rig"
[site]
latitude = "{lat!r} deg"
gravity = "9.8107 m/s^2"
azimuth = "0 deg"
[devices.tt2]
kind = "table_2axis"
axes = 2
fmu = "positioner"
settle = "0.1 s"
[devices.tt2.envelope]
angle = ["-1e6 deg", "1e6 deg"]
rate = "100 deg/s"
accel = "500 deg/s^2"
[devices.tt2.servo]
axis = "inner"
sources = ["fg1.u_po"]
[devices.tt2.crossing_reader]
axis = "inner"
steps = ["1 deg", "10 deg"]
timestamp_jitter = "{jitter} s"
[devices.fg1]
kind = "floated_gyro"
fmu = "floated_gyro"
channels = ["i_tm", "omega_ind", "u_po"]
[devices.fg1.envelope]
sample_rate = "100 Hz"
[roles]
table = "tt2"
gyro = "fg1"
"""

TF_FAST = ", dwell: 60 s, settle: 1 s, sample: 0.1 s"


def write_rig(dir_: Path, lat: float = 50.45, jitter: float = 0.0) -> RigFile:
    p = Path(dir_) / f"fg_rig_{lat:g}_{jitter:g}.toml"
    p.write_text(RIG.format(lat=lat, jitter=jitter), encoding="utf-8")
    return load_rig(p)


def method(call: str) -> str:
    return ('method "floated gyro"\nversion 1.0.0\npurpose "closed loop"\n'
            'dut gyro { model "FG-1" serial required }\n'
            "rig {\n  table : table_2axis\n  gyro : channel\n}\n"
            f"sequence {{\n  r = {call}\n}}\n")


def plan_for(rig: RigFile, proc: str, extra: str = ""):
    res = check_source(SourceText("fg.itm", method(f"{proc}(servo_table: table, fgyro: gyro"
                                                   f"{extra})")), rig)
    assert res.plan is not None, res.sink.render()
    return res.plan


def truth(rng: np.random.Generator | None = None, noise: bool = True, **over: float) -> dict:
    """FG-1 coefficients (floated_gyro FMU names, SI); random around nominal with ``rng``."""
    nom = dict(w0=0.5 * D, kO=0.1 * D / GN, kI=0.3 * D / GN, kS=-0.2 * D / GN,
               kOS=0.03 * D / GN ** 2, kSS=0.04 * D / GN ** 2, kIO=-0.02 * D / GN ** 2,
               kIS=0.025 * D / GN ** 2)
    if rng is not None:
        nom = {k: v * rng.uniform(0.5, 1.5) * rng.choice([-1.0, 1.0]) for k, v in nom.items()}
    nom["kII"] = -nom["kSS"]  # symmetric bearing
    nom.update(drift_N=5.8e-7 if noise else 0.0, i_sigma=2e-6 if noise else 0.0)
    nom.update(over)
    return nom


def dry_run(plan, rig: RigFile, t: Mapping[str, Any], seed: int = 1):
    from rigs.fmu.rig import FmuRig

    fr = FmuRig(rig, truth={"fg1": dict(t)}, seed=seed)
    try:
        r = run_method(plan, fr, dut={"serial": "FG-1"}, keep_raw=False, seed=seed)
    finally:
        fr.close()
    assert r.status == "completed", r.fault
    return r


def expected(t: Mapping[str, float], name: str, g: float = 9.8107) -> float:
    from rigs.fmu.truth import floated_expected

    v = floated_expected(t, name, g)
    assert v is not None, name
    return v
