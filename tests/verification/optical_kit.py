"""Rig files, methods and truths of the optical-gyro dry runs (FOG and RLG on a rate table)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from inertest_dsl.rigfile import RigFile, load_rig

LAT_DEG = 50.45
OMEGA_E = 7.2921150e-5
DEG = math.pi / 180
DEG_H = DEG / 3600

_RIG = """name = "optical dry-run rig"
[site]
latitude = "{lat!r} deg"
gravity = "9.8107 m/s^2"
azimuth = "0 deg"

[devices.rt1]
kind = "rate_table"
spindle = "vertical"
fmu = "positioner"
settle = "0.1 s"
[devices.rt1.envelope]
angle = ["-1e9 deg", "1e9 deg"]
rate = "500 deg/s"
accel = "2000 deg/s^2"

[devices.{dev}]
kind = "{kind}"
fmu = "optical_gyro"
channels = ["omega_out", "counts"]
[devices.{dev}.envelope]
rate_range = "500 deg/s"
sample_rate = "{fs} Hz"

[roles]
table = "rt1"
gyro = "{dev}"
"""


def write_rig(dir_: Path, kind: str = "fog", fs: float = 10.0, lat: float = LAT_DEG) -> RigFile:
    dev = "fog1" if kind == "fog" else "rlg1"
    p = Path(dir_) / f"optical_{kind}.toml"
    p.write_text(_RIG.format(lat=lat, dev=dev, kind=kind, fs=fs), encoding="utf-8")
    return load_rig(p)


def method(call: str, procedures: str = "") -> str:
    return ('method "optical dry run"\nversion 1.0.0\npurpose "closed loop"\n\n'
            'dut gyro {\n  model "OG-1"\n  serial required\n}\n\n'
            'rig {\n  table : rate_table(axes: 1)\n  gyro : channel\n}\n\n'
            f"{procedures}\nsequence {{\n  {call}\n}}\n")


def fog_truth(rng: np.random.Generator | None, noise: bool = True, **over: Any) -> dict:
    if rng is None:
        t = {"eps_S": 1.2e-4, "asym": 0.0, "omega0": 0.05 * DEG_H}
    else:
        t = {"eps_S": rng.uniform(-300e-6, 300e-6), "asym": rng.uniform(-30e-6, 30e-6),
             "omega0": rng.uniform(-0.5, 0.5) * DEG_H}
    t["allan_N"] = 0.005 * DEG / 60 if noise else 0.0
    t.update(over)
    return t


def rlg_truth(rng: np.random.Generator | None, noise: bool = True, **over: Any) -> dict:
    t = {"gyro_type": 1, "wavelength": 6.328e-7, "S_area": 0.005625, "L_path": 0.3, "k_c": 4,
         "psi0": 0.3}
    if rng is None:
        t.update(eps_S=5e-6, omega0=2 * DEG_H, Omega_L=0.05 * DEG)
    else:
        t.update(eps_S=rng.uniform(-50e-6, 50e-6), omega0=rng.uniform(-5, 5) * DEG_H,
                 Omega_L=rng.uniform(0.04, 0.06) * DEG, psi0=rng.uniform(0, 2 * math.pi))
    t["allan_N"] = 0.002 * DEG / 60 if noise else 0.0
    t.update(over)
    return t


def expected(t: Mapping[str, Any], *names: str) -> dict[str, float]:
    from rigs.fmu.truth import optical_expected

    tt = {"gyro_type": 0, **t}
    return {n: optical_expected(tt, n, None) for n in names}
