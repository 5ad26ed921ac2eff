"""Closed-loop helpers of the environmental floated-gyro procedures (centrifuge, magnetic field):
rig files with the FG-1 floated gyro, a method calling one procedure, a dry run with an injected
truth on the FMU rig, and the k = 2 coverage bookkeeping of the Monte-Carlo tests."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np

from inertest_dsl.api import run_method
from inertest_dsl.check import check_source
from inertest_dsl.rigfile import RigFile, load_rig
from inertest_dsl.source import SourceText

D = np.pi / 180 / 3600  # deg/h in rad/s
GN = 9.80665
G = 9.8107

_SITE = """name = "gyro environment rig"
[site]
latitude = "{lat!r} deg"
gravity = "{g!r} m/s^2"
azimuth = "0 deg"
"""
_GYRO = """
[devices.fg1]
kind = "floated_gyro"
fmu = "floated_gyro"
channels = ["i_tm", "omega_ind", "u_po"]
[devices.fg1.envelope]
sample_rate = "100 Hz"
{extra}
"""
CENTRIFUGE = """
[devices.cf1]
kind = "centrifuge"
fmu = "centrifuge"
[devices.cf1.envelope]
radius = "1.0 m"
rate = "600 rpm"
acceleration = "60 g"
accel = "20 rad/s^2"
[devices.cf1.parameters]
par_rate_noise = {rate_noise!r}
"""
TABLE = """
[devices.tt2]
kind = "table_2axis"
axes = 2
fmu = "positioner"
settle = "0.1 s"
[devices.tt2.envelope]
angle = ["-1e6 deg", "1e6 deg"]
rate = "100 deg/s"
accel = "500 deg/s^2"
"""
COILS = """
[devices.hc1]
kind = "helmholtz"
fmu = "helmholtz"
[devices.hc1.envelope]
field = "2 mT"
current = "20 A"
[devices.hc1.parameters]
par_coil_constant_1 = 1.0e-4
par_coil_constant_2 = 1.0e-4
par_coil_constant_3 = 1.0e-4
"""
ROLES = {"centrifuge": 'arm = "cf1"\ngyro = "fg1"\n',
         "magnetic": 'table = "tt2"\ncoils = "hc1"\ngyro = "fg1"\n'}
RIG_BLOCK = {"centrifuge": "  arm : centrifuge\n  gyro : channel\n",
             "magnetic": "  table : table_2axis\n  coils : helmholtz\n  gyro : channel\n"}


def write_rig(dir_: Path, which: str, lat: float = 50.45, rate_noise: float = 0.0,
              gyro_envelope: str = "") -> RigFile:
    body = _SITE.format(lat=lat, g=G)
    body += CENTRIFUGE.format(rate_noise=rate_noise) if which == "centrifuge" else TABLE + COILS
    body += _GYRO.format(extra=gyro_envelope) + "[roles]\n" + ROLES[which]
    p = Path(dir_) / f"{which}_{lat:g}_{rate_noise:g}_{len(gyro_envelope)}.toml"
    p.write_text(body, encoding="utf-8")
    return load_rig(p)


def method(which: str, call: str) -> str:
    return ('method "gyro environment"\nversion 1.0.0\npurpose "closed loop"\n'
            'dut gyro { model "FG-1" serial required }\n'
            f"rig {{\n{RIG_BLOCK[which]}}}\nsequence {{\n  r = {call}\n}}\n")


def check(rig: RigFile, which: str, call: str):
    return check_source(SourceText("genv.itm", method(which, call)), rig)


def plan_for(rig: RigFile, which: str, call: str):
    res = check(rig, which, call)
    assert res.plan is not None, res.sink.render()
    return res.plan


def truth(rng: np.random.Generator | None = None, noise: bool = True, **over: float) -> dict:
    """FG-1 (floated_gyro FMU names, SI): nominal, or random around it with ``rng``."""
    nom = dict(w0=0.5 * D, kO=0.1 * D / GN, kI=0.3 * D / GN, kS=-0.2 * D / GN,
               kOS=0.03 * D / GN ** 2, kSS=0.04 * D / GN ** 2, kIO=-0.02 * D / GN ** 2,
               kIS=0.025 * D / GN ** 2, kII=-0.06 * D / GN ** 2)
    if rng is not None:
        nom = {k: v * rng.uniform(0.5, 1.5) * rng.choice([-1.0, 1.0]) for k, v in nom.items()}
    nom.update(H=0.05, k_TM=2e-3, drift_N=5.8e-7 if noise else 0.0,
               i_sigma=2e-6 if noise else 0.0)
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
    assert not r.estimate_errors, r.estimate_errors
    return r.estimates["r"]


FLOATED = {"bias": "w0", "g_sens_O": "kO", "g_sens_I": "kI", "g_sens_S": "kS", "g2_OS": "kOS",
           "g2_SS": "kSS", "g2_IO": "kIO", "g2_II": "kII", "g2_IS": "kIS"}


def normalised_errors(est, t: Mapping[str, float], names: Mapping[str, str]) -> dict[str, float]:
    """(estimate - truth) / u per output."""
    out = {}
    for n, k in names.items():
        p = est.parameters[n]
        out[n] = (p.value - float(t.get(k, 0.0))) / p.u
    return out


def coverage(z: Iterable[Mapping[str, float]]) -> float:
    """Fraction of |z| <= 2 over every output of every trial."""
    v = np.array([abs(x) for d in z for x in d.values()])
    return float(np.mean(v <= 2.0))
