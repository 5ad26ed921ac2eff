"""Rig, truths and methods of the shaker / acoustic dry-run verification (closed loop:
truth -> accel_single_axis FMU on the shaker or horn FMU -> run -> estimator)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from inertest_dsl import plan as P
from inertest_dsl.rigfile import RigFile, load_rig

G_SITE = 9.8107
K1 = 0.10197162

_RIG = """name = "vibration dry-run rig"
[site]
latitude = "50.45 deg"
gravity = "{g!r} m/s^2"
gravity_u = "0 m/s^2"
azimuth = "0 deg"

[devices.vfx1]
kind = "dividing_head"
spindle = "horizontal"
fmu = "positioner"
settle = "0.1 s"
[devices.vfx1.envelope]
angle = ["-720 deg", "720 deg"]
rate = "360 deg/s"
accel = "3600 deg/s^2"

[devices.vrt1]
kind = "rotary_table"
spindle = "vertical"
fmu = "positioner"
settle = "0.1 s"
[devices.vrt1.envelope]
angle = ["-720 deg", "720 deg"]
rate = "360 deg/s"
accel = "3600 deg/s^2"

[devices.shk1]
kind = "shaker"
fmu = "shaker"
spindle = "vertical"
[devices.shk1.envelope]
frequency = ["5 Hz", "3000 Hz"]
acceleration = "50 g"
force = "5000 N"
displacement = "12.5 mm"
velocity = "1.5 m/s"
moving_mass = "7.5 kg"
[devices.shk1.parameters]
{shaker_params}

[devices.slip1]
kind = "shaker"
fmu = "shaker"
spindle = "horizontal"
axis = [1.0, 0.0, 0.0]
[devices.slip1.envelope]
frequency = ["5 Hz", "2000 Hz"]
acceleration = "30 g"
force = "5000 N"
displacement = "12.5 mm"
velocity = "1.5 m/s"
[devices.slip1.parameters]
par_rng_seed = 3

[devices.ac1]
kind = "acoustic"
fmu = "acoustic_chamber"
[devices.ac1.envelope]
level = "160 dB_SPL"

[devices.av20]
kind = "accelerometer"
fmu = "accel_single_axis"
channels = ["u", "u_mean", "u_dre", "u_dim", "u_ctrl_re", "u_ctrl_im", "u_freq", "u_ms"]
[devices.av20.envelope]
input_range = "50 g"
sample_rate = "100 Hz"

[roles]
head = "vfx1"
table = "vrt1"
vib = "shk1"
slip = "slip1"
horn = "ac1"
meter = "av20.u"
"""

_DECL = {"head": "head : dividing_head(axes: 1, spindle: horizontal)",
         "table": "table : rotary_table(axes: 1)", "vib": "vib : shaker", "slip": "slip : shaker",
         "horn": "horn : acoustic", "meter": "meter : voltmeter"}


def write_rig(dir_: Path, **shaker: Any) -> RigFile:
    params = {"par_rng_seed": 2, **shaker}
    text = _RIG.format(g=G_SITE, shaker_params="\n".join(
        f"{k} = {v!r}" if not isinstance(v, str) else f'{k} = "{v}"' for k, v in params.items()))
    p = Path(dir_) / "vib_rig.toml"
    p.write_text(text, encoding="utf-8")
    return load_rig(p)


def method(roles: list[str], sequence: str) -> str:
    rig = "\n".join(f"  {_DECL[r]}" for r in roles)
    return (f'method "vibration dry run"\nversion 1.0.0\npurpose "closed loop"\n\n'
            f'dut accelerometer {{\n  model "AV-20"\n  serial required\n}}\n\n'
            f"rig {{\n{rig}\n}}\n\nsequence {{\n{sequence}\n}}\n")


def truth(rng: np.random.Generator | None, *, noise: bool = True, **over: float) -> dict:
    """The AV-20 with second-order dynamics; nonlinear terms off unless given."""
    if rng is None:
        t = {"k1": K1, "K0": 0.49, "f0": 800.0, "xi": 0.3, "delay": 2e-5}
    else:
        t = {"k1": K1 * (1 + rng.uniform(-0.02, 0.02)), "K0": rng.uniform(-0.5, 0.5),
             "f0": rng.uniform(600.0, 1000.0), "xi": rng.uniform(0.2, 0.6),
             "delay": rng.uniform(0.0, 5e-5)}
    t.update({"dyn_model": 1, "range": 490.0, "allan_N": 4.9e-4 if noise else 0.0})
    t.update(over)
    return {"av20": t}


def run(plan: P.Plan, rig: RigFile, tr: Mapping[str, Mapping[str, Any]], seed: int = 1):
    from inertest_dsl.api import run_method
    from rigs.fmu.rig import FmuRig

    fr = FmuRig(rig, truth={k: dict(v) for k, v in tr.items()}, seed=seed)
    try:
        r = run_method(plan, fr, dut={f: "dry-run" for f in plan.dut_required}, seed=seed)
    finally:
        fr.close()
    return r


def z(est, expected: Mapping[str, float]) -> dict[str, float]:
    out = {}
    for n, v in expected.items():
        p = est.parameters[n]
        assert p.u > 0 and math.isfinite(p.u), (n, p.u)
        out[n] = abs(p.value - v) / p.u
    return out


def rel(est, expected: Mapping[str, float]) -> dict[str, float]:
    return {n: abs(est.parameters[n].value - v) / max(abs(v), 1e-300) for n, v in expected.items()}
